#include "sqdem/schema.hpp"

#include <algorithm>
#include <sstream>

namespace sqdem {

const char* to_string(ParamType type) {
  switch (type) {
    case ParamType::Real:
      return "real";
    case ParamType::Integer:
      return "integer";
    case ParamType::Boolean:
      return "boolean";
    case ParamType::String:
      return "string";
    case ParamType::Choice:
      return "choice";
    case ParamType::RealVector:
      return "list of reals";
    case ParamType::StringVector:
      return "list of strings";
    case ParamType::Section:
      return "section";
    case ParamType::SectionList:
      return "list of sections";
    case ParamType::Model:
      return "model";
    case ParamType::ModelList:
      return "list of models";
  }
  return "?";
}

namespace {
std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

std::string ParamSpec::constraint_text() const {
  if (!choices.empty()) {
    std::string out = "one of: ";
    for (std::size_t i = 0; i < choices.size(); ++i) out += (i ? ", " : "") + choices[i];
    return out;
  }
  if (min && max)
    return std::string(min_exclusive ? "(" : "[") + number(*min) + ", " + number(*max) +
           (max_exclusive ? ")" : "]");
  if (min) return std::string(min_exclusive ? "> " : ">= ") + number(*min);
  if (max) return std::string(max_exclusive ? "< " : "<= ") + number(*max);
  return "";
}

const ParamSpec* Schema::find(const std::string& key) const {
  for (const auto& p : params_)
    if (p.key == key) return &p;
  return nullptr;
}

ParamSpec& Schema::add(ParamSpec spec) {
  if (find(spec.key)) throw std::logic_error("schema '" + name_ + "' declares key '" + spec.key + "' twice");
  params_.push_back(std::move(spec));
  return params_.back();
}

namespace {
ParamSpec make(std::string key, ParamType type, std::string unit, std::string doc) {
  ParamSpec p;
  p.key = std::move(key);
  p.type = type;
  p.unit = std::move(unit);
  p.doc = std::move(doc);
  return p;
}
std::string yaml_list(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  return out + "]";
}
}  // namespace

ParamSpec& Schema::real(std::string key, std::optional<double> def, std::string unit, std::string doc) {
  ParamSpec p = make(std::move(key), ParamType::Real, std::move(unit), std::move(doc));
  if (def) {
    std::ostringstream s;
    s.precision(17);
    s << *def;
    p.default_value = s.str();
  } else {
    p.required = true;
  }
  return add(std::move(p));
}

ParamSpec& Schema::integer(std::string key, std::optional<long> def, std::string doc) {
  ParamSpec p = make(std::move(key), ParamType::Integer, "", std::move(doc));
  if (def)
    p.default_value = std::to_string(*def);
  else
    p.required = true;
  return add(std::move(p));
}

ParamSpec& Schema::boolean(std::string key, bool def, std::string doc) {
  ParamSpec p = make(std::move(key), ParamType::Boolean, "", std::move(doc));
  p.default_value = def ? "true" : "false";
  return add(std::move(p));
}

ParamSpec& Schema::string(std::string key, std::optional<std::string> def, std::string doc) {
  ParamSpec p = make(std::move(key), ParamType::String, "", std::move(doc));
  if (def)
    p.default_value = *def;
  else
    p.required = true;
  return add(std::move(p));
}

ParamSpec& Schema::choice(std::string key, std::string def, std::vector<std::string> choices,
                          std::string doc) {
  ParamSpec p = make(std::move(key), ParamType::Choice, "", std::move(doc));
  p.default_value = std::move(def);
  p.choices = std::move(choices);
  return add(std::move(p));
}

ParamSpec& Schema::reals(std::string key, int size, std::optional<std::vector<double>> def, std::string unit,
                         std::string doc) {
  ParamSpec p = make(std::move(key), ParamType::RealVector, std::move(unit), std::move(doc));
  p.size = size;
  if (def) {
    std::vector<std::string> items;
    for (double v : *def) {
      std::ostringstream s;
      s.precision(17);
      s << v;
      items.push_back(s.str());
    }
    p.default_value = yaml_list(items);
  } else {
    p.required = true;
  }
  return add(std::move(p));
}

ParamSpec& Schema::strings(std::string key, std::optional<std::vector<std::string>> def, std::string doc) {
  ParamSpec p = make(std::move(key), ParamType::StringVector, "", std::move(doc));
  if (def)
    p.default_value = yaml_list(*def);
  else
    p.required = true;
  return add(std::move(p));
}

ParamSpec& Schema::section(std::string key, Schema child, std::string doc) {
  ParamSpec p = make(std::move(key), ParamType::Section, "", std::move(doc));
  p.child = std::make_shared<const Schema>(std::move(child));
  return add(std::move(p));
}

ParamSpec& Schema::section_list(std::string key, Schema element, std::string doc) {
  ParamSpec p = make(std::move(key), ParamType::SectionList, "", std::move(doc));
  p.child = std::make_shared<const Schema>(std::move(element));
  p.default_value = "[]";
  return add(std::move(p));
}

ParamSpec& Schema::model(std::string key, std::string category, std::optional<std::string> default_model,
                         std::string doc) {
  ParamSpec p = make(std::move(key), ParamType::Model, "", std::move(doc));
  p.category = std::move(category);
  if (default_model) p.default_value = "{model: " + *default_model + "}";
  return add(std::move(p));
}

ParamSpec& Schema::model_list(std::string key, std::string category, std::string doc) {
  ParamSpec p = make(std::move(key), ParamType::ModelList, "", std::move(doc));
  p.category = std::move(category);
  p.default_value = "[]";
  return add(std::move(p));
}

// Optimal-string-alignment distance: insertions, deletions, substitutions
// and transpositions of neighbours ("re_mxa" is one edit from "re_max").
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i)
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] =
          std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[a.size()][b.size()];
}

std::string nearest_match(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::string::npos;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  // Close enough to be a typo: a third of the word, at least 2 edits; or a prefix.
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
  if (best_distance <= limit) return best;
  for (const auto& c : candidates)
    if (!word.empty() && c.rfind(word, 0) == 0) return c;
  return "";
}

}  // namespace sqdem
