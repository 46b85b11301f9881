// Particle snapshots and particles.xmf (sqdem/io/particle_snapshots.hpp).
// References: the written state itself (bit-exact round trip), the XDMF 3
// model (https://www.xdmf.org/index.php/XDMF_Model_and_Format) checked by an
// independent XML parser (expat) against the HDF5 files it names, and the
// closed-form ellipsoid volume 4/3 pi a b c for ParticleFrame::shape_volume.
#include <expat.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sqdem/io/particle_snapshots.hpp>
#include <sstream>
#include <stdexcept>

#include "io_test_support.hpp"

namespace {

using namespace sqdem_io_test;
using sqdem::geometry::SuperQuadric;

const std::vector<SuperQuadric> kShapes = {{2e-3, 2e-3, 2e-3, 2.0, 2.0},    // sphere
                                           {1e-3, 1.5e-3, 4e-3, 2.0, 2.0},  // prolate ellipsoid
                                           {3e-3, 2e-3, 1e-3, 4.0, 6.0}};   // blocky super-quadric

// --- a minimal XDMF model built with expat ---------------------------------
struct DataItem {
  std::vector<long long> dims;
  std::string number_type, precision, format, text;
};
struct XAttribute {
  std::string name, type, center;
  DataItem item;
};
struct XGrid {
  std::string name;
  bool has_time = false;
  std::string time;  // Value attribute text
  std::string topology_type;
  long long elements = -1, nodes_per_element = -1;
  std::string geometry_type;
  DataItem geometry;
  std::vector<XAttribute> attributes;
};
struct XDoc {
  std::string version, collection_type;
  std::vector<XGrid> grids;
  int depth_of_collection = -1, depth = 0;
  std::vector<std::string> stack;
  DataItem* current_item = nullptr;
};

std::map<std::string, std::string> attrs(const XML_Char** a) {
  std::map<std::string, std::string> m;
  for (int i = 0; a[i]; i += 2) m[a[i]] = a[i + 1];
  return m;
}

std::vector<long long> parse_dims(const std::string& s) {
  std::istringstream in(s);
  std::vector<long long> d;
  long long v;
  while (in >> v) d.push_back(v);
  return d;
}

void XMLCALL on_start(void* user, const XML_Char* name, const XML_Char** a) {
  auto& doc = *static_cast<XDoc*>(user);
  const std::string el = name;
  auto m = attrs(a);
  const std::string parent = doc.stack.empty() ? "" : doc.stack.back();
  doc.stack.push_back(el);
  if (el == "Xdmf") doc.version = m["Version"];
  if (el == "Grid" && m["GridType"] == "Collection") {
    doc.collection_type = m["CollectionType"];
    doc.depth_of_collection = static_cast<int>(doc.stack.size());
  } else if (el == "Grid") {
    doc.grids.push_back({});
    doc.grids.back().name = m["Name"];
  } else if (el == "Time" && !doc.grids.empty()) {
    doc.grids.back().has_time = true;
    doc.grids.back().time = m["Value"];
  } else if (el == "Topology") {
    doc.grids.back().topology_type = m["TopologyType"];
    doc.grids.back().elements = std::stoll(m["NumberOfElements"]);
    doc.grids.back().nodes_per_element = std::stoll(m["NodesPerElement"]);
  } else if (el == "Geometry") {
    doc.grids.back().geometry_type = m["GeometryType"];
  } else if (el == "Attribute") {
    doc.grids.back().attributes.push_back({m["Name"], m["AttributeType"], m["Center"], {}});
  } else if (el == "DataItem") {
    DataItem* item =
        parent == "Geometry" ? &doc.grids.back().geometry : &doc.grids.back().attributes.back().item;
    item->dims = parse_dims(m["Dimensions"]);
    item->number_type = m["NumberType"];
    item->precision = m["Precision"];
    item->format = m["Format"];
    doc.current_item = item;
  }
}

void XMLCALL on_end(void* user, const XML_Char*) {
  auto& doc = *static_cast<XDoc*>(user);
  if (doc.stack.back() == "DataItem") doc.current_item = nullptr;
  doc.stack.pop_back();
}

void XMLCALL on_text(void* user, const XML_Char* s, int len) {
  auto& doc = *static_cast<XDoc*>(user);
  if (doc.current_item)
    for (int i = 0; i < len; ++i)
      if (!std::isspace(static_cast<unsigned char>(s[i]))) doc.current_item->text.push_back(s[i]);
}

XDoc parse_xdmf(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  const std::string xml = text.str();
  XDoc doc;
  XML_Parser parser = XML_ParserCreate(nullptr);
  XML_SetUserData(parser, &doc);
  XML_SetElementHandler(parser, on_start, on_end);
  XML_SetCharacterDataHandler(parser, on_text);
  const bool ok = XML_Parse(parser, xml.data(), static_cast<int>(xml.size()), 1) == XML_STATUS_OK;
  const std::string error = ok ? "" : XML_ErrorString(XML_GetErrorCode(parser));
  XML_ParserFree(parser);
  if (!ok) throw std::runtime_error("malformed XML in " + file.string() + ": " + error);
  return doc;
}

// Checks one HDF-format DataItem against the dataset it names.
::testing::AssertionResult item_matches_dataset(const fs::path& run_dir, const DataItem& item) {
  if (item.format != "HDF") return ::testing::AssertionFailure() << "Format " << item.format;
  const auto colon = item.text.find(':');
  if (colon == std::string::npos) return ::testing::AssertionFailure() << "no file:path in " << item.text;
  const fs::path file = run_dir / item.text.substr(0, colon);
  const std::string dataset = item.text.substr(colon + 1);
  if (!fs::exists(file)) return ::testing::AssertionFailure() << file << " does not exist";
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return ::testing::AssertionFailure() << "cannot open " << file;
  const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
  if (d < 0) {
    H5Fclose(f);
    return ::testing::AssertionFailure() << dataset << " missing in " << file;
  }
  const hid_t space = H5Dget_space(d);
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  const hid_t type = H5Dget_type(d);
  const H5T_class_t cls = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  H5Tclose(type);
  H5Sclose(space);
  H5Dclose(d);
  H5Fclose(f);
  const std::vector<long long> got(dims.begin(), dims.end());
  if (got != item.dims)
    return ::testing::AssertionFailure() << item.text << ": dimensions differ from the XDMF";
  const bool type_ok =
      (item.number_type == "Float" && cls == H5T_FLOAT) || (item.number_type == "Int" && cls == H5T_INTEGER);
  if (!type_ok || std::to_string(size) != item.precision)
    return ::testing::AssertionFailure()
           << item.text << ": stored type differs from " << item.number_type << "/" << item.precision;
  return ::testing::AssertionSuccess();
}

// Every grid of particles.xmf against the files; the time values increase
// and equal the snapshots' own time attributes.
void check_xdmf(const fs::path& run_dir, const std::vector<sqdem::io::SnapshotEntry>& expected) {
  const XDoc doc = parse_xdmf(run_dir / "particles.xmf");
  EXPECT_EQ(doc.version, "3.0");
  EXPECT_EQ(doc.collection_type, "Temporal");
  std::vector<sqdem::io::SnapshotEntry> non_empty;
  for (const auto& e : expected)
    if (e.particles > 0) non_empty.push_back(e);
  ASSERT_EQ(doc.grids.size(), non_empty.size());
  double previous = -INFINITY;
  for (std::size_t g = 0; g < doc.grids.size(); ++g) {
    const XGrid& grid = doc.grids[g];
    SCOPED_TRACE(grid.name);
    ASSERT_TRUE(grid.has_time);
    const double t = std::strtod(grid.time.c_str(), nullptr);
    EXPECT_GT(t, previous);
    previous = t;
    EXPECT_EQ(t, non_empty[g].time);  // exact: written with 17 significant digits
    const long long n = static_cast<long long>(non_empty[g].particles);
    EXPECT_EQ(grid.topology_type, "Polyvertex");
    EXPECT_EQ(grid.elements, n);
    EXPECT_EQ(grid.nodes_per_element, 1);
    EXPECT_EQ(grid.geometry_type, "XYZ");
    EXPECT_EQ(grid.geometry.dims, (std::vector<long long>{n, 3}));
    EXPECT_TRUE(item_matches_dataset(run_dir, grid.geometry));
    std::map<std::string, long long> components;
    for (const XAttribute& a : grid.attributes) {
      EXPECT_EQ(a.center, "Node") << a.name;
      ASSERT_FALSE(a.item.dims.empty()) << a.name;
      EXPECT_EQ(a.item.dims[0], n) << a.name;
      const long long c = a.item.dims.size() == 1 ? 1 : a.item.dims[1];
      components[a.name] = c;
      if (a.type == "Scalar") {
        EXPECT_EQ(c, 1) << a.name;
      }
      if (a.type == "Vector") {
        EXPECT_EQ(c, 3) << a.name;
      }
      EXPECT_TRUE(item_matches_dataset(run_dir, a.item)) << a.name;
    }
    const std::map<std::string, long long> wanted = {
        {"velocity", 3}, {"angular_velocity", 3}, {"quaternion", 4}, {"semi_axes", 3}, {"exponents", 2},
        {"id", 1},       {"colour", 1},           {"shape", 1},      {"image", 3}};
    EXPECT_EQ(components, wanted);
  }
}

TEST(Snapshots, RoundTripIsBitExact) {
  const fs::path dir = scratch_dir("snap_roundtrip");
  const auto state = awkward_state(101, 11, static_cast<int>(kShapes.size()));
  sqdem::io::SnapshotWriter writer(dir, kShapes);
  const double time = 1e-300;
  const fs::path file = writer.write(state, time, 77);
  EXPECT_EQ(file, sqdem::io::snapshot_path(dir, 77));

  const sqdem::io::Snapshot s = sqdem::io::read_snapshot(file);
  EXPECT_EQ(std::memcmp(&s.time, &time, sizeof time), 0);
  EXPECT_EQ(s.step, 77);
  ASSERT_EQ(s.size(), state.size());
  const auto pos = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.position);
  const auto vel = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.velocity);
  const auto omg = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.angular_velocity);
  const auto ori = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.orientation);
  const auto img = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.image);
  const auto shp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.shape);
  const auto col = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.colour);
  const auto ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.id);
  const auto bits = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (std::size_t i = 0; i < s.size(); ++i) {
    SCOPED_TRACE(i);
    for (int d = 0; d < 3; ++d) {
      EXPECT_TRUE(bits(s.position(i, d), pos(i)[d]));
      EXPECT_TRUE(bits(s.velocity(i, d), vel(i)[d]));
      EXPECT_TRUE(bits(s.angular_velocity(i, d), omg(i)[d]));
      EXPECT_EQ(s.image(i, d), img(i, d));
    }
    EXPECT_TRUE(bits(s.quaternion(i, 0), ori(i).w));
    EXPECT_TRUE(bits(s.quaternion(i, 1), ori(i).x));
    EXPECT_TRUE(bits(s.quaternion(i, 2), ori(i).y));
    EXPECT_TRUE(bits(s.quaternion(i, 3), ori(i).z));
    EXPECT_EQ(s.shape(i), shp(i));
    EXPECT_EQ(s.colour(i), col(i));
    EXPECT_EQ(s.id(i), ids(i));
    const SuperQuadric& sq = kShapes[static_cast<std::size_t>(shp(i))];
    EXPECT_EQ(s.semi_axes(i, 0), sq.a);
    EXPECT_EQ(s.semi_axes(i, 1), sq.b);
    EXPECT_EQ(s.semi_axes(i, 2), sq.c);
    EXPECT_EQ(s.exponents(i, 0), sq.n1);
    EXPECT_EQ(s.exponents(i, 1), sq.n2);
  }
  ASSERT_EQ(s.shape_table.size(), kShapes.size());

  // The observer view of the same data, with shape volumes from the table.
  sqdem::Box box{{0, 0, 0}, {0.1, 0.2, 0.4}, {true, false, true}};
  const sqdem::ParticleFrame frame = s.frame(box);
  EXPECT_EQ(frame.size(), s.size());
  EXPECT_EQ(frame.step, 77);
  EXPECT_EQ(frame.position.data(), s.position.data());  // a view, not a copy
  EXPECT_EQ(frame.orientation(5, 2), s.quaternion(5, 2));
  ASSERT_EQ(frame.shape_volume.size(), kShapes.size());
  // Closed form for the two ellipsoids; quadrature behind superquadric_volume
  // is converged far below 1e-12 relative for n = 2.
  for (std::size_t k = 0; k < 2; ++k) {
    const double exact = 4.0 / 3.0 * M_PI * kShapes[k].a * kShapes[k].b * kShapes[k].c;
    EXPECT_NEAR(frame.shape_volume[k], exact, 1e-12 * exact) << k;
  }
  // A blockier shape fills more of its bounding box than the ellipsoid.
  EXPECT_GT(frame.shape_volume[2], 4.0 / 3.0 * M_PI * 3e-3 * 2e-3 * 1e-3);
  EXPECT_LT(frame.shape_volume[2], 8.0 * 3e-3 * 2e-3 * 1e-3);
  fs::remove_all(dir);
}

// A short run: the XDMF is valid after every snapshot (ParaView may open it
// at any moment), names only existing datasets with the right shapes, and
// the listing is in time order. No temporary file survives.
TEST(Snapshots, XdmfSeriesIsConsistentAfterEveryWrite) {
  const fs::path dir = scratch_dir("snap_xdmf");
  sqdem::io::SnapshotWriter writer(dir, kShapes);
  const std::size_t counts[] = {5, 0, 12, 12, 40};
  for (std::size_t k = 0; k < 5; ++k) {
    const auto state = awkward_state(counts[k], 100 + k, 3);
    writer.write(state, 1e-3 * static_cast<double>(k + 1) / 3.0, static_cast<long>(1000 * k));
    SCOPED_TRACE("after snapshot " + std::to_string(k));
    check_xdmf(dir, writer.snapshots());
    EXPECT_TRUE(files_ending_with(dir, ".tmp").empty());
  }
  // A time that does not increase would make the series play backwards.
  EXPECT_THROW(writer.write(awkward_state(2, 9, 3), 1e-3 * 5.0 / 3.0, 5000), std::runtime_error);
  EXPECT_FALSE(fs::exists(sqdem::io::snapshot_path(dir, 5000)));
  const auto listed = sqdem::io::list_snapshots(dir);
  ASSERT_EQ(listed.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(listed[k].step, static_cast<long>(1000 * k));
    EXPECT_EQ(listed[k].particles, counts[k]);
    EXPECT_EQ(listed[k].time, 1e-3 * static_cast<double>(k + 1) / 3.0);
  }
  fs::remove_all(dir);
}

// Restart from a checkpoint at step 2000: a new writer adopts the existing
// series, and rewriting step 2000 drops the abandoned later snapshots.
TEST(Snapshots, RestartDropsSnapshotsFromTheAbandonedFuture) {
  const fs::path dir = scratch_dir("snap_restart");
  {
    sqdem::io::SnapshotWriter writer(dir, kShapes);
    for (long k = 0; k < 4; ++k) writer.write(awkward_state(4, 1, 3), 0.1 * static_cast<double>(k), 1000 * k);
  }
  sqdem::io::SnapshotWriter again(dir, kShapes);
  ASSERT_EQ(again.snapshots().size(), 4u);
  again.write(awkward_state(6, 2, 3), 0.2, 2000);
  const auto listed = sqdem::io::list_snapshots(dir);
  ASSERT_EQ(listed.size(), 3u);
  EXPECT_EQ(listed[2].step, 2000);
  EXPECT_EQ(listed[2].particles, 6u);
  EXPECT_FALSE(fs::exists(sqdem::io::snapshot_path(dir, 3000)));
  check_xdmf(dir, listed);
  fs::remove_all(dir);
}

TEST(Snapshots, BadShapeIndexIsAnErrorNamingTheParticle) {
  const fs::path dir = scratch_dir("snap_badshape");
  sqdem::io::SnapshotWriter writer(dir, kShapes);
  writer.write(awkward_state(3, 1, 3), 0.0, 0);
  auto state = awkward_state(3, 1, 3);
  auto shp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.shape);
  auto ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.id);
  shp(2) = 3;
  Kokkos::deep_copy(state.shape, shp);
  try {
    writer.write(state, 1.0, 10);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("particle " + std::to_string(ids(2))), std::string::npos) << msg;
    EXPECT_NE(msg.find("shape index 3"), std::string::npos) << msg;
  }
  EXPECT_EQ(sqdem::io::list_snapshots(dir).size(), 1u);
  check_xdmf(dir, writer.snapshots());
  EXPECT_TRUE(files_ending_with(dir, ".tmp").empty());
  fs::remove_all(dir);
}

TEST(Snapshots, ReaderNamesTheFileAndTheMissingDataset) {
  const fs::path dir = scratch_dir("snap_reader");
  const fs::path file = dir / "partial.h5";
  const hid_t f = H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t space = H5Screate(H5S_SCALAR);
  double t = 1.0;
  long long step = 3;
  hid_t a = H5Acreate2(f, "time", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_DOUBLE, &t);
  H5Aclose(a);
  a = H5Acreate2(f, "step", H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_LLONG, &step);
  H5Aclose(a);
  const hsize_t n = 2;
  const hid_t s1 = H5Screate_simple(1, &n, nullptr);
  const long long ids[2] = {1, 2};
  const hid_t d = H5Dcreate2(f, "id", H5T_STD_I64LE, s1, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(d, H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, ids);
  H5Dclose(d);
  H5Sclose(s1);
  H5Sclose(space);
  H5Fclose(f);
  try {
    sqdem::io::read_snapshot(file);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("'position'"), std::string::npos) << msg;
  }
  fs::remove_all(dir);
}

}  // namespace
