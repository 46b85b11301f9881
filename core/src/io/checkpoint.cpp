#include "sqdem/io/checkpoint.hpp"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <system_error>

#include "hdf5_helpers.hpp"
#include "sqdem/dem/particle_fields.hpp"

namespace sqdem::io {

namespace fs = std::filesystem;
using detail::Hid;

namespace {

constexpr const char* kFormat = "sqdem-checkpoint";
constexpr std::int64_t kVersion = 1;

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
// n x components dataset (n for one component) of its own element type.
void write_particles(hid_t file, const dem::ParticleState& p) {
  Hid group = detail::create_group(file, "particles", false);
  const hid_t g = group.get();
  const hsize_t n = p.size();
  dem::for_each_particle_field(
      [&](const dem::ParticleFieldInfo& f, const auto& view) {
        constexpr int components = dem::particle_field_components<std::decay_t<decltype(view)>>;
        const auto rows = dem::field_rows(view);
        detail::write_array(g, f.name,
                            components == 1 ? std::vector<hsize_t>{n} : std::vector<hsize_t>{n, components},
                            rows.data());
      },
      p);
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

void write_extras(hid_t file, const std::vector<ExtraArray>& extras) {
  Hid group = detail::create_group(file, "extra", true);
  for (const ExtraArray& a : extras) {
    const std::vector<hsize_t> dims(a.shape.begin(), a.shape.end());
    if (a.holds_doubles())
      detail::write_array(group.get(), a.name, dims, a.as_doubles().data());
    else
      detail::write_array(group.get(), a.name, dims, a.as_integers().data());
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
  return ExtraArray{std::move(name), std::move(shape), std::move(values)};
}

ExtraArray ExtraArray::integers(std::string name, std::vector<std::size_t> shape,
                                std::vector<std::int64_t> values) {
  return ExtraArray{std::move(name), std::move(shape), std::move(values)};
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

void write_checkpoint(const fs::path& path, const CheckpointData& data) {
  const fs::path temporary = detail::temporary_path(path);
  try {
    validate(data.extras);
    if (path.has_parent_path()) {
      std::error_code ec;
      fs::create_directories(path.parent_path(), ec);
      if (ec)
        throw std::runtime_error("cannot create directory " + path.parent_path().string() + ": " +
                                 ec.message());
    }
    detail::QuietHdf5Errors quiet;
    {
      Hid file = detail::create_file(temporary);
      const hid_t f = file.get();
      detail::write_attribute(f, "format", std::string(kFormat));
      detail::write_attribute(f, "version", kVersion);
      detail::write_attribute(f, "time", data.time);
      detail::write_attribute(f, "step", static_cast<std::int64_t>(data.step));
      const std::vector<std::uint8_t> rng(data.rng_state.begin(), data.rng_state.end());
      detail::write_array(f, "rng_state", {rng.size()}, rng.data());
      if (!data.deck.empty()) {
        const std::vector<std::uint8_t> deck(data.deck.begin(), data.deck.end());
        detail::write_array(f, "deck", {deck.size()}, deck.data());
      }
      write_particles(f, data.particles);
      write_extras(f, data.extras);
      if (!file.close()) detail::fail("cannot finish HDF5 file " + temporary.string());
    }
    detail::commit_file(temporary, path, true);
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove(temporary, ec);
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
    if (version != kVersion)
      throw std::runtime_error("checkpoint format version " + std::to_string(version) +
                               ", this build reads " + std::to_string(kVersion));
    CheckpointData data;
    data.time = detail::read_double_attribute(f, "time");
    data.step = static_cast<long>(detail::read_int_attribute(f, "step"));
    const std::vector<std::uint8_t> rng = detail::read_array<std::uint8_t>(f, "rng_state", {-1});
    data.rng_state.assign(rng.begin(), rng.end());
    if (H5Lexists(f, "deck", H5P_DEFAULT) > 0) {  // checkpoints before the deck was kept have none
      const std::vector<std::uint8_t> deck = detail::read_array<std::uint8_t>(f, "deck", {-1});
      data.deck.assign(deck.begin(), deck.end());
    }
    data.particles = read_particles(f);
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
