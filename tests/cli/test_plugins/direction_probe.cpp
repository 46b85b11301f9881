// An observer whose constructor rejects a zero `direction`, which no schema
// range can express: `sqdem check` must refuse it like `sqdem run`.
#include <cmath>
#include <stdexcept>

#include "sqdem/plugin/observer.hpp"
#include "sqdem/plugin/registration.hpp"

namespace {

class DirectionProbe : public sqdem::Observer {
 public:
  static sqdem::Schema schema() {
    sqdem::Schema s("direction-probe", "test observer: rejects a zero direction in its constructor");
    s.string("name", std::string("probe"), "name of this observer");
    s.real("every", 0.01, "s", "sampling interval").greater_than(0.0);
    s.reals("direction", 3, std::vector<double>{0.0, 0.0, 1.0}, "-", "a direction (not zero)");
    return s;
  }
  explicit DirectionProbe(const sqdem::Params& p) : name_(p.string("name")), every_(p.real("every")) {
    const auto d = p.reals("direction");
    if (std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) == 0.0)
      throw std::invalid_argument("direction must not be the zero vector");
  }
  std::string name() const override { return name_; }
  double interval() const override { return every_; }
  void start(const sqdem::io::RunDirectory&, const sqdem::ObserverComm&) override {}
  void sample(const sqdem::ParticleFrame&) override {}
  YAML::Node finish() override { return YAML::Node(YAML::NodeType::Map); }

 private:
  std::string name_;
  double every_;
};

}  // namespace

SQDEM_PLUGIN(observer, "direction-probe", DirectionProbe)
