#include "schema_format.hpp"

#include <sstream>

namespace sqdem::app {

namespace {

std::string default_text(const ParamSpec& p) {
  if (p.required) return "required";
  if (p.default_value) return *p.default_value;
  return "(absent: not used)";
}

std::string type_text(const ParamSpec& p) {
  std::string t = to_string(p.type);
  if (p.type == ParamType::RealVector && p.size > 0) t += " of " + std::to_string(p.size);
  if (p.type == ParamType::Model || p.type == ParamType::ModelList) t += " (" + p.category + ")";
  return t;
}

}  // namespace

std::string format_schema(const Schema& schema, const std::string& title, bool markdown, int level) {
  std::ostringstream out;
  if (markdown) {
    out << std::string(static_cast<std::size_t>(level), '#') << " " << title << "\n\n"
        << schema.doc() << "\n\n";
    if (!schema.params().empty()) {
      out << "| key | type | unit | default | allowed | description |\n|---|---|---|---|---|---|\n";
      for (const auto& p : schema.params())
        out << "| `" << p.key << "` | " << type_text(p) << " | " << (p.unit.empty() ? "" : p.unit) << " | `"
            << default_text(p) << "` | " << p.constraint_text() << " | " << p.doc << " |\n";
      out << "\n";
    }
  } else {
    out << title << ": " << schema.doc() << "\n";
    for (const auto& p : schema.params()) {
      out << "  " << p.key << " (" << type_text(p);
      if (!p.unit.empty()) out << ", " << p.unit;
      out << ") default " << default_text(p);
      if (!p.constraint_text().empty()) out << ", allowed " << p.constraint_text();
      out << "\n      " << p.doc << "\n";
    }
  }
  for (const auto& p : schema.params())
    if (p.child) out << format_schema(*p.child, title + "." + p.key, markdown, level + 1);
  return out.str();
}

}  // namespace sqdem::app
