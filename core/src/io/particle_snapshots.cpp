#include "sqdem/io/particle_snapshots.hpp"

#include <algorithm>
#include <cstdio>
#include <sqdem/geometry/shape_properties.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>

#include "hdf5_helpers.hpp"
#include "sqdem/dem/particle_fields.hpp"

namespace sqdem::io {

namespace fs = std::filesystem;
using detail::Hid;

namespace {

constexpr const char* kParticlesDir = "particles";
constexpr const char* kXdmfName = "particles.xmf";

std::string snapshot_name(long step) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "snapshot_%010ld.h5", step);
  return buf;
}

// %.17g: the decimal text parses back to the same double, so the XDMF
// time values are exactly the snapshot attributes.
std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// One XDMF DataItem naming dataset `name` of snapshot `file` (relative to
// the run directory, where particles.xmf lives).
std::string data_item(const std::string& file, const std::string& name, std::size_t n, int components,
                      const char* number_type, int precision) {
  std::ostringstream s;
  s << "<DataItem Dimensions=\"" << n;
  if (components > 1) s << " " << components;
  s << "\" NumberType=\"" << number_type << "\" Precision=\"" << precision << "\" Format=\"HDF\">" << file
    << ":/" << name << "</DataItem>";
  return s.str();
}

struct XdmfAttribute {
  const char* name;
  const char* type;  // Scalar, Vector, or Matrix (any component count)
  int components;
  const char* number_type;
  int precision;
};

// ParaView's Xdmf3 reader takes the component count of a Matrix attribute
// from its dimensions, which is how the 4-component quaternion and the
// 2-component exponents come through as single arrays.
constexpr XdmfAttribute kAttributes[] = {
    {"velocity", "Vector", 3, "Float", 8},   {"angular_velocity", "Vector", 3, "Float", 8},
    {"quaternion", "Matrix", 4, "Float", 8}, {"semi_axes", "Vector", 3, "Float", 8},
    {"exponents", "Matrix", 2, "Float", 8},  {"id", "Scalar", 1, "Int", 8},
    {"colour", "Scalar", 1, "Int", 4},       {"shape", "Scalar", 1, "Int", 4},
    {"image", "Vector", 3, "Int", 4},
};

std::string xdmf_text(const std::vector<SnapshotEntry>& entries) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n"
    << "<Xdmf Version=\"3.0\">\n"
    << "  <Domain>\n"
    << "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const SnapshotEntry& e : entries) {
    // An empty grid is legal XDMF but makes readers reject the series.
    if (e.particles == 0) continue;
    const std::string file = std::string(kParticlesDir) + "/" + e.file.filename().string();
    const std::size_t n = e.particles;
    x << "      <Grid Name=\"step_" << e.step << "\" GridType=\"Uniform\">\n"
      << "        <Time Value=\"" << exact(e.time) << "\"/>\n"
      << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n
      << "\" NodesPerElement=\"1\"/>\n"
      << "        <Geometry GeometryType=\"XYZ\">\n"
      << "          " << data_item(file, "position", n, 3, "Float", 8) << "\n"
      << "        </Geometry>\n";
    for (const XdmfAttribute& a : kAttributes) {
      x << "        <Attribute Name=\"" << a.name << "\" AttributeType=\"" << a.type
        << "\" Center=\"Node\">\n"
        << "          " << data_item(file, a.name, n, a.components, a.number_type, a.precision) << "\n"
        << "        </Attribute>\n";
    }
    x << "      </Grid>\n";
  }
  x << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  return x.str();
}

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

}  // namespace

fs::path snapshot_path(const fs::path& run_dir, long step) {
  return run_dir / kParticlesDir / snapshot_name(step);
}

std::vector<SnapshotEntry> list_snapshots(const fs::path& run_dir) {
  std::vector<SnapshotEntry> entries;
  const fs::path dir = run_dir / kParticlesDir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return entries;
  detail::QuietHdf5Errors quiet;
  for (const fs::directory_entry& f : fs::directory_iterator(dir)) {
    const std::string name = f.path().filename().string();
    if (!f.is_regular_file() || name.rfind("snapshot_", 0) != 0 || f.path().extension() != ".h5") continue;
    try {
      Hid file = detail::open_file_read(f.path());
      SnapshotEntry e;
      e.time = detail::read_double_attribute(file.get(), "time");
      e.step = static_cast<long>(detail::read_int_attribute(file.get(), "step"));
      const detail::DatasetInfo ids = detail::dataset_info(file.get(), "id");
      e.particles = ids.dims.empty() ? 0 : static_cast<std::size_t>(ids.dims[0]);
      e.file = f.path();
      entries.push_back(e);
    } catch (const std::exception& err) {
      throw std::runtime_error("unreadable particle snapshot " + f.path().string() + ": " + err.what());
    }
  }
  std::sort(entries.begin(), entries.end(), [](const SnapshotEntry& a, const SnapshotEntry& b) {
    return a.time < b.time || (a.time == b.time && a.step < b.step);
  });
  return entries;
}

SnapshotWriter::SnapshotWriter(fs::path run_dir, std::vector<geometry::SuperQuadric> shapes, MPI_Comm comm)
    : run_dir_(std::move(run_dir)), shapes_(std::move(shapes)), comm_(comm) {
  const detail::Ranks ranks(comm_);
  rank_ = ranks.rank;
  std::error_code ec;
  if (rank_ == 0) fs::create_directories(run_dir_ / kParticlesDir, ec);
  if (!ranks.all(!ec))
    throw std::runtime_error("cannot create particle output directory " +
                             (run_dir_ / kParticlesDir).string() + (ec ? ": " + ec.message() : std::string()));
  entries_ = list_snapshots(run_dir_);  // one file system: the same list on every rank
  if (!entries_.empty() && rank_ == 0) write_xdmf();
}

void SnapshotWriter::write_xdmf() const {
  detail::write_text_atomically(run_dir_ / kXdmfName, xdmf_text(entries_));
}

fs::path SnapshotWriter::write(const dem::ParticleState& state, double time, long step) {
  // ParaView plays a temporal collection in document order, so times must
  // rise; snapshots from this step on are being replaced (see below).
  for (auto e = entries_.rbegin(); e != entries_.rend(); ++e) {
    if (e->step >= step) continue;
    if (!(time > e->time))
      throw std::runtime_error("particle snapshot at step " + std::to_string(step) + ": time " + exact(time) +
                               " s does not follow the " + exact(e->time) + " s of step " +
                               std::to_string(e->step));
    break;
  }
  const detail::Ranks ranks(comm_);
  const std::size_t n = state.size();
  const auto h_shape = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.shape);
  const auto h_id = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.id);
  std::vector<double> semi_axes(3 * n), exponents(2 * n);
  std::string problem;
  for (std::size_t i = 0; i < n && problem.empty(); ++i) {
    const int k = h_shape(i);
    if (k < 0 || static_cast<std::size_t>(k) >= shapes_.size()) {
      problem = "particle snapshot at step " + std::to_string(step) + ": particle " + std::to_string(h_id(i)) +
                " (index " + std::to_string(i) + (ranks.size > 1 ? " on rank " + std::to_string(ranks.rank) : "") +
                ") has shape index " + std::to_string(k) + " but the shape table holds " +
                std::to_string(shapes_.size()) + " shapes";
      break;
    }
    const geometry::SuperQuadric& s = shapes_[static_cast<std::size_t>(k)];
    semi_axes[3 * i] = s.a;
    semi_axes[3 * i + 1] = s.b;
    semi_axes[3 * i + 2] = s.c;
    exponents[2 * i] = s.n1;
    exponents[2 * i + 1] = s.n2;
  }
  // Every rank stops if one found a bad particle (the write below is collective).
  if (!ranks.all(problem.empty()))
    throw std::runtime_error(problem.empty() ? "particle snapshot at step " + std::to_string(step) +
                                                   ": a particle on another rank has a shape index outside the table"
                                             : problem);
  std::vector<double> table(5 * shapes_.size());
  for (std::size_t k = 0; k < shapes_.size(); ++k) {
    const geometry::SuperQuadric& s = shapes_[k];
    const double row[5] = {s.a, s.b, s.c, s.n1, s.n2};
    std::copy(row, row + 5, table.begin() + static_cast<std::ptrdiff_t>(5 * k));
  }

  const fs::path target = snapshot_path(run_dir_, step);
  const fs::path temporary = detail::temporary_path(target);
  const auto [offset, total] = ranks.place(n);
  try {
    detail::QuietHdf5Errors quiet;
    Hid file = detail::create_file(temporary, comm_);
    const hid_t f = file.get();
    const Hid dxpl = detail::transfer_list(comm_);
    detail::write_attribute(f, "time", time);
    detail::write_attribute(f, "step", static_cast<std::int64_t>(step));
    // The fields of the particle list that snapshots show, under their
    // snapshot names, then the shape of each particle from the table; each
    // rank's rows after the lower ranks'.
    dem::for_each_particle_field(
        [&](const dem::ParticleFieldInfo& field, const auto& view) {
          if (!field.snapshot_name) return;
          constexpr int components = dem::particle_field_components<std::decay_t<decltype(view)>>;
          const auto rows = dem::field_rows(view);
          detail::write_rows(f, field.snapshot_name,
                             components == 1 ? std::vector<hsize_t>{total} : std::vector<hsize_t>{total, components},
                             offset, n, rows.data(), dxpl.get());
        },
        state);
    detail::write_rows(f, "semi_axes", {total, 3}, offset, n, semi_axes.data(), dxpl.get());
    detail::write_rows(f, "exponents", {total, 2}, offset, n, exponents.data(), dxpl.get());
    detail::write_rows(f, "shape_table", {shapes_.size(), 5}, 0, ranks.rank == 0 ? shapes_.size() : 0, table.data(),
                       dxpl.get());
    if (!file.close()) detail::fail("cannot finish HDF5 file " + temporary.string());
  } catch (const std::exception& e) {
    problem = e.what();
  }
  if (!ranks.all(problem.empty())) {
    if (ranks.rank == 0) remove_quietly(temporary);
    throw std::runtime_error(std::string("cannot write particle snapshot ") + target.string() + ": " +
                             (problem.empty() ? "it failed on another rank" : problem));
  }

  // Snapshots from this step on belong to a run being redone from a
  // checkpoint: drop them from particles.xmf before deleting the files, so
  // the XDMF never names a missing file. Rank 0 keeps the folder.
  const auto stale = [step](const SnapshotEntry& e) { return e.step >= step; };
  int committed = 1;
  if (ranks.rank == 0) try {
      if (std::any_of(entries_.begin(), entries_.end(), stale)) {
        std::vector<SnapshotEntry> old, kept;
        std::copy_if(entries_.begin(), entries_.end(), std::back_inserter(old), stale);
        std::remove_copy_if(entries_.begin(), entries_.end(), std::back_inserter(kept), stale);
        std::swap(entries_, kept);
        write_xdmf();
        std::swap(entries_, kept);
        for (const SnapshotEntry& e : old)
          if (e.file != target) remove_quietly(e.file);
      }
      detail::commit_file(temporary, target, false);
    } catch (const std::exception& e) {
      problem = e.what();
      committed = 0;
    }
  if (ranks.size > 1) MPI_Bcast(&committed, 1, MPI_INT, 0, comm_);
  if (!committed)
    throw std::runtime_error("cannot write particle snapshot " + target.string() + ": " +
                             (problem.empty() ? "rank 0 could not commit it" : problem));
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(), stale), entries_.end());
  entries_.push_back({time, step, static_cast<std::size_t>(total), target});
  if (ranks.rank == 0) write_xdmf();
  return target;
}

Snapshot read_snapshot(const fs::path& path) {
  try {
    detail::QuietHdf5Errors quiet;
    Hid file = detail::open_file_read(path);
    const hid_t f = file.get();
    Snapshot s;
    s.time = detail::read_double_attribute(f, "time");
    s.step = static_cast<long>(detail::read_int_attribute(f, "step"));
    const std::vector<std::int64_t> id = detail::read_array<std::int64_t>(f, "id", {-1});
    const std::size_t n = id.size();
    const long long ln = static_cast<long long>(n);
    s.id = Kokkos::View<std::int64_t*, Snapshot::Host>("id", n);
    for (std::size_t i = 0; i < n; ++i) s.id(i) = id[i];

    const auto rows = [&](const char* name, auto& view, long long cols) {
      const std::vector<double> v = detail::read_array<double>(f, name, {ln, cols});
      using View = std::remove_reference_t<decltype(view)>;
      view = View(std::string(name), n);
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t d = 0; d < static_cast<std::size_t>(cols); ++d)
          view(i, d) = v[static_cast<std::size_t>(cols) * i + d];
    };
    rows("position", s.position, 3);
    rows("velocity", s.velocity, 3);
    rows("angular_velocity", s.angular_velocity, 3);
    rows("semi_axes", s.semi_axes, 3);
    rows("quaternion", s.quaternion, 4);
    rows("exponents", s.exponents, 2);

    const std::vector<std::int32_t> image = detail::read_array<std::int32_t>(f, "image", {ln, 3});
    s.image = Kokkos::View<int* [3], Snapshot::Host>("image", n);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t d = 0; d < 3; ++d) s.image(i, d) = image[3 * i + d];
    const auto ints = [&](const char* name, Kokkos::View<int*, Snapshot::Host>& view) {
      const std::vector<std::int32_t> v = detail::read_array<std::int32_t>(f, name, {ln});
      view = Kokkos::View<int*, Snapshot::Host>(std::string(name), n);
      for (std::size_t i = 0; i < n; ++i) view(i) = v[i];
    };
    ints("colour", s.colour);
    ints("shape", s.shape);

    const std::vector<double> table = detail::read_array<double>(f, "shape_table", {-1, 5});
    for (std::size_t k = 0; 5 * k < table.size(); ++k)
      s.shape_table.push_back(
          {table[5 * k], table[5 * k + 1], table[5 * k + 2], table[5 * k + 3], table[5 * k + 4]});
    return s;
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot read particle snapshot " + path.string() + ": " + e.what());
  }
}

ParticleFrame Snapshot::frame(const Box& box) const {
  ParticleFrame f;
  f.time = time;
  f.step = step;
  f.box = box;
  f.position = position;
  f.velocity = velocity;
  f.angular_velocity = angular_velocity;
  f.orientation = quaternion;
  f.image = image;
  f.shape = shape;
  f.colour = colour;
  f.id = id;
  f.shape_volume.reserve(shape_table.size());
  for (const geometry::SuperQuadric& s : shape_table)
    f.shape_volume.push_back(geometry::superquadric_volume(s));
  return f;
}

}  // namespace sqdem::io
