// Deck validation: every problem located at file:line:col with its key
// path, defaults filled in, overrides applied, models resolved by name.
#include <gtest/gtest.h>

#include "sqdem/deck.hpp"
#include "sqdem/registry.hpp"

namespace {

using sqdem::Deck;
using sqdem::DeckError;
using sqdem::Schema;

Schema test_schema() {
  Schema solver("solver", "linear solver");
  solver.choice("method", "cg", {"cg", "gmres"}, "Krylov method");
  solver.real("tolerance", 1e-8, "-", "relative residual").range(1e-16, 1e-1);
  Schema wall("wall", "a wall");
  wall.reals("normal", 3, std::nullopt, "-", "unit normal");
  Schema deck("deck", "test deck");
  deck.real("dt", std::nullopt, "s", "time step").greater_than(0.0);
  deck.integer("steps", 10, "number of steps").at_least(1);
  deck.boolean("verbose", false, "print more");
  deck.section("solver", solver, "pressure solver").default_value = "{}";
  deck.section_list("walls", wall, "walls");
  deck.model("drag", "drag", std::string("holzer-sommerfeld"), "drag law");
  return deck;
}

// Loads `text` expecting failure; returns the issues.
std::vector<sqdem::DeckIssue> problems(const std::string& text,
                                       const std::vector<std::string>& overrides = {}) {
  try {
    Deck::load_string(text, "case.yaml", test_schema(), sqdem::Registry::global(), overrides);
  } catch (const DeckError& e) {
    return e.issues();
  }
  ADD_FAILURE() << "deck was accepted:\n" << text;
  return {};
}

TEST(Deck, DefaultsAreFilledAndTyped) {
  const Deck deck = Deck::load_string("dt: 1.0e-5\n", "case.yaml", test_schema(), sqdem::Registry::global());
  EXPECT_DOUBLE_EQ(deck.root().real("dt"), 1e-5);
  EXPECT_EQ(deck.root().integer("steps"), 10);
  EXPECT_EQ(deck.root().section("solver").string("method"), "cg");
  EXPECT_DOUBLE_EQ(deck.root().section("solver").real("tolerance"), 1e-8);
  EXPECT_EQ(deck.root().section("drag").string("model"), "holzer-sommerfeld");
  EXPECT_TRUE(deck.root().section("drag").boolean("voidage_function"));  // the model's own default
  // The resolved deck is itself a valid deck that resolves to the same text.
  const Deck again =
      Deck::load_string(deck.resolved_yaml(), "resolved.yaml", test_schema(), sqdem::Registry::global());
  EXPECT_EQ(again.resolved_yaml(), deck.resolved_yaml());
}

TEST(Deck, MisspeltKeyIsLocatedWithSuggestion) {
  const auto issues = problems("dt: 1.0e-5\nsolver:\n  tolerence: 1e-6\n");
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].line, 3);
  EXPECT_EQ(issues[0].column, 3);
  EXPECT_EQ(issues[0].key_path, "solver.tolerence");
  EXPECT_NE(issues[0].message.find("did you mean 'tolerance'"), std::string::npos) << issues[0].message;
  EXPECT_EQ(issues[0].str().rfind("case.yaml:3:3: error: solver.tolerence:", 0), 0u) << issues[0].str();
}

TEST(Deck, EveryProblemIsReportedAtOnce) {
  const auto issues =
      problems("steps: 0\nverbose: maybe\nsolver: {method: bicg}\nwalls:\n  - normal: [0, 1]\n");
  ASSERT_EQ(issues.size(), 5u);  // steps range, verbose type, method choice, normal length, missing dt
  auto has = [&](const std::string& path, const std::string& text, int line) {
    for (const auto& i : issues)
      if (i.key_path == path && i.message.find(text) != std::string::npos && i.line == line) return true;
    return false;
  };
  EXPECT_TRUE(has("steps", "out of range >= 1", 1));
  EXPECT_TRUE(has("verbose", "expected true or false", 2));
  EXPECT_TRUE(has("solver.method", "not one of: cg, gmres", 3));
  EXPECT_TRUE(has("walls.0.normal", "expected 3 values", 5));
  EXPECT_TRUE(has("dt", "missing required key 'dt'", 1));
}

TEST(Deck, WrongTypesAndNonFiniteNumbersAreRejected) {
  EXPECT_EQ(problems("dt: fast\n").at(0).message.rfind("expected a finite real number in s", 0), 0u);
  EXPECT_EQ(problems("dt: .nan\n").size(), 1u);
  EXPECT_EQ(problems("dt: -1\n").at(0).message, "value -1 is out of range > 0 s");
  EXPECT_EQ(problems("dt: 1\nsteps: 2.5\n").at(0).key_path, "steps");
  EXPECT_EQ(problems("dt: 1\nsolver: 3\n").at(0).message.rfind("expected a section", 0), 0u);
}

TEST(Deck, YamlSyntaxErrorIsLocated) {
  const auto issues = problems("dt: 1\nsolver: {method: cg\n");
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_GT(issues[0].line, 0);
  EXPECT_NE(issues[0].message.find("YAML syntax"), std::string::npos);
}

TEST(Deck, UnknownModelListsKnownOnesAndNearest) {
  const auto issues = problems("dt: 1\ndrag: {model: holzer-somerfeld}\n");
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key_path, "drag.model");
  EXPECT_EQ(issues[0].line, 2);
  EXPECT_NE(issues[0].message.find("did you mean 'holzer-sommerfeld'"), std::string::npos)
      << issues[0].message;
  EXPECT_NE(issues[0].message.find("gidaspow"), std::string::npos) << issues[0].message;
}

TEST(Deck, ModelParametersAreValidatedByTheModelsSchema) {
  const auto issues = problems("dt: 1\ndrag:\n  model: gidaspow\n  switch_voidage: 1.5\n  blend: yes\n");
  ASSERT_EQ(issues.size(), 2u);
  EXPECT_EQ(issues[0].key_path, "drag.blend");
  EXPECT_EQ(issues[0].line, 5);
  EXPECT_EQ(issues[1].key_path, "drag.switch_voidage");
  EXPECT_EQ(issues[1].line, 4);
}

TEST(Deck, OverridesApplyBeforeValidation) {
  const Deck deck = Deck::load_string(
      "dt: 1\nwalls:\n  - normal: [0, 0, 1]\n", "case.yaml", test_schema(), sqdem::Registry::global(),
      {"solver.method=gmres", "walls.0.normal=[1, 0, 0]", "drag.model=gidaspow"});
  EXPECT_EQ(deck.root().section("solver").string("method"), "gmres");
  EXPECT_DOUBLE_EQ(deck.root().list("walls").at(0).reals("normal").at(0), 1.0);
  EXPECT_EQ(deck.root().section("drag").string("model"), "gidaspow");
  const auto bad = problems("dt: 1\n", {"solver.tolerance=10"});
  ASSERT_EQ(bad.size(), 1u);
  EXPECT_EQ(bad[0].key_path, "solver.tolerance");
  EXPECT_EQ(bad[0].file, "--set");  // not a location in case.yaml
  EXPECT_EQ(bad[0].line, 0);
  EXPECT_EQ(problems("dt: 1\n", {"noequals"}).at(0).file, "--set");
}

TEST(Deck, WhereGivesTheInputLocationForLaterChecks) {
  const Deck deck = Deck::load_string("dt: 1\nsolver:\n  tolerance: 1e-3\n", "case.yaml", test_schema(),
                                      sqdem::Registry::global());
  EXPECT_EQ(deck.root().section("solver").where("tolerance"), "case.yaml:3:14: solver.tolerance");
  // A value set on the command line is located there, not at some deck line.
  const Deck set = Deck::load_string("dt: 1\n", "case.yaml", test_schema(), sqdem::Registry::global(),
                                     {"solver.tolerance=1e-3"});
  EXPECT_EQ(set.root().section("solver").where("tolerance"), "--set solver.tolerance: solver.tolerance");
  // A key left to its default is located at its section (this used to throw YAML::InvalidNode).
  const Deck defaulted = Deck::load_string("dt: 1\nsolver:\n  method: gmres\n", "case.yaml", test_schema(),
                                           sqdem::Registry::global());
  EXPECT_EQ(defaulted.root().section("solver").where("tolerance"), "case.yaml:3:3: solver.tolerance");
}

TEST(Deck, NearestMatch) {
  EXPECT_EQ(sqdem::nearest_match("gidaspw", {"ganser", "gidaspow"}), "gidaspow");
  EXPECT_EQ(sqdem::nearest_match("zzzz", {"ganser", "gidaspow"}), "");
  EXPECT_EQ(sqdem::edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(sqdem::edit_distance("re_mxa", "re_max"), 1u);  // one transposition
  EXPECT_EQ(sqdem::nearest_match("re_mxa", {"re_min", "re_max"}), "re_max");
}

}  // namespace
