#pragma once
// Synthetic particle frames for the mixing/dispersion tests: owning host
// views, a ParticleFrame over them, observers built through the registry,
// and a reader for monitors/<name>.csv.
#include <unistd.h>
#include <Kokkos_Core.hpp>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "monitor_csv.hpp"
#include "sqdem/deck.hpp"
#include "sqdem/observer.hpp"
#include "sqdem/registry.hpp"

namespace mixing_test {

// The core's owner of frame arrays, with test conveniences: ids 0..n-1,
// identity orientations, unit shape volume.
struct OwnedFrame : sqdem::ParticleFrameData {
  explicit OwnedFrame(std::size_t n) : sqdem::ParticleFrameData(n) {
    shape_volume = {1.0};
    for (std::size_t i = 0; i < n; ++i) {
      id(i) = static_cast<std::int64_t>(i);
      orientation(i, 0) = 1.0;
    }
  }
  std::size_t size() const { return id.extent(0); }
  void set(std::size_t i, const sqdem::Vec3& x) {
    position(i, 0) = x.x;
    position(i, 1) = x.y;
    position(i, 2) = x.z;
  }
  sqdem::ParticleFrame frame(double t, long s = 0) const {
    sqdem::ParticleFrame f = sqdem::ParticleFrameData::frame();
    f.time = t;
    f.step = s;
    return f;
  }
  // Copy with particle k of the copy being particle order[k] of this one.
  OwnedFrame permuted(const std::vector<std::size_t>& order) const {
    OwnedFrame out(size());
    out.box = box;
    out.shape_volume = shape_volume;
    for (std::size_t k = 0; k < order.size(); ++k) {
      const std::size_t i = order[k];
      for (int a = 0; a < 3; ++a) {
        out.position(k, a) = position(i, a);
        out.image(k, a) = image(i, a);
      }
      out.shape(k) = shape(i);
      out.colour(k) = colour(i);
      out.id(k) = id(i);
    }
    return out;
  }
};

// Observer from a deck snippet `{model: ..., ...}` through the registry.
inline std::unique_ptr<sqdem::Observer> make_observer(const std::string& body) {
  sqdem::Schema wrapper("test", "test");
  wrapper.model("observer", "observer", std::nullopt, "observer under test").is_required();
  const auto deck =
      sqdem::Deck::load_string("observer:\n" + body, "test.yaml", wrapper, sqdem::Registry::global());
  return sqdem::Registry::global().create<sqdem::Observer>("observer", deck.root().section("observer"));
}

// A fresh run directory under the system temporary directory, removed
// afterwards unless SQDEM_KEEP_TEST_OUTPUT is set (to look at the CSVs).
class TemporaryRun {
 public:
  explicit TemporaryRun(const std::string& tag)
      : dir_(std::filesystem::temp_directory_path() /
             ("sqdem_mixing_" + tag + "_" + std::to_string(static_cast<long>(::getpid())))) {
    std::filesystem::remove_all(dir_);
    run_ = std::make_unique<sqdem::io::RunDirectory>(dir_, true);
  }
  ~TemporaryRun() {
    run_.reset();
    std::error_code ignored;
    if (std::getenv("SQDEM_KEEP_TEST_OUTPUT") == nullptr) std::filesystem::remove_all(dir_, ignored);
  }
  TemporaryRun(const TemporaryRun&) = delete;
  TemporaryRun& operator=(const TemporaryRun&) = delete;
  sqdem::io::RunDirectory& operator*() { return *run_; }
  sqdem::io::RunDirectory* operator->() { return run_.get(); }

 private:
  std::filesystem::path dir_;
  std::unique_ptr<sqdem::io::RunDirectory> run_;
};

inline TemporaryRun temporary_run(const std::string& tag) { return TemporaryRun(tag); }

// monitors CSV: columns by name (units row skipped).
inline std::map<std::string, std::vector<double>> read_csv(const std::filesystem::path& file) {
  return sqdem_test::read_monitor_csv(file);
}

}  // namespace mixing_test
