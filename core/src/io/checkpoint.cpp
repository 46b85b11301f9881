#include "sqdem/io/checkpoint.hpp"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <system_error>
#include <tuple>
#include <type_traits>

#include "hdf5_helpers.hpp"
#include "sqdem/dem/particle_fields.hpp"

namespace sqdem::io {

namespace fs = std::filesystem;
using detail::Hid;
using detail::Ranks;

namespace {

constexpr const char* kFormat = "sqdem-checkpoint";
constexpr std::int64_t kVersion = 2;  // 2: collective, "ranks" and "particle_rows"; 1 is still read

std::size_t product(const std::vector<std::size_t>& shape) {
  std::size_t n = 1;
  for (std::size_t d : shape) n *= d;
  return n;
}

std::size_t value_count(const ExtraArray& a) {
  return std::visit([](const auto& v) { return v.size(); }, a.values);
}

void validate(const std::vector<ExtraArray>& extras) {
  std::set<std::string> names;
  for (const ExtraArray& a : extras) {
    if (a.name.empty() || a.name.find('/') != std::string::npos || a.name == ".")
      throw std::runtime_error("checkpoint extra array name '" + a.name +
                               "' must be non-empty and hold no '/'");
    if (!names.insert(a.name).second)
      throw std::runtime_error("checkpoint extra array '" + a.name + "' given twice");
    if (product(a.shape) != value_count(a))
      throw std::runtime_error("checkpoint extra array '" + a.name + "' has " +
                               std::to_string(value_count(a)) + " values but its shape holds " +
                               std::to_string(product(a.shape)));
  }
}

// Every field of the particle list (for_each_particle_field), as an
// n x components dataset (n for one component) of its own element type:
// by rank, this rank's rows after the lower ranks'; else rank 0's rows.
void write_particles(hid_t file, const dem::ParticleState& p, bool by_rank, const Ranks& ranks, hid_t dxpl) {
  Hid group = detail::create_group(file, "particles", false);
  const hid_t g = group.get();
  unsigned long long local = p.size();
  hsize_t offset = 0, n = local;
  if (by_rank) {
    std::tie(offset, n) = ranks.place(local);
  } else {
    if (ranks.size > 1) MPI_Bcast(&local, 1, MPI_UNSIGNED_LONG_LONG, 0, ranks.comm);
    n = local;
  }
  const hsize_t mine = by_rank || ranks.rank == 0 ? p.size() : 0;
  dem::for_each_particle_field(
      [&](const dem::ParticleFieldInfo& f, const auto& view) {
        constexpr int components = dem::particle_field_components<std::decay_t<decltype(view)>>;
        const auto rows = dem::field_rows(view);
        detail::write_rows(g, f.name,
                           components == 1 ? std::vector<hsize_t>{n} : std::vector<hsize_t>{n, components}, offset,
                           mine, rows.data(), dxpl);
      },
      p);
}

// The rows of `p` in id order (a "by-rank" file holds them rank after rank).
dem::ParticleState sorted_by_id(const dem::ParticleState& p) {
  const std::vector<std::int64_t> id = dem::field_rows(p.id);
  std::vector<std::size_t> order(id.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return id[a] < id[b]; });
  for (std::size_t k = 1; k < order.size(); ++k)
    if (id[order[k]] == id[order[k - 1]])
      throw std::runtime_error("particle id " + std::to_string(id[order[k]]) + " appears twice in particles/id");
  dem::ParticleState out(p.size());
  dem::ParticleState from = p;  // the same views; for_each_particle_field takes non-const states
  dem::for_each_particle_field(
      [&](const dem::ParticleFieldInfo&, auto& to, auto& in) { dem::set_field_rows(to, dem::field_rows(in, order)); },
      out, from);
  return out;
}

dem::ParticleState read_particles(hid_t file) {
  Hid group = detail::open_group(file, "particles");
  const hid_t g = group.get();
  // The id count sets n; every other field must have n rows.
  const long long n = static_cast<long long>(detail::read_array<std::int64_t>(g, "id", {-1}).size());
  dem::ParticleState p(static_cast<std::size_t>(n));
  dem::for_each_particle_field(
      [&](const dem::ParticleFieldInfo& f, auto& view) {
        using View = std::decay_t<decltype(view)>;
        constexpr int components = dem::particle_field_components<View>;
        dem::set_field_rows(
            view, detail::read_array<dem::ParticleFieldScalar<View>>(
                      g, f.name,
                      components == 1 ? std::vector<long long>{n} : std::vector<long long>{n, components}));
      },
      p);
  return p;
}

void write_extras(hid_t file, const std::vector<ExtraArray>& extras, const Ranks& ranks, hid_t dxpl) {
  Hid group = detail::create_group(file, "extra", true);
  for (const ExtraArray& a : extras) {
    std::vector<hsize_t> dims(a.shape.begin(), a.shape.end());
    const hsize_t local = dims.empty() ? 1 : dims[0];
    hsize_t offset = 0, rows = ranks.rank == 0 ? local : 0;
    const ExtraArray::Spread spread = dims.empty() ? ExtraArray::Spread::shared : a.spread;
    if (spread == ExtraArray::Spread::rows) {
      std::tie(offset, dims[0]) = ranks.place(local);
      rows = local;
    } else if (spread == ExtraArray::Spread::placed) {
      offset = a.row_offset, dims[0] = a.global_rows, rows = local;
      if (offset + rows > a.global_rows)
        throw std::runtime_error("checkpoint extra array '" + a.name + "': rows " + std::to_string(offset) + "-" +
                                 std::to_string(offset + rows) + " of " + std::to_string(a.global_rows));
    }
    const void* data = a.holds_doubles() ? static_cast<const void*>(a.as_doubles().data())
                                         : static_cast<const void*>(a.as_integers().data());
    detail::write_rows(group.get(), a.name, dims,
                       a.holds_doubles() ? detail::Element::Float64 : detail::Element::Int64, offset, rows, data,
                       dxpl);
    if (spread == ExtraArray::Spread::rows) {
      Hid set(H5Dopen2(group.get(), a.name.c_str(), H5P_DEFAULT), H5Dclose);
      if (!set.valid()) detail::fail("cannot open HDF5 dataset " + a.name);
      detail::write_attribute(set.get(), "rank_rows", ranks.every(static_cast<std::int64_t>(local)));
    }
  }
}

std::vector<ExtraArray> read_extras(hid_t file) {
  Hid group = detail::open_group(file, "extra");
  H5G_info_t info;
  if (H5Gget_info(group.get(), &info) < 0) detail::fail("cannot list group extra");
  std::vector<ExtraArray> extras;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t len =
        H5Lget_name_by_idx(group.get(), ".", H5_INDEX_CRT_ORDER, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) detail::fail("cannot list group extra");
    std::string name(static_cast<std::size_t>(len) + 1, '\0');
    H5Lget_name_by_idx(group.get(), ".", H5_INDEX_CRT_ORDER, H5_ITER_INC, i, name.data(), name.size(),
                       H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(len));
    const detail::DatasetInfo d = detail::dataset_info(group.get(), name);
    const std::vector<long long> expected(d.dims.begin(), d.dims.end());
    std::vector<std::size_t> shape(d.dims.begin(), d.dims.end());
    if (d.element == detail::Element::Float64)
      extras.push_back(
          ExtraArray::doubles(name, shape, detail::read_array<double>(group.get(), name, expected)));
    else if (d.element == detail::Element::Int64)
      extras.push_back(
          ExtraArray::integers(name, shape, detail::read_array<std::int64_t>(group.get(), name, expected)));
    else
      throw std::runtime_error("extra array '" + name + "' is neither float64 nor int64");
    for (std::int64_t r : detail::read_int_array_attribute(group.get(), name, "rank_rows"))
      extras.back().rank_rows.push_back(static_cast<std::size_t>(r));
  }
  return extras;
}

std::string file_name(const char* stem, long step) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%s_%010ld.h5", stem, step);
  return buf;
}

// Set by the signal handler; lock-free, so the store is async-signal-safe.
std::atomic<int> g_requested_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "signal flag must be lock-free");

// The first SIGINT or SIGTERM asks for a checkpoint; a second one (of either
// kind) while that request is pending ends the process at once with the
// signal's default action, so a run stuck anywhere can still be stopped.
void on_signal(int signal_number) {
  int none = 0;
  if (g_requested_signal.compare_exchange_strong(none, signal_number)) return;
  std::signal(signal_number, SIG_DFL);  // both async-signal-safe
  std::raise(signal_number);
}

}  // namespace

ExtraArray ExtraArray::doubles(std::string name, std::vector<std::size_t> shape, std::vector<double> values) {
  ExtraArray a;
  a.name = std::move(name);
  a.shape = std::move(shape);
  a.values = std::move(values);
  return a;
}

ExtraArray ExtraArray::integers(std::string name, std::vector<std::size_t> shape,
                                std::vector<std::int64_t> values) {
  ExtraArray a;
  a.name = std::move(name);
  a.shape = std::move(shape);
  a.values = std::move(values);
  return a;
}

const std::vector<double>& ExtraArray::as_doubles() const {
  if (!holds_doubles())
    throw std::runtime_error("checkpoint extra array '" + name + "' holds integers, not doubles");
  return std::get<std::vector<double>>(values);
}

const std::vector<std::int64_t>& ExtraArray::as_integers() const {
  if (holds_doubles())
    throw std::runtime_error("checkpoint extra array '" + name + "' holds doubles, not integers");
  return std::get<std::vector<std::int64_t>>(values);
}

const ExtraArray* CheckpointData::find_extra(const std::string& name) const {
  for (const ExtraArray& a : extras)
    if (a.name == name) return &a;
  return nullptr;
}

void write_checkpoint(const fs::path& path, const CheckpointData& data, MPI_Comm comm) {
  const fs::path temporary = detail::temporary_path(path);
  const Ranks ranks(comm);
  std::string problem;
  try {
    validate(data.extras);
    if (path.has_parent_path() && ranks.rank == 0) {
      std::error_code ec;
      fs::create_directories(path.parent_path(), ec);
      if (ec)
        throw std::runtime_error("cannot create directory " + path.parent_path().string() + ": " +
                                 ec.message());
    }
  } catch (const std::exception& e) {
    problem = e.what();
  }
  try {
    if (!ranks.all(problem.empty()))
      throw std::runtime_error(problem.empty() ? "it failed on another rank" : problem);
    detail::QuietHdf5Errors quiet;
    {
      // Every call below is collective: the same datasets and attributes on every rank.
      Hid file = detail::create_file(temporary, comm);
      const hid_t f = file.get();
      const Hid dxpl = detail::transfer_list(comm);
      detail::write_attribute(f, "format", std::string(kFormat));
      detail::write_attribute(f, "version", kVersion);
      detail::write_attribute(f, "time", data.time);
      detail::write_attribute(f, "step", static_cast<std::int64_t>(data.step));
      detail::write_attribute(f, "ranks", static_cast<std::int64_t>(ranks.size));
      detail::write_attribute(f, "particle_rows", std::string(data.particles_by_rank ? "by-rank" : "solver"));
      const std::vector<std::uint8_t> rng(data.rng_state.begin(), data.rng_state.end());
      detail::write_rows(f, "rng_state", {rng.size()}, 0, ranks.rank == 0 ? rng.size() : 0, rng.data(), dxpl.get());
      if (!data.deck.empty()) {
        const std::vector<std::uint8_t> deck(data.deck.begin(), data.deck.end());
        detail::write_rows(f, "deck", {deck.size()}, 0, ranks.rank == 0 ? deck.size() : 0, deck.data(),
                           dxpl.get());
      }
      write_particles(f, data.particles, data.particles_by_rank, ranks, dxpl.get());
      write_extras(f, data.extras, ranks, dxpl.get());
      if (!file.close()) detail::fail("cannot finish HDF5 file " + temporary.string());
    }
    // Rank 0 syncs and renames once every rank's data is in the file.
    if (ranks.rank == 0) try {
        detail::commit_file(temporary, path, true);
      } catch (const std::exception& e) {
        problem = e.what();
      }
    int committed = problem.empty() ? 1 : 0;
    if (ranks.size > 1) MPI_Bcast(&committed, 1, MPI_INT, 0, comm);
    if (!committed) throw std::runtime_error(problem.empty() ? "rank 0 could not commit it" : problem);
  } catch (const std::exception& e) {
    if (ranks.rank == 0) {
      std::error_code ec;
      fs::remove(temporary, ec);
    }
    throw std::runtime_error("cannot write checkpoint " + path.string() + ": " + e.what());
  }
}

CheckpointData read_checkpoint(const fs::path& path) {
  try {
    detail::QuietHdf5Errors quiet;
    Hid file = detail::open_file_read(path);
    const hid_t f = file.get();
    if (detail::read_string_attribute(f, "format") != kFormat)
      throw std::runtime_error("not an sqdem checkpoint");
    const std::int64_t version = detail::read_int_attribute(f, "version");
    if (version != kVersion && version != 1)
      throw std::runtime_error("checkpoint format version " + std::to_string(version) +
                               ", this build reads 1 and " + std::to_string(kVersion));
    CheckpointData data;
    data.time = detail::read_double_attribute(f, "time");
    data.step = static_cast<long>(detail::read_int_attribute(f, "step"));
    const std::vector<std::uint8_t> rng = detail::read_array<std::uint8_t>(f, "rng_state", {-1});
    data.rng_state.assign(rng.begin(), rng.end());
    if (H5Lexists(f, "deck", H5P_DEFAULT) > 0) {  // checkpoints before the deck was kept have none
      const std::vector<std::uint8_t> deck = detail::read_array<std::uint8_t>(f, "deck", {-1});
      data.deck.assign(deck.begin(), deck.end());
    }
    if (version >= 2) {
      data.ranks = static_cast<int>(detail::read_int_attribute(f, "ranks"));
      data.particles_by_rank = detail::read_string_attribute(f, "particle_rows") == "by-rank";
    }
    data.particles = read_particles(f);
    if (data.particles_by_rank) data.particles = sorted_by_id(data.particles);
    data.extras = read_extras(f);
    return data;
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot read checkpoint " + path.string() + ": " + e.what());
  }
}

fs::path checkpoint_path(const fs::path& run_dir, long step) {
  return run_dir / "checkpoints" / file_name("checkpoint", step);
}

std::optional<fs::path> latest_checkpoint(const fs::path& run_dir) {
  const fs::path dir = run_dir / "checkpoints";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return std::nullopt;
  std::optional<fs::path> best;
  // Zero-padded steps: the lexicographically last name is the latest step.
  for (const fs::directory_entry& f : fs::directory_iterator(dir)) {
    const std::string name = f.path().filename().string();
    if (!f.is_regular_file() || name.rfind("checkpoint_", 0) != 0 || f.path().extension() != ".h5") continue;
    if (!best || name > best->filename().string()) best = f.path();
  }
  return best;
}

std::vector<fs::path> checkpoints_newest_first(const fs::path& run_dir) {
  std::vector<fs::path> out;
  const fs::path dir = run_dir / "checkpoints";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const fs::directory_entry& f : fs::directory_iterator(dir, ec)) {
    const std::string name = f.path().filename().string();
    if (f.is_regular_file() && name.rfind("checkpoint_", 0) == 0 && f.path().extension() == ".h5")
      out.push_back(f.path());
  }
  // Zero-padded steps: name order is step order.
  std::sort(out.begin(), out.end(), [](const fs::path& a, const fs::path& b) {
    return a.filename().string() > b.filename().string();
  });
  return out;
}

void install_checkpoint_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  for (int s : {SIGINT, SIGTERM})
    if (sigaction(s, &action, nullptr) != 0)
      throw std::runtime_error("cannot install the handler for signal " + std::to_string(s));
}

bool checkpoint_requested() { return g_requested_signal.load() != 0; }

int checkpoint_signal() { return g_requested_signal.load(); }

void clear_checkpoint_request() { g_requested_signal.store(0); }

}  // namespace sqdem::io
