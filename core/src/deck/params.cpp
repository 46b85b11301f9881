#include "sqdem/params.hpp"

namespace sqdem {

Params::Params(YAML::Node resolved, YAML::Node input, std::string path,
               std::shared_ptr<const std::string> file,
               std::shared_ptr<const std::vector<std::string>> overridden)
    : resolved_(std::move(resolved)),
      input_(std::move(input)),
      path_(std::move(path)),
      file_(std::move(file)),
      overridden_(std::move(overridden)) {}

YAML::Node Params::lookup(const std::string& key) const {
  const YAML::Node& const_node = resolved_;  // const access never inserts
  YAML::Node value = const_node[key];
  if (!value.IsDefined() || value.IsNull())
    throw std::logic_error("parameter '" + key_path(key) + "' is not in the validated deck (schema bug)");
  return value;
}

bool Params::has(const std::string& key) const {
  if (!resolved_.IsMap()) return false;
  const YAML::Node& const_node = resolved_;
  YAML::Node value = const_node[key];
  return value.IsDefined() && !value.IsNull();
}

double Params::real(const std::string& key) const { return lookup(key).as<double>(); }
long Params::integer(const std::string& key) const { return lookup(key).as<long>(); }
bool Params::boolean(const std::string& key) const { return lookup(key).as<bool>(); }
std::string Params::string(const std::string& key) const { return lookup(key).as<std::string>(); }
std::vector<double> Params::reals(const std::string& key) const {
  return lookup(key).as<std::vector<double>>();
}
std::vector<std::string> Params::strings(const std::string& key) const {
  return lookup(key).as<std::vector<std::string>>();
}

namespace {
// The input node of a defaulted key does not exist (an invalid node, on
// which yaml-cpp throws), hence the IsDefined() guards.
YAML::Node child_of(const YAML::Node& node, const std::string& key) {
  if (!node.IsDefined() || !node.IsMap()) return YAML::Node();
  return node[key];
}
YAML::Node element_of(const YAML::Node& node, std::size_t i) {
  if (!node.IsDefined() || !node.IsSequence() || i >= node.size()) return YAML::Node();
  return node[i];
}
}  // namespace

Params Params::section(const std::string& key) const {
  return Params(lookup(key), child_of(input_, key), key_path(key), file_, overridden_);
}

std::vector<Params> Params::list(const std::string& key) const {
  const YAML::Node items = lookup(key);
  const YAML::Node written = child_of(input_, key);
  std::vector<Params> out;
  for (std::size_t i = 0; i < items.size(); ++i)
    out.emplace_back(items[i], element_of(written, i), key_path(key) + "." + std::to_string(i), file_,
                     overridden_);
  return out;
}

std::string Params::where(const std::string& key) const {
  // A value given with --set has no place in the deck file.
  const std::string full = key.empty() ? path_ : key_path(key);
  if (overridden_)
    for (const auto& o : *overridden_)
      if (full == o || full.rfind(o + ".", 0) == 0) return "--set " + o + ": " + full;
  // A key the deck does not write (a default) is located at its section.
  // (A missing key of a const map is an invalid node that reset() would
  // throw on, so the two candidates are separate nodes.)
  const YAML::Node own = key.empty() ? input_ : child_of(input_, key);
  const auto placed = [](const YAML::Node& n) { return n.IsDefined() && !n.IsNull() && n.Mark().line >= 0; };
  const YAML::Node& at = placed(own) ? own : input_;
  std::string loc = file_ ? *file_ : std::string("<deck>");
  if (placed(at))
    loc += ":" + std::to_string(at.Mark().line + 1) + ":" + std::to_string(at.Mark().column + 1);
  return loc + ": " + (key.empty() ? path_ : key_path(key));
}

}  // namespace sqdem
