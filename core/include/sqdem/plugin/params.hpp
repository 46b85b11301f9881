#pragma once
// Params: the validated, default-filled values of one model or deck section.
// Getters cannot fail on type (validation already checked); `where()` gives
// the input location of a key so later semantic checks can still point at
// the deck ("deck.yaml:12:5: particles.count: region too small ...").
#include <yaml-cpp/yaml.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace sqdem {

class Params {
 public:
  Params() = default;
  // `resolved` holds every key of the schema (defaults filled); `input` is the
  // node as written (for locations); `path` the dotted key path of this node.
  Params(YAML::Node resolved, YAML::Node input, std::string path, std::shared_ptr<const std::string> file,
         std::shared_ptr<const std::vector<std::string>> overridden = nullptr);

  bool has(const std::string& key) const;  // present in the resolved node (given or defaulted)
  double real(const std::string& key) const;
  long integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  std::string string(const std::string& key) const;
  std::vector<double> reals(const std::string& key) const;
  std::vector<std::string> strings(const std::string& key) const;
  Params section(const std::string& key) const;
  std::vector<Params> list(const std::string& key) const;

  const std::string& path() const { return path_; }
  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  // "file:line:col: <path.key>" of the key as written, or of this section if the key was defaulted.
  std::string where(const std::string& key = "") const;
  const YAML::Node& node() const { return resolved_; }

 private:
  YAML::Node lookup(const std::string& key) const;
  YAML::Node resolved_, input_;
  std::string path_;
  std::shared_ptr<const std::string> file_;
  std::shared_ptr<const std::vector<std::string>> overridden_;  // key paths set by --set
};

// Thrown by a model's constructor or a later check for a semantically bad
// value (e.g. min > max); the message is prefixed with Params::where().
struct ParamError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace sqdem
