#pragma once
// Private HDF5 helpers shared by the snapshot, checkpoint and gas-field code: RAII
// handles, typed dataset/attribute I/O with the error text HDF5 reports,
// the temporary-name-then-rename discipline, and collective (MPI-IO) writes
// of row blocks. HDF5 stays out of public
// headers (DESIGN.md), so this header lives next to the .cpp files.
#include <hdf5.h>
#include <mpi.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <Kokkos_Core.hpp>

namespace sqdem::io::detail {

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Hid {
 public:
  using Closer = herr_t (*)(hid_t);
  Hid() = default;
  Hid(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  Hid(Hid&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = H5I_INVALID_HID; }
  Hid& operator=(Hid&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      closer_ = o.closer_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  ~Hid() { reset(); }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now and reports whether HDF5 accepted the close (a file close
  // is where buffered data reaches the disk, so its failure matters).
  bool close() {
    const bool ok = !valid() || closer_(id_) >= 0;
    id_ = H5I_INVALID_HID;
    return ok;
  }

 private:
  void reset() {
    if (valid()) closer_(id_);
    id_ = H5I_INVALID_HID;
  }
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Element types sqdem stores (little-endian IEEE / two's complement; on
// this platform the memory and file types coincide, so HDF5 copies bytes
// without conversion and doubles round-trip bit-exact).
enum class Element { Float64, Int32, Int64, UInt8 };
template <class T>
constexpr Element element_of();
template <>
constexpr Element element_of<double>() {
  return Element::Float64;
}
template <>
constexpr Element element_of<std::int32_t>() {
  return Element::Int32;
}
template <>
constexpr Element element_of<std::int64_t>() {
  return Element::Int64;
}
template <>
constexpr Element element_of<std::uint8_t>() {
  return Element::UInt8;
}

struct DatasetInfo {
  std::vector<hsize_t> dims;  // empty: scalar
  Element element = Element::Float64;
  std::size_t count() const;
};

// While alive, HDF5 does not print its error stack to stderr; failures
// become exceptions whose text carries the HDF5 messages instead.
class QuietHdf5Errors {
 public:
  QuietHdf5Errors() {
    H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, function_, data_); }
  QuietHdf5Errors(const QuietHdf5Errors&) = delete;
  QuietHdf5Errors& operator=(const QuietHdf5Errors&) = delete;

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
};

// The most specific message on HDF5's error stack; for a failed open it
// carries the operating-system reason, e.g. "Permission denied".
inline std::string hdf5_error_text() {
  std::string text;
  const auto collect = [](unsigned n, const H5E_error2_t* err, void* out) -> herr_t {
    auto& s = *static_cast<std::string*>(out);
    if (n == 0 && err->desc) s = err->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect, &text);
  return text;
}

// Throws std::runtime_error("<what>: <HDF5 message>").
[[noreturn]] inline void fail(const std::string& what) {
  const std::string reason = hdf5_error_text();
  throw std::runtime_error(what + (reason.empty() ? std::string() : ": " + reason));
}

inline Hid create_file(const std::filesystem::path& path) {
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) fail("cannot create HDF5 file " + path.string());
  return Hid(f, H5Fclose);
}

inline Hid open_file_read(const std::filesystem::path& path) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) fail("cannot open HDF5 file " + path.string());
  return Hid(f, H5Fclose);
}

// The ranks of `comm`, 1 when MPI is not initialised (a tool that writes
// files of its own, e.g. a test's sample run directory).
inline int comm_size(MPI_Comm comm) {
  int initialised = 0, size = 1;
  MPI_Initialized(&initialised);
  if (initialised) MPI_Comm_size(comm, &size);
  return size;
}

// The ranks of one collective write and where each rank's rows go.
struct Ranks {
  MPI_Comm comm;
  int rank = 0, size = 1;
  explicit Ranks(MPI_Comm c) : comm(c), size(comm_size(c)) {
    if (size > 1) MPI_Comm_rank(c, &rank);
  }
  // This rank's first row and the total of `rows` over the ranks (an exclusive scan).
  std::pair<hsize_t, hsize_t> place(hsize_t rows) const {
    unsigned long long mine = rows, before = 0, total = rows;
    if (size > 1) {
      MPI_Exscan(&mine, &before, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm);
      MPI_Allreduce(&mine, &total, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, comm);
    }
    return {rank == 0 ? 0 : before, total};
  }
  std::vector<std::int64_t> every(std::int64_t value) const {
    std::vector<std::int64_t> all(static_cast<std::size_t>(size), value);
    if (size > 1) MPI_Allgather(&value, 1, MPI_INT64_T, all.data(), 1, MPI_INT64_T, comm);
    return all;
  }
  // True on every rank if `ok` on all (collective): a failure on one rank fails the write on all.
  bool all(bool ok) const {
    int v = ok ? 1 : 0;
    if (size > 1) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_INT, MPI_MIN, comm);
    return v != 0;
  }
};

// Creates `path` for a write by every rank of `comm` (MPI-IO; the default
// driver on one rank). Collective.
inline Hid create_file(const std::filesystem::path& path, MPI_Comm comm) {
  if (comm_size(comm) == 1) return create_file(path);
  Hid fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!fapl.valid() || H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL) < 0)
    fail("cannot set up MPI-IO for " + path.string());
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get());
  if (f < 0) fail("cannot create HDF5 file " + path.string());
  return Hid(f, H5Fclose);
}

// The transfer list of a write over `comm`: collective MPI-IO on several
// ranks, the default on one.
inline Hid transfer_list(MPI_Comm comm) {
  Hid dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
  if (!dxpl.valid() || (comm_size(comm) > 1 && H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE) < 0))
    fail("cannot set up a collective HDF5 transfer");
  return dxpl;
}

// `track_order`: iterate members in creation order (not by name) on read.
inline Hid create_group(hid_t parent, const std::string& name, bool track_order) {
  Hid plist(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
  if (track_order) H5Pset_link_creation_order(plist.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
  const hid_t g = H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, plist.get(), H5P_DEFAULT);
  if (g < 0) fail("cannot create HDF5 group " + name);
  return Hid(g, H5Gclose);
}

inline Hid open_group(hid_t parent, const std::string& name) {
  const hid_t g = H5Gopen2(parent, name.c_str(), H5P_DEFAULT);
  if (g < 0) fail("missing HDF5 group " + name);
  return Hid(g, H5Gclose);
}

inline bool has_link(hid_t parent, const std::string& name) {
  return H5Lexists(parent, name.c_str(), H5P_DEFAULT) > 0;
}

inline hid_t memory_type(Element e) {
  switch (e) {
    case Element::Float64:
      return H5T_NATIVE_DOUBLE;
    case Element::Int32:
      return H5T_NATIVE_INT32;
    case Element::Int64:
      return H5T_NATIVE_INT64;
    case Element::UInt8:
      return H5T_NATIVE_UINT8;
  }
  return H5T_NATIVE_DOUBLE;
}

inline hid_t file_type(Element e) {
  switch (e) {
    case Element::Float64:
      return H5T_IEEE_F64LE;
    case Element::Int32:
      return H5T_STD_I32LE;
    case Element::Int64:
      return H5T_STD_I64LE;
    case Element::UInt8:
      return H5T_STD_U8LE;
  }
  return H5T_IEEE_F64LE;
}

inline const char* element_name(Element e) {
  switch (e) {
    case Element::Float64:
      return "float64";
    case Element::Int32:
      return "int32";
    case Element::Int64:
      return "int64";
    case Element::UInt8:
      return "uint8";
  }
  return "?";
}

inline std::size_t DatasetInfo::count() const {
  std::size_t n = 1;
  for (hsize_t d : dims) n *= static_cast<std::size_t>(d);
  return n;
}

inline Hid make_dataspace(const std::vector<hsize_t>& dims) {
  const hid_t s = dims.empty() ? H5Screate(H5S_SCALAR)
                               : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  if (s < 0) fail("cannot create HDF5 dataspace");
  return Hid(s, H5Sclose);
}

inline void write_raw(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
                      Element element, const void* data) {
  Hid space = make_dataspace(dims);
  Hid set(H5Dcreate2(parent, name.c_str(), file_type(element), space.get(), H5P_DEFAULT, H5P_DEFAULT,
                     H5P_DEFAULT),
          H5Dclose);
  if (!set.valid()) fail("cannot create HDF5 dataset " + name);
  DatasetInfo info{dims, element};
  if (info.count() > 0 && H5Dwrite(set.get(), memory_type(element), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail("cannot write HDF5 dataset " + name);
  if (!set.close()) fail("cannot close HDF5 dataset " + name);
}

template <class T>
void write_array(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims, const T* data) {
  write_raw(parent, name, dims, element_of<T>(), data);
}

// Creates dataset `name` of `dims` (collective) and writes this rank's rows
// [row_offset, row_offset + rows) along dims[0] from `data` (rows x the
// other extents); a rank with none writes nothing. A scalar is written by
// the ranks with rows > 0. `dxpl`: transfer_list() of the file's ranks.
inline void write_rows(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims,
                       Element element, hsize_t row_offset, hsize_t rows, const void* data, hid_t dxpl) {
  Hid space = make_dataspace(dims);
  Hid set(H5Dcreate2(parent, name.c_str(), file_type(element), space.get(), H5P_DEFAULT, H5P_DEFAULT,
                     H5P_DEFAULT),
          H5Dclose);
  if (!set.valid()) fail("cannot create HDF5 dataset " + name);
  const DatasetInfo info{dims, element};
  if (info.count() > 0) {
    std::vector<hsize_t> start(dims.size(), 0), count = dims;
    if (!dims.empty()) start[0] = row_offset, count[0] = rows;
    Hid mem = rows > 0 ? make_dataspace(count) : make_dataspace({1});
    if (rows > 0 && !dims.empty())
      H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    if (rows == 0) {
      H5Sselect_none(space.get());
      H5Sselect_none(mem.get());
    }
    static const double none = 0.0;  // HDF5 1.10 wants a buffer even for an empty selection
    if (H5Dwrite(set.get(), memory_type(element), mem.get(), space.get(), dxpl, rows > 0 ? data : &none) < 0)
      fail("cannot write HDF5 dataset " + name);
  }
  if (!set.close()) fail("cannot close HDF5 dataset " + name);
}

template <class T>
void write_rows(hid_t parent, const std::string& name, const std::vector<hsize_t>& dims, hsize_t row_offset,
                hsize_t rows, const T* data, hid_t dxpl) {
  write_rows(parent, name, dims, element_of<T>(), row_offset, rows, data, dxpl);
}

inline DatasetInfo dataset_info(hid_t parent, const std::string& name) {
  if (!has_link(parent, name)) throw std::runtime_error("missing dataset '" + name + "'");
  Hid set(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) fail("cannot open HDF5 dataset " + name);
  Hid space(H5Dget_space(set.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail("cannot read the shape of HDF5 dataset " + name);
  DatasetInfo info;
  info.dims.resize(static_cast<std::size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), info.dims.data(), nullptr);
  Hid type(H5Dget_type(set.get()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.get());
  const std::size_t size = H5Tget_size(type.get());
  if (cls == H5T_FLOAT && size == 8) {
    info.element = Element::Float64;
  } else if (cls == H5T_INTEGER && H5Tget_sign(type.get()) == H5T_SGN_2 && size == 4) {
    info.element = Element::Int32;
  } else if (cls == H5T_INTEGER && H5Tget_sign(type.get()) == H5T_SGN_2 && size == 8) {
    info.element = Element::Int64;
  } else if (cls == H5T_INTEGER && H5Tget_sign(type.get()) == H5T_SGN_NONE && size == 1) {
    info.element = Element::UInt8;
  } else {
    throw std::runtime_error("dataset '" + name + "' has an element type sqdem does not store");
  }
  return info;
}

inline void read_raw(hid_t parent, const std::string& name, Element element, void* data) {
  Hid set(H5Dopen2(parent, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) fail("cannot open HDF5 dataset " + name);
  if (H5Dread(set.get(), memory_type(element), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail("cannot read HDF5 dataset " + name);
}

// Reads `name`, requiring element type T and dims `expected` (entries < 0
// match any extent).
template <class T>
std::vector<T> read_array(hid_t parent, const std::string& name, const std::vector<long long>& expected,
                          std::vector<hsize_t>* dims_out = nullptr) {
  const DatasetInfo info = dataset_info(parent, name);
  if (info.element != element_of<T>())
    throw std::runtime_error("dataset '" + name + "' holds " + element_name(info.element) + ", expected " +
                             element_name(element_of<T>()));
  bool shape_ok = info.dims.size() == expected.size();
  for (std::size_t i = 0; shape_ok && i < expected.size(); ++i)
    shape_ok = expected[i] < 0 || static_cast<long long>(info.dims[i]) == expected[i];
  if (!shape_ok) {
    std::string got, want;
    for (hsize_t d : info.dims) got += (got.empty() ? "" : " x ") + std::to_string(d);
    for (long long d : expected)
      want += (want.empty() ? "" : " x ") + (d < 0 ? std::string("*") : std::to_string(d));
    throw std::runtime_error("dataset '" + name + "' has shape [" + got + "], expected [" + want + "]");
  }
  std::vector<T> values(info.count());
  if (!values.empty()) read_raw(parent, name, element_of<T>(), values.data());
  if (dims_out) *dims_out = info.dims;
  return values;
}

inline void write_scalar_attribute(hid_t object, const std::string& name, hid_t ftype, hid_t mtype,
                                   const void* value) {
  Hid space(H5Screate(H5S_SCALAR), H5Sclose);
  Hid attr(H5Acreate2(object, name.c_str(), ftype, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.valid() || H5Awrite(attr.get(), mtype, value) < 0) fail("cannot write HDF5 attribute " + name);
}

inline void write_attribute(hid_t object, const std::string& name, double value) {
  write_scalar_attribute(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

inline void write_attribute(hid_t object, const std::string& name, std::int64_t value) {
  write_scalar_attribute(object, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
}

inline void write_attribute(hid_t object, const std::string& name, const std::string& value) {
  Hid type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), std::max<std::size_t>(value.size(), 1));
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  std::string padded = value;
  padded.resize(std::max<std::size_t>(value.size(), 1), '\0');
  write_scalar_attribute(object, name, type.get(), type.get(), padded.data());
}

// A 1-D int64 attribute (every rank of a collective write passes the same values).
inline void write_attribute(hid_t object, const std::string& name, const std::vector<std::int64_t>& values) {
  Hid space = make_dataspace({std::max<hsize_t>(values.size(), 1)});
  Hid attr(H5Acreate2(object, name.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const std::int64_t zero = 0;
  if (!attr.valid() || H5Awrite(attr.get(), H5T_NATIVE_INT64, values.empty() ? &zero : values.data()) < 0)
    fail("cannot write HDF5 attribute " + name);
}

inline Hid open_attribute(hid_t object, const std::string& name) {
  if (H5Aexists(object, name.c_str()) <= 0) throw std::runtime_error("missing attribute '" + name + "'");
  Hid attr(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!attr.valid()) fail("cannot open HDF5 attribute " + name);
  return attr;
}

inline double read_double_attribute(hid_t object, const std::string& name) {
  Hid attr = open_attribute(object, name);
  double value = 0.0;
  if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value) < 0) fail("cannot read HDF5 attribute " + name);
  return value;
}

inline std::int64_t read_int_attribute(hid_t object, const std::string& name) {
  Hid attr = open_attribute(object, name);
  std::int64_t value = 0;
  if (H5Aread(attr.get(), H5T_NATIVE_INT64, &value) < 0) fail("cannot read HDF5 attribute " + name);
  return value;
}

// A 1-D int64 attribute of `name` in `parent` (empty if it has none).
inline std::vector<std::int64_t> read_int_array_attribute(hid_t parent, const std::string& dataset,
                                                         const std::string& name) {
  if (H5Aexists_by_name(parent, dataset.c_str(), name.c_str(), H5P_DEFAULT) <= 0) return {};
  Hid attr(H5Aopen_by_name(parent, dataset.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  Hid space(H5Aget_space(attr.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (!attr.valid() || n < 0) fail("cannot open HDF5 attribute " + dataset + "/" + name);
  std::vector<std::int64_t> values(static_cast<std::size_t>(n));
  if (n > 0 && H5Aread(attr.get(), H5T_NATIVE_INT64, values.data()) < 0)
    fail("cannot read HDF5 attribute " + dataset + "/" + name);
  return values;
}

inline std::string read_string_attribute(hid_t object, const std::string& name) {
  Hid attr = open_attribute(object, name);
  Hid type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
    throw std::runtime_error("attribute '" + name + "' is not a fixed-length string");
  std::string value(H5Tget_size(type.get()), '\0');
  if (H5Aread(attr.get(), type.get(), value.data()) < 0) fail("cannot read HDF5 attribute " + name);
  value.erase(value.find_last_not_of('\0') + 1);
  return value;
}

inline std::filesystem::path temporary_path(const std::filesystem::path& path) {
  return path.string() + ".tmp";
}

inline void sync_path(const std::filesystem::path& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0)
    throw std::runtime_error("cannot open " + path.string() + " to sync it: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw std::runtime_error("cannot sync " + path.string() + ": " + std::strerror(err));
}

inline void commit_file(const std::filesystem::path& temporary, const std::filesystem::path& target,
                        bool sync) {
  if (sync) sync_path(temporary, O_RDONLY);
  std::error_code ec;
  std::filesystem::rename(temporary, target, ec);
  if (ec)
    throw std::runtime_error("cannot rename " + temporary.string() + " to " + target.string() + ": " +
                             ec.message());
  // The directory entry must reach the disk too, or a crash can undo the rename.
  if (sync)
    sync_path(target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path(),
              O_RDONLY | O_DIRECTORY);
}

inline void write_text_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path temporary = temporary_path(path);
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(temporary, ec);
      throw std::runtime_error("cannot write " + temporary.string());
    }
  }
  commit_file(temporary, path, false);
}

// Device or host views of Vec3 / scalars as flat host vectors for HDF5
// (create_mirror_view_and_copy of a host view is a no-op).
template <class View>
std::vector<double> flatten_vec3(const View& view) {
  const auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
  std::vector<double> out(3 * v.extent(0));
  for (std::size_t i = 0; i < v.extent(0); ++i) {
    out[3 * i] = v(i).x;
    out[3 * i + 1] = v(i).y;
    out[3 * i + 2] = v(i).z;
  }
  return out;
}

template <class T, class View>
std::vector<T> flatten_scalars(const View& view) {
  const auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
  std::vector<T> out(v.extent(0));
  for (std::size_t i = 0; i < v.extent(0); ++i) out[i] = static_cast<T>(v(i));
  return out;
}

}  // namespace sqdem::io::detail
