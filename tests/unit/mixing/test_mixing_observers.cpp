// The lacey and dispersion observers through the registry: they load by
// name, reject a misspelt key with its file:line:col and a suggestion, and
// refuse inconsistent parameter combinations with a located ParamError.
#include <gtest/gtest.h>

#include "synthetic_frames.hpp"

namespace {

std::string deck_error(const std::string& body) {
  try {
    mixing_test::make_observer(body);
  } catch (const sqdem::DeckError& e) {
    return e.what();
  }
  return "";
}

std::string param_error(const std::string& body) {
  try {
    mixing_test::make_observer(body);
  } catch (const sqdem::ParamError& e) {
    return e.what();
  }
  return "";
}

TEST(MixingObservers, LoadByNameWithDefaults) {
  auto lacey = mixing_test::make_observer("  model: lacey\n  every: 0.05\n");
  EXPECT_EQ(lacey->name(), "lacey");
  EXPECT_DOUBLE_EQ(lacey->interval(), 0.05);
  // No sample: the averages are null (JSON null in summary.json), not a number.
  const YAML::Node summary = lacey->finish();
  EXPECT_TRUE(summary["mean_mixing_index"].IsNull());
  EXPECT_TRUE(summary["mean_mixing_index_by_cell_size"]["20x20x20mm"].IsNull());  // default size
  auto dispersion = mixing_test::make_observer("  model: dispersion\n  name: disp_z\n");
  EXPECT_EQ(dispersion->name(), "disp_z");
  EXPECT_DOUBLE_EQ(dispersion->interval(), 0.01);
}

TEST(MixingObservers, MisspeltKeyIsLocatedWithASuggestion) {
  const std::string lacey = deck_error("  model: lacey\n  cell_size: [{size: [0.02, 0.02, 0.02]}]\n");
  EXPECT_NE(lacey.find("test.yaml:3:3"), std::string::npos) << lacey;
  EXPECT_NE(lacey.find("did you mean 'cell_sizes'"), std::string::npos) << lacey;
  const std::string dispersion = deck_error("  model: dispersion\n  subtract_mean_drfit: true\n");
  EXPECT_NE(dispersion.find("test.yaml:3:3"), std::string::npos) << dispersion;
  EXPECT_NE(dispersion.find("did you mean 'subtract_mean_drift'"), std::string::npos) << dispersion;
  // A range violation is a deck error too: a sampling interval must be positive.
  EXPECT_NE(deck_error("  model: dispersion\n  every: 0\n").find("observer.every"), std::string::npos);
}

TEST(MixingObservers, BadCombinationsAreLocatedParamErrors) {
  const std::string window = param_error("  model: dispersion\n  every: 0.01\n  window: 0.025\n");
  EXPECT_NE(window.find("test.yaml:4:11: observer.window"), std::string::npos) << window;
  EXPECT_NE(window.find("not a whole multiple"), std::string::npos) << window;
  EXPECT_NE(param_error("  model: dispersion\n  every: 0.02\n  window: 0.01\n").find("shorter"),
            std::string::npos);
  const std::string split = param_error("  model: lacey\n  by: colour\n  split: 0.3\n");
  EXPECT_NE(split.find("observer.split"), std::string::npos) << split;
  EXPECT_NE(param_error("  model: lacey\n  by: region\n").find("needs label_region"), std::string::npos);
  EXPECT_NE(
      param_error("  model: lacey\n  by: region\n  label_region: {lower: [0, 0, 0.2], upper: [1, 1, 0.1]}\n")
          .find("upper corner must exceed"),
      std::string::npos);
  EXPECT_NE(
      param_error("  model: lacey\n  cell_sizes: [{size: [0.02, 0.02, 0.02]}, {size: [0.02, 0.02, 0.02]}]\n")
          .find("share the label"),
      std::string::npos);
}

}  // namespace
