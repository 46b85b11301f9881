// `sqdem drag`: evaluate a drag law at one point or over a range of Re_p.
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app_support.hpp"
#include "commands.hpp"
#include "sqdem/drag/drag_law.hpp"
#include "sqdem/registry.hpp"

namespace sqdem::app {

namespace {

struct DragOptions {
  std::string model;
  double re = 1.0;
  double sphericity = 1.0;
  double crosswise = 1.0;
  double voidage = 1.0;
  bool json = false;
  bool table = false;
  double re_min = 1e-2, re_max = 1e5;
  int points = 50;
  std::string output;
  std::vector<std::string> params;
};

void print_point(const DragOptions& o, const DragPoint& p) {
  if (o.json) {
    nlohmann::json j;
    j["model"] = o.model;
    j["re"] = o.re;
    j["sphericity"] = o.sphericity;
    j["crosswise_sphericity"] = o.crosswise;
    j["voidage"] = o.voidage;
    j["cd0"] = p.cd0;
    j["chi"] = p.chi ? nlohmann::json(*p.chi) : nlohmann::json(nullptr);
    j["cd"] = p.cd;
    std::cout << std::setprecision(17) << j.dump(2) << "\n";
    return;
  }
  std::cout << std::setprecision(8) << "model                  " << o.model << "\n"
            << "Re_p                   " << o.re << "\n"
            << "sphericity             " << o.sphericity << "\n"
            << "crosswise sphericity   " << o.crosswise << "\n"
            << "voidage                " << o.voidage << "\n"
            << "C_D0 (ref. pi dv^2/4)  " << p.cd0 << "\n"
            << "chi (Di Felice)        " << (p.chi ? std::to_string(*p.chi) : std::string("n/a")) << "\n"
            << "C_D at voidage         " << p.cd << "\n";
}

}  // namespace

Action add_drag_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("drag", "Evaluate a drag law: C_D0, the Di Felice exponent and C_D");
  auto o = std::make_shared<DragOptions>();
  cmd->add_option("--model", o->model, "drag model name (see `sqdem plugins`)")->required();
  cmd->add_option("--re", o->re, "particle Reynolds number eps rho d_v |u-v| / mu")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--sphericity", o->sphericity, "sphericity phi, (0, 1]")->check(CLI::Range(1e-6, 1.0));
  cmd->add_option("--crosswise", o->crosswise, "crosswise sphericity phi_perp, > 0")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--voidage", o->voidage, "gas voidage eps_g, (0, 1]")->check(CLI::Range(1e-6, 1.0));
  cmd->add_flag("--json", o->json, "print one JSON object");
  cmd->add_flag("--table", o->table, "write CSV over a log-spaced Re_p range instead of one point");
  cmd->add_option("--re-min", o->re_min, "first Re_p of --table")->check(CLI::PositiveNumber);
  cmd->add_option("--re-max", o->re_max, "last Re_p of --table")->check(CLI::PositiveNumber);
  cmd->add_option("--points", o->points, "number of Re_p values of --table")->check(CLI::Range(2, 100000));
  cmd->add_option("--output,-o", o->output, "CSV file for --table (default: standard output)");
  cmd->add_option("--param", o->params,
                  "model parameter key=value (repeatable), see `sqdem describe drag/NAME`");
  return [o]() {
    std::unique_ptr<DragLaw> law;
    try {
      law = make_model<DragLaw>("drag", o->model, o->params);
    } catch (const DeckError& e) {
      for (const auto& issue : e.issues())
        std::cerr << "sqdem drag: "
                  << (issue.key_path == "drag.model" ? "--model" : "--param " + issue.key_path.substr(5))
                  << ": " << issue.message << "\n";
      return 1;
    }
    if (!o->table) {
      print_point(*o, law->evaluate(o->re, o->sphericity, o->crosswise, o->voidage));
      return 0;
    }
    if (o->re_max <= o->re_min) {
      std::cerr << "sqdem drag: --re-max (" << o->re_max << ") must exceed --re-min (" << o->re_min << ")\n";
      return 1;
    }
    std::ofstream file;
    if (!o->output.empty()) {
      file.open(o->output);
      if (!file) {
        std::cerr << "sqdem drag: cannot write " << o->output << "\n";
        return 1;
      }
    }
    std::ostream& out = o->output.empty() ? std::cout : file;
    out << "re,cd0,chi,cd\n" << std::setprecision(10);
    for (int k = 0; k < o->points; ++k) {
      const double re = o->re_min * std::pow(o->re_max / o->re_min,
                                             static_cast<double>(k) / static_cast<double>(o->points - 1));
      const DragPoint p = law->evaluate(re, o->sphericity, o->crosswise, o->voidage);
      out << re << "," << p.cd0 << "," << (p.chi ? std::to_string(*p.chi) : std::string("")) << "," << p.cd
          << "\n";
    }
    return 0;
  };
}

}  // namespace sqdem::app
