#include "sqdem/gas/gas_output.hpp"

#include <mpi.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "../io/hdf5_helpers.hpp"

namespace sqdem::gas {

GasFieldWriter::GasFieldWriter(std::string run_dir, std::vector<std::pair<long, double>> earlier)
    : dir_(std::move(run_dir)), snapshots_(std::move(earlier)) {}

void GasFieldWriter::write(const GasSolver& s, long step) {
  const StructuredGrid& g = s.grid();
  std::vector<double> u;
  for (const Vec3& v : s.cell_velocity()) u.insert(u.end(), {v.x, v.y, v.z});
  const std::vector<double> eps = s.voidage(), p = s.pressure();
  const std::filesystem::path fields = std::filesystem::path(dir_) / "fields";
  std::error_code ec;
  if (g.rank() == 0) std::filesystem::create_directories(fields, ec);
  int ok = ec ? 0 : 1;
  MPI_Bcast(&ok, 1, MPI_INT, 0, g.comm());
  if (ok) try {
      // Each rank its own k-planes, at their place in global cell order (collective).
      io::detail::QuietHdf5Errors quiet;
      const std::string path = (fields / ("fields_" + std::to_string(step) + ".h5")).string();
      io::detail::Hid file = io::detail::create_file(path, g.comm());
      const io::detail::Hid dxpl = io::detail::transfer_list(g.comm());
      const std::vector<hsize_t> dims{static_cast<hsize_t>(g.nz()), static_cast<hsize_t>(g.ny()),
                                      static_cast<hsize_t>(g.nx())};
      const hsize_t first = static_cast<hsize_t>(g.k_begin()), planes = static_cast<hsize_t>(g.k_end() - g.k_begin());
      io::detail::write_rows(file.get(), "eps_g", dims, first, planes, eps.data(), dxpl.get());
      io::detail::write_rows(file.get(), "p", dims, first, planes, p.data(), dxpl.get());
      io::detail::write_rows(file.get(), "u_g", {dims[0], dims[1], dims[2], 3}, first, planes, u.data(), dxpl.get());
      if (!file.close()) io::detail::fail("cannot finish HDF5 file " + path);
    } catch (const std::exception&) {
      ok = 0;
    }
  MPI_Allreduce(MPI_IN_PLACE, &ok, 1, MPI_INT, MPI_MIN, g.comm());
  if (g.rank() == 0) {
    snapshots_.emplace_back(step, s.time());
    // XDMF: node dimensions and spacing in z y x order.
    std::ostringstream x;
    const Vec3 o = g.origin(), h = g.spacing();
    const std::string cdims =
        std::to_string(g.nz()) + " " + std::to_string(g.ny()) + " " + std::to_string(g.nx());
    x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
      << "  <Grid Name=\"gas\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& [st, t] : snapshots_) {
      const std::string file_name = "fields/fields_" + std::to_string(st) + ".h5";
      x << "   <Grid Name=\"step " << st << "\" GridType=\"Uniform\">\n    <Time Value=\"" << t << "\"/>\n"
        << "    <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << g.nz() + 1 << " " << g.ny() + 1
        << " " << g.nx() + 1 << "\"/>\n    <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
        << "     <DataItem Dimensions=\"3\" Format=\"XML\">" << o.z << " " << o.y << " " << o.x
        << "</DataItem>\n"
        << "     <DataItem Dimensions=\"3\" Format=\"XML\">" << h.z << " " << h.y << " " << h.x
        << "</DataItem>\n"
        << "    </Geometry>\n";
      for (const char* a : {"eps_g", "p"})
        x << "    <Attribute Name=\"" << a << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
          << "     <DataItem Dimensions=\"" << cdims
          << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << file_name << ":/" << a
          << "</DataItem>\n    </Attribute>\n";
      x << "    <Attribute Name=\"u_g\" AttributeType=\"Vector\" Center=\"Cell\">\n"
        << "     <DataItem Dimensions=\"" << cdims
        << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << file_name
        << ":/u_g</DataItem>\n    </Attribute>\n   </Grid>\n";
    }
    x << "  </Grid>\n </Domain>\n</Xdmf>\n";
    std::ofstream out(std::filesystem::path(dir_) / "fields.xmf");
    out << x.str();
    ok = ok && static_cast<bool>(out);
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, g.comm());
  if (!ok)
    throw std::runtime_error("GasFieldWriter: could not write the snapshot of step " + std::to_string(step) +
                             " under " + dir_);
}

}  // namespace sqdem::gas
