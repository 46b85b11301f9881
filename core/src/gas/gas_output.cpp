#include "sqdem/gas/gas_output.hpp"

#include <hdf5.h>
#include <mpi.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sqdem::gas {

namespace {

// Rank 0 receives the owned slabs in rank order = global cell order.
std::vector<double> gather(const StructuredGrid& g, const std::vector<double>& local, int per_cell) {
  const int P = g.num_ranks();
  std::vector<int> counts(static_cast<std::size_t>(P)), displs(static_cast<std::size_t>(P));
  for (int r = 0; r < P; ++r) {
    const long cells = static_cast<long>(g.nx()) * g.ny() * (g.k_begin_of(r + 1) - g.k_begin_of(r));
    counts[static_cast<std::size_t>(r)] = static_cast<int>(cells * per_cell);
    displs[static_cast<std::size_t>(r)] =
        static_cast<int>(static_cast<long>(g.nx()) * g.ny() * g.k_begin_of(r) * per_cell);
  }
  std::vector<double> all(g.rank() == 0 ? static_cast<std::size_t>(g.num_global_cells() * per_cell) : 0);
  MPI_Gatherv(local.data(), static_cast<int>(local.size()), MPI_DOUBLE, all.data(), counts.data(),
              displs.data(), MPI_DOUBLE, 0, g.comm());
  return all;
}

bool write_dataset(hid_t file, const char* name, const std::vector<double>& data,
                   const std::vector<hsize_t>& dims) {
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t set = H5Dcreate2(file, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const bool ok =
      set >= 0 && H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) >= 0;
  if (set >= 0) H5Dclose(set);
  H5Sclose(space);
  return ok;
}

}  // namespace

GasFieldWriter::GasFieldWriter(std::string run_dir, std::vector<std::pair<long, double>> earlier)
    : dir_(std::move(run_dir)), snapshots_(std::move(earlier)) {}

void GasFieldWriter::write(const GasSolver& s, long step) {
  const StructuredGrid& g = s.grid();
  std::vector<double> u;
  for (const Vec3& v : s.cell_velocity()) u.insert(u.end(), {v.x, v.y, v.z});
  const std::vector<double> eps = gather(g, s.voidage(), 1), p = gather(g, s.pressure(), 1),
                            ua = gather(g, u, 3);
  int ok = 1;
  if (g.rank() == 0) {
    std::filesystem::create_directories(std::filesystem::path(dir_) / "fields");
    const std::string name = "fields_" + std::to_string(step) + ".h5";
    const std::string path = (std::filesystem::path(dir_) / "fields" / name).string();
    const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const std::vector<hsize_t> dims{static_cast<hsize_t>(g.nz()), static_cast<hsize_t>(g.ny()),
                                    static_cast<hsize_t>(g.nx())};
    if (file < 0) {
      ok = 0;
    } else {
      ok = write_dataset(file, "eps_g", eps, dims) && write_dataset(file, "p", p, dims) &&
           write_dataset(file, "u_g", ua, {dims[0], dims[1], dims[2], 3});
      H5Fclose(file);
    }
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
