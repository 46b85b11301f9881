#include "sqdem/schema.hpp"

#include <algorithm>
#include <sstream>

namespace sqdem {

const char* to_string(ParamType type) {
  switch (type) {
    case ParamType::Real: return "real";
    case ParamType::Integer: return "integer";
    case ParamType::Boolean: return "boolean";
    case ParamType::String: return "string";
    case ParamType::Choice: return "choice";
    case ParamType::RealVector: return "list of reals";
    case ParamType::StringVector: return "list of strings";
    case ParamType::Section: return "section";
    case ParamType::SectionList: return "list of sections";
    case ParamType::Model: return "model";
    case ParamType::ModelList: return "list of models";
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
    return std::string(min_exclusive ? "(" : "[") + number(*min) + ", " + number(*max) + (max_exclusive ? ")" : "]");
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
  if (def) p.default_value = std::to_string(*def);
  else p.required = true;
  return add(std::move(p));
}

ParamSpec& Schema::boolean(std::string key, bool def, std::string doc) {
  ParamSpec p = make(std::move(key), ParamType::Boolean, "", std::move(doc));
  p.default_value = def ? "true" : "false";
  return add(std::move(p));
}

ParamSpec& Schema::string(std::string key, std::optional<std::string> def, std::string doc) {
  ParamSpec p = make(std::move(key), ParamType::String, "", std::move(doc));
  if (def) p.default_value = *def;
  else p.required = true;
  return add(std::move(p));
}

ParamSpec& Schema::choice(std::string key, std::string def, std::vector<std::string> choices, std::string doc) {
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
  if (def) p.default_value = yaml_list(*def);
  else p.required = true;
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

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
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
