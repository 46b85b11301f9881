#pragma once
// Parameter schemas: every model and every deck section declares its keys
// with type, unit, default, allowed range or choices and a one-line doc.
// The deck reader validates input against them (deck.hpp) and the model
// reference (`sqdem describe --all --format md`) is generated from them.
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sqdem {

enum class ParamType {
  Real,     // double
  Integer,  // 64-bit signed
  Boolean,
  String,
  Choice,        // one string out of `choices`
  RealVector,    // list of doubles, optionally of fixed `size`
  StringVector,  // list of strings (each from `choices` when given)
  Section,       // nested map validated by `child`
  SectionList,   // list of maps, each validated by `child`
  Model,         // map with `model: <name>` plus that model's own parameters
  ModelList      // list of such maps
};

const char* to_string(ParamType type);

class Schema;

struct ParamSpec {
  std::string key;
  ParamType type = ParamType::Real;
  std::string unit;  // SI unit; "-" for dimensionless; empty when not a quantity
  std::string doc;
  bool required = false;
  // Default as YAML text ("0.5", "[1, 2, 3]", "cg"); empty optional = no default.
  std::optional<std::string> default_value;
  std::optional<double> min, max;  // closed bounds unless *_exclusive
  bool min_exclusive = false, max_exclusive = false;
  std::vector<std::string> choices;
  int size = -1;                        // RealVector: required length, -1 = any
  std::shared_ptr<const Schema> child;  // Section / SectionList
  std::string category;                 // Model / ModelList: registry category

  // Fluent refinements, e.g. schema.real("e", 0.9, "-", "restitution").range(0, 1);
  ParamSpec& range(double lo, double hi) {
    min = lo;
    max = hi;
    return *this;
  }
  ParamSpec& at_least(double lo) {
    min = lo;
    min_exclusive = false;
    return *this;
  }
  ParamSpec& greater_than(double lo) {
    min = lo;
    min_exclusive = true;
    return *this;
  }
  ParamSpec& at_most(double hi) {
    max = hi;
    max_exclusive = false;
    return *this;
  }
  ParamSpec& less_than(double hi) {
    max = hi;
    max_exclusive = true;
    return *this;
  }
  ParamSpec& is_required() {
    required = true;
    default_value.reset();
    return *this;
  }

  // "[0, 1]", "> 0", "one of: a, b" ... for messages and docs; empty if unbounded.
  std::string constraint_text() const;
};

class Schema {
 public:
  Schema() = default;
  Schema(std::string name, std::string doc) : name_(std::move(name)), doc_(std::move(doc)) {}

  const std::string& name() const { return name_; }
  const std::string& doc() const { return doc_; }
  const std::vector<ParamSpec>& params() const { return params_; }
  const ParamSpec* find(const std::string& key) const;

  ParamSpec& real(std::string key, std::optional<double> def, std::string unit, std::string doc);
  ParamSpec& integer(std::string key, std::optional<long> def, std::string doc);
  ParamSpec& boolean(std::string key, bool def, std::string doc);
  ParamSpec& string(std::string key, std::optional<std::string> def, std::string doc);
  ParamSpec& choice(std::string key, std::string def, std::vector<std::string> choices, std::string doc);
  ParamSpec& reals(std::string key, int size, std::optional<std::vector<double>> def, std::string unit,
                   std::string doc);
  ParamSpec& strings(std::string key, std::optional<std::vector<std::string>> def, std::string doc);
  ParamSpec& section(std::string key, Schema child, std::string doc);
  ParamSpec& section_list(std::string key, Schema element, std::string doc);
  ParamSpec& model(std::string key, std::string category, std::optional<std::string> default_model,
                   std::string doc);
  ParamSpec& model_list(std::string key, std::string category, std::string doc);

 private:
  ParamSpec& add(ParamSpec spec);
  std::string name_, doc_;
  std::vector<ParamSpec> params_;
};

// Levenshtein distance and the nearest candidate (empty if none is close).
std::size_t edit_distance(const std::string& a, const std::string& b);
std::string nearest_match(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace sqdem
