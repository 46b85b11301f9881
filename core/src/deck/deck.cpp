#include "sqdem/deck.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace sqdem {

std::string DeckIssue::str() const {
  std::string out = file.empty() ? std::string("<deck>") : file;
  if (line > 0) out += ":" + std::to_string(line) + ":" + std::to_string(column);
  out += ": error: ";
  if (!key_path.empty()) out += key_path + ": ";
  return out + message;
}

namespace {
std::string join_issues(const std::vector<DeckIssue>& issues) {
  std::string out;
  for (const auto& i : issues) out += (out.empty() ? "" : "\n") + i.str();
  return out;
}
}  // namespace

DeckError::DeckError(std::vector<DeckIssue> issues)
    : std::runtime_error(join_issues(issues)), issues_(std::move(issues)) {}

namespace {

struct Validator {
  const std::string& file;
  ModelResolver& models;
  std::vector<DeckIssue>& issues;
  std::vector<std::string> overridden;  // key paths set by --set: their marks are not the deck's

  bool from_override(const std::string& path) const {
    for (const auto& o : overridden)
      if (path == o || path.rfind(o + ".", 0) == 0) return true;
    return false;
  }

  void report(const YAML::Node& at, const std::string& path, const std::string& message) {
    DeckIssue issue{file, 0, 0, path, message};
    if (from_override(path)) {
      issue.file = "--set";
    } else if (at.IsDefined() && at.Mark().line >= 0) {
      issue.line = at.Mark().line + 1;
      issue.column = at.Mark().column + 1;
    }
    issues.push_back(std::move(issue));
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

  static std::string describe(const YAML::Node& node) {
    if (node.IsScalar()) return "'" + node.Scalar() + "'";
    if (node.IsSequence()) return "a list";
    if (node.IsMap()) return "a map";
    return "nothing";
  }

  bool check_range(const ParamSpec& spec, double v, const YAML::Node& at, const std::string& path) {
    const bool below = spec.min && (spec.min_exclusive ? v <= *spec.min : v < *spec.min);
    const bool above = spec.max && (spec.max_exclusive ? v >= *spec.max : v > *spec.max);
    if (below || above) {
      std::ostringstream s;
      s << "value " << v << " is out of range " << spec.constraint_text();
      if (!spec.unit.empty() && spec.unit != "-") s << " " << spec.unit;
      report(at, path, s.str());
      return false;
    }
    return true;
  }

  bool as_real(const YAML::Node& node, double& v) {
    if (!node.IsScalar()) return false;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      return false;
    }
    return std::isfinite(v);
  }

  YAML::Node scalar_real(const ParamSpec& spec, const YAML::Node& node, const std::string& path) {
    double v = 0.0;
    if (!as_real(node, v)) {
      report(node, path, "expected a finite real number" + unit_note(spec) + ", got " + describe(node));
      return {};
    }
    check_range(spec, v, node, path);
    return YAML::Node(v);
  }

  static std::string unit_note(const ParamSpec& spec) {
    return (spec.unit.empty() || spec.unit == "-") ? std::string() : " in " + spec.unit;
  }

  YAML::Node value(const ParamSpec& spec, const YAML::Node& node, const std::string& path) {
    switch (spec.type) {
      case ParamType::Real:
        return scalar_real(spec, node, path);
      case ParamType::Integer: {
        long v = 0;
        bool ok = node.IsScalar();
        if (ok) {
          try {
            v = node.as<long>();
          } catch (const YAML::Exception&) {
            ok = false;
          }
        }
        if (!ok) {
          report(node, path, "expected an integer, got " + describe(node));
          return {};
        }
        check_range(spec, static_cast<double>(v), node, path);
        return YAML::Node(v);
      }
      case ParamType::Boolean: {
        bool v = false;
        bool ok = node.IsScalar();
        if (ok) {
          try {
            v = node.as<bool>();
          } catch (const YAML::Exception&) {
            ok = false;
          }
        }
        if (!ok) {
          report(node, path, "expected true or false, got " + describe(node));
          return {};
        }
        return YAML::Node(v);
      }
      case ParamType::String:
        if (!node.IsScalar()) {
          report(node, path, "expected a string, got " + describe(node));
          return {};
        }
        return YAML::Node(node.Scalar());
      case ParamType::Choice:
        return choice(spec, node, path);
      case ParamType::RealVector:
        return real_vector(spec, node, path);
      case ParamType::StringVector:
        return string_vector(spec, node, path);
      case ParamType::Section:
        if (!node.IsMap()) {
          report(node, path, "expected a section (a map of keys), got " + describe(node));
          return {};
        }
        return validate(node, *spec.child, path);
      case ParamType::SectionList: {
        if (!node.IsSequence()) {
          report(node, path, "expected a list of sections, got " + describe(node));
          return {};
        }
        YAML::Node out(YAML::NodeType::Sequence);
        for (std::size_t i = 0; i < node.size(); ++i) {
          const std::string item_path = path + "." + std::to_string(i);
          if (!node[i].IsMap())
            report(node[i], item_path, "expected a section, got " + describe(node[i]));
          else
            out.push_back(validate(node[i], *spec.child, item_path));
        }
        return out;
      }
      case ParamType::Model:
        return model(spec, node, path);
      case ParamType::ModelList: {
        if (!node.IsSequence()) {
          report(node, path, "expected a list of models, each with a 'model:' key, got " + describe(node));
          return {};
        }
        YAML::Node out(YAML::NodeType::Sequence);
        for (std::size_t i = 0; i < node.size(); ++i) {
          YAML::Node m = model(spec, node[i], path + "." + std::to_string(i));
          if (m.IsDefined()) out.push_back(m);
        }
        return out;
      }
    }
    return {};
  }

  YAML::Node choice(const ParamSpec& spec, const YAML::Node& node, const std::string& path) {
    if (!node.IsScalar()) {
      report(node, path, "expected " + spec.constraint_text() + ", got " + describe(node));
      return {};
    }
    for (const auto& c : spec.choices)
      if (c == node.Scalar()) return YAML::Node(c);
    std::string message = "'" + node.Scalar() + "' is not " + spec.constraint_text();
    const std::string near = nearest_match(node.Scalar(), spec.choices);
    if (!near.empty()) message += "; did you mean '" + near + "'?";
    report(node, path, message);
    return {};
  }

  YAML::Node real_vector(const ParamSpec& spec, const YAML::Node& node, const std::string& path) {
    if (!node.IsSequence()) {
      report(node, path, "expected a list of reals" + unit_note(spec) + ", got " + describe(node));
      return {};
    }
    if (spec.size >= 0 && static_cast<int>(node.size()) != spec.size) {
      report(node, path,
             "expected " + std::to_string(spec.size) + " values, got " + std::to_string(node.size()));
      return {};
    }
    YAML::Node out(YAML::NodeType::Sequence);
    out.SetStyle(YAML::EmitterStyle::Flow);
    bool ok = true;
    for (std::size_t i = 0; i < node.size(); ++i) {
      YAML::Node v = scalar_real(spec, node[i], path + "." + std::to_string(i));
      if (!v.IsDefined())
        ok = false;
      else
        out.push_back(v);
    }
    return ok ? out : YAML::Node();
  }

  YAML::Node string_vector(const ParamSpec& spec, const YAML::Node& node, const std::string& path) {
    if (!node.IsSequence()) {
      report(node, path, "expected a list of strings, got " + describe(node));
      return {};
    }
    YAML::Node out(YAML::NodeType::Sequence);
    out.SetStyle(YAML::EmitterStyle::Flow);
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string item_path = path + "." + std::to_string(i);
      YAML::Node v =
          spec.choices.empty() ? value_as_string(node[i], item_path) : choice(spec, node[i], item_path);
      if (v.IsDefined()) out.push_back(v);
    }
    return out;
  }

  YAML::Node value_as_string(const YAML::Node& node, const std::string& path) {
    if (!node.IsScalar()) {
      report(node, path, "expected a string, got " + describe(node));
      return {};
    }
    return YAML::Node(node.Scalar());
  }

  // A model is `{model: name, ...its parameters}`; a bare `name` is shorthand.
  YAML::Node model(const ParamSpec& spec, const YAML::Node& node, const std::string& path) {
    YAML::Node name_node;
    if (node.IsScalar()) {
      name_node = node;
    } else if (node.IsMap()) {
      // A missing key of a const map is an invalid node: assigning it would
      // throw yaml-cpp's "invalid node" with no location.
      const YAML::Node given = node["model"];
      if (!given.IsDefined()) {
        report(node, path, "missing required key 'model' (which " + spec.category + " model to use)");
        return {};
      }
      name_node.reset(given);
    } else {
      report(node, path, "expected a " + spec.category + " model ('model: <name>'), got " + describe(node));
      return {};
    }
    if (!name_node.IsScalar()) {
      report(name_node, join(path, "model"), "expected a model name, got " + describe(name_node));
      return {};
    }
    std::string problem;
    const Schema* schema = models.model_schema(spec.category, name_node.Scalar(), problem);
    if (schema == nullptr) {
      report(name_node, join(path, "model"), problem);
      return {};
    }
    // The model validates the map as written (so every key keeps its
    // location), with `model:` itself set aside.
    YAML::Node resolved = validate(node.IsMap() ? node : YAML::Node(YAML::NodeType::Map), *schema, path,
                                   node.IsMap() ? node : name_node, "model");
    YAML::Node out(YAML::NodeType::Map);
    out["model"] = name_node.Scalar();
    for (const auto& kv : resolved) out[kv.first.Scalar()] = kv.second;
    return out;
  }

  // `located` stands in for `input` in messages about missing keys; the key
  // `set_aside` is neither checked nor copied (a model's `model:`).
  YAML::Node validate(const YAML::Node& input, const Schema& schema, const std::string& path,
                      const YAML::Node& located = YAML::Node(), const std::string& set_aside = "") {
    const YAML::Node& at = located.Mark().line >= 0 ? located : input;  // a default Node has no mark
    YAML::Node out(YAML::NodeType::Map);
    std::vector<std::string> keys;
    for (const auto& p : schema.params()) keys.push_back(p.key);
    if (input.IsMap()) {
      std::map<std::string, YAML::Mark> seen;  // yaml-cpp keeps duplicate keys; the first would win
      for (const auto& kv : input) {
        const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
        const auto [first, fresh] = seen.emplace(key, kv.first.Mark());
        if (!fresh) {
          report(kv.first, join(path, key),
                 "duplicate key '" + key + "' (first given at line " +
                     std::to_string(first->second.line + 1) + "); each key may appear once");
          continue;
        }
        if (schema.find(key) || key == set_aside) continue;
        std::string message = "unknown key '" + key + "'";
        const std::string near = nearest_match(key, keys);
        if (!near.empty())
          message += "; did you mean '" + near + "'?";
        else if (!keys.empty())
          message += " (" + schema.name() + " accepts: " + [&] {
            std::string all;
            for (const auto& k : keys) all += (all.empty() ? "" : ", ") + k;
            return all;
          }() + ")";
        report(kv.first, join(path, key), message);
      }
    }
    for (const auto& spec : schema.params()) {
      const std::string key_path = join(path, spec.key);
      const YAML::Node given = input.IsMap() ? input[spec.key] : YAML::Node();
      if (given.IsDefined() && !given.IsNull()) {
        YAML::Node v = value(spec, given, key_path);
        if (v.IsDefined()) out[spec.key] = v;
      } else if (spec.required) {
        report(at, key_path,
               "missing required key '" + spec.key + "' (" + to_string(spec.type) + unit_note(spec) + ": " +
                   spec.doc + ")");
      } else if (spec.default_value) {
        // String defaults are taken verbatim ("" must stay a string); others are YAML.
        const bool verbatim = spec.type == ParamType::String || spec.type == ParamType::Choice;
        YAML::Node def = verbatim ? YAML::Node(*spec.default_value) : YAML::Load(*spec.default_value);
        YAML::Node v = value(spec, def, key_path);
        if (v.IsDefined()) out[spec.key] = v;
      }
    }
    return out;
  }
};

// "a.b.0.c=value" applied to the input tree before validation.
void apply_override(YAML::Node& root, const std::string& text, std::vector<DeckIssue>& issues) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    issues.push_back({"--set", 0, 0, text, "expected key.path=value"});
    return;
  }
  const std::string path = text.substr(0, eq);
  YAML::Node value;
  try {
    value = YAML::Load(text.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    issues.push_back({"--set", 0, 0, path, std::string("value is not valid YAML: ") + e.msg});
    return;
  }
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string part; std::getline(ss, part, '.');) parts.push_back(part);
  YAML::Node node;
  node.reset(root);
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    const std::string& part = parts[i];
    YAML::Node next;
    if (node.IsSequence()) {
      std::size_t index = 0;
      try {
        index = std::stoul(part);
      } catch (const std::exception&) {
        issues.push_back({"--set", 0, 0, path, "'" + part + "' must be a list index"});
        return;
      }
      if (index >= node.size()) {
        issues.push_back({"--set", 0, 0, path, "list index " + part + " is past the end"});
        return;
      }
      next.reset(node[index]);
    } else {
      if (!node.IsMap() && !node.IsNull()) {
        issues.push_back({"--set", 0, 0, path, "'" + parts[i - 1] + "' is not a section"});
        return;
      }
      if (!node[part].IsDefined() || node[part].IsNull()) node[part] = YAML::Node(YAML::NodeType::Map);
      next.reset(node[part]);
    }
    node.reset(next);
  }
  if (node.IsSequence()) {
    try {
      node[std::stoul(parts.back())] = value;
    } catch (const std::exception&) {
      issues.push_back({"--set", 0, 0, path, "'" + parts.back() + "' must be a list index"});
    }
  } else if (node.IsMap() || node.IsNull()) {
    node[parts.back()] = value;
  } else {
    issues.push_back({"--set", 0, 0, path, "the parent of '" + parts.back() + "' is not a section"});
  }
}

}  // namespace

YAML::Node validate_node(const YAML::Node& input, const Schema& schema, const std::string& path,
                         const std::string& file, ModelResolver& models, std::vector<DeckIssue>& issues,
                         const std::vector<std::string>& overridden_paths) {
  Validator v{file, models, issues, overridden_paths};
  return v.validate(input, schema, path);
}

namespace {

// Decks are small; these caps refuse a huge or deeply nested file before
// yaml-cpp parses it (a 100 MB deck of nested lists took a minute and 4 GB
// before bad_alloc; the parser recurses once per level).
constexpr std::size_t kMaxDeckBytes = 16u << 20;
constexpr int kMaxDeckDepth = 64;

// Nesting depth from indentation and flow brackets, outside quotes and
// comments: an upper bound of the YAML depth, good enough for a limit.
// Returns the line of the first place deeper than kMaxDeckDepth, or 0.
int too_deep_at(const std::string& text) {
  std::vector<std::size_t> indents;  // block levels open on the current line
  int flow = 0, line = 1;
  std::size_t i = 0;
  while (i < text.size()) {
    // Start of a line: its indentation (and each "- " opens a level).
    std::size_t col = 0;
    while (i < text.size() && text[i] == ' ') ++i, ++col;
    if (i < text.size() && text[i] != '\n' && text[i] != '#' && flow == 0) {
      while (!indents.empty() && indents.back() >= col) indents.pop_back();
      indents.push_back(col);
      while (i + 1 < text.size() && text[i] == '-' && text[i + 1] == ' ') {
        i += 2, col += 2;
        while (i < text.size() && text[i] == ' ') ++i, ++col;
        indents.push_back(col);
      }
    }
    char quote = 0;
    for (; i < text.size() && text[i] != '\n'; ++i) {
      const char c = text[i];
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '#' && (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t')) {
        while (i < text.size() && text[i] != '\n') ++i;
        break;
      } else if (c == '[' || c == '{') {
        ++flow;
      } else if ((c == ']' || c == '}') && flow > 0) {
        --flow;
      }
      if (flow + static_cast<int>(indents.size()) > kMaxDeckDepth) return line;
    }
    if (flow + static_cast<int>(indents.size()) > kMaxDeckDepth) return line;
    ++i, ++line;
  }
  return 0;
}

YAML::Node parse(const std::string& source, const std::string& name, bool is_file) {
  std::string text = source;
  if (is_file) {
    std::ifstream in(source, std::ios::binary);
    if (!in) throw DeckError({{name, 0, 0, "", "cannot open the deck file"}});
    in.seekg(0, std::ios::end);
    const auto size = static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg()));
    if (size > kMaxDeckBytes)
      throw DeckError({{name, 0, 0, "",
                        "the deck is " + std::to_string(size) + " bytes; decks are limited to " +
                            std::to_string(kMaxDeckBytes) + " bytes (is this the right file?)"}});
    in.seekg(0);
    text.assign(size, '\0');
    in.read(text.data(), static_cast<std::streamsize>(size));
    text.resize(static_cast<std::size_t>(in.gcount()));
  } else if (text.size() > kMaxDeckBytes) {
    throw DeckError({{name, 0, 0, "",
                      "the deck is " + std::to_string(text.size()) + " bytes; decks are limited to " +
                          std::to_string(kMaxDeckBytes) + " bytes"}});
  }
  if (const int line = too_deep_at(text))
    throw DeckError({{name, line, 1, "",
                      "nested more than " + std::to_string(kMaxDeckDepth) +
                          " levels deep; a deck's sections nest a few levels (is this the right file?)"}});
  try {
    YAML::Node node = YAML::Load(text);
    if (node.IsNull()) node = YAML::Node(YAML::NodeType::Map);
    if (!node.IsMap())
      throw DeckError({{name, node.Mark().line + 1, node.Mark().column + 1, "",
                        "a deck is a map of sections at the top level"}});
    return node;
  } catch (const YAML::ParserException& e) {
    throw DeckError({{name, e.mark.line + 1, e.mark.column + 1, "", "YAML syntax: " + e.msg}});
  }
}
}  // namespace

Deck Deck::load_file(const std::string& path, const Schema& schema, ModelResolver& models,
                     const std::vector<std::string>& overrides) {
  return from_node(parse(path, path, true), path, schema, models, overrides);
}

Deck Deck::load_string(const std::string& text, const std::string& name, const Schema& schema,
                       ModelResolver& models, const std::vector<std::string>& overrides) {
  return from_node(parse(text, name, false), name, schema, models, overrides);
}

Deck Deck::from_node(YAML::Node input, const std::string& name, const Schema& schema, ModelResolver& models,
                     const std::vector<std::string>& overrides) {
  std::vector<DeckIssue> issues;
  std::vector<std::string> overridden;
  for (const auto& o : overrides) {
    apply_override(input, o, issues);
    overridden.push_back(o.substr(0, o.find('=')));
  }
  if (!issues.empty()) throw DeckError(issues);
  YAML::Node resolved = validate_node(input, schema, "", name, models, issues, overridden);
  if (!issues.empty()) throw DeckError(issues);
  Deck deck;
  deck.file_ = name;
  deck.root_ = Params(resolved, input, "", std::make_shared<const std::string>(name),
                      std::make_shared<const std::vector<std::string>>(overridden));
  return deck;
}

std::string Deck::resolved_yaml() const {
  YAML::Emitter out;
  out << root_.node();
  return std::string(out.c_str()) + "\n";
}

}  // namespace sqdem
