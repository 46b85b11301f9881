// The smallest observer; built with -D_GLIBCXX_USE_CXX11_ABI=0 or
// -D_GLIBCXX_DEBUG its std::string or std::vector differ from the core's.
#include <sqdem/plugin/observer.hpp>
#include <sqdem/plugin/registration.hpp>

namespace {

class Probe : public sqdem::Observer {
 public:
  static sqdem::Schema schema() {
    sqdem::Schema s(PROBE_NAME, "ABI probe");
    s.string("name", std::string(PROBE_NAME), "name of this observer");
    s.real("every", 0.01, "s", "sampling interval").greater_than(0.0);
    return s;
  }
  explicit Probe(const sqdem::Params& p) : name_(p.string("name")), every_(p.real("every")) {}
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

SQDEM_PLUGIN(observer, PROBE_NAME, Probe)
