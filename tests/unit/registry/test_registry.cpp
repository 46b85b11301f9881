// Plugin registry: finds plugins by name on its search path, refuses
// libraries with another ABI from their ELF record before loading them,
// refuses names that are paths, warns about bad search-path entries.
#include <gtest/gtest.h>

#include "sqdem/drag/drag_law.hpp"
#include "sqdem/plugin_abi.hpp"
#include "sqdem/registry.hpp"

namespace {

std::string failure(sqdem::Registry& r, const std::string& name) {
  try {
    r.get("drag", name);
  } catch (const sqdem::RegistryError& e) {
    return e.what();
  }
  return "";
}

TEST(Registry, FindsBuildTreePluginsNextToTheCore) {
  sqdem::Registry& r = sqdem::Registry::global();
  const auto names = r.available("drag");
  EXPECT_NE(std::find(names.begin(), names.end(), "holzer-sommerfeld"), names.end());
  const sqdem::ModelInfo& info = r.get("drag", "holzer-sommerfeld");
  EXPECT_NE(info.library.find("sqdem-drag-holzer-sommerfeld.so"), std::string::npos);
  EXPECT_FALSE(info.schema.doc().empty());
  EXPECT_EQ(&info, &r.get("drag", "holzer-sommerfeld"));  // loaded once
}

TEST(Registry, UnknownNameListsKnownAndNearest) {
  const std::string message = failure(sqdem::Registry::global(), "holzer-sommerfield");
  EXPECT_NE(message.find("unknown drag model 'holzer-sommerfield'"), std::string::npos) << message;
  EXPECT_NE(message.find("did you mean 'holzer-sommerfeld'"), std::string::npos) << message;
  EXPECT_NE(message.find("known: "), std::string::npos) << message;
}

TEST(Registry, UnknownCategoryIsAnError) {
  EXPECT_THROW(sqdem::Registry::global().get("solver", "cg"), sqdem::RegistryError);
}

TEST(Registry, AbiMismatchIsRefused) {
  sqdem::Registry r({SQDEM_BAD_PLUGIN_DIR});
  const std::string message = failure(r, "abi-mismatch");
  EXPECT_NE(message.find("plugin ABI version " + std::to_string(sqdem::kPluginAbiVersion + 1) +
                         " (core has " + std::to_string(sqdem::kPluginAbiVersion) + ")"),
            std::string::npos)
      << message;
}

TEST(Registry, PluginWithoutAbiSectionIsRefused) {
  sqdem::Registry r({SQDEM_BAD_PLUGIN_DIR});
  const std::string message = failure(r, "no-abi-section");
  EXPECT_NE(message.find("it has no sqdem ABI record (section .sqdem_plugin_abi)"), std::string::npos)
      << message;
  EXPECT_NE(message.find("rebuild it against this sqdem"), std::string::npos) << message;
}

TEST(Registry, NonLibraryFileIsRefusedBeforeDlopen) {
  sqdem::Registry r({SQDEM_BAD_PLUGIN_DIR});
  const std::string message = failure(r, "corrupt");
  EXPECT_NE(message.find("cannot load drag model 'corrupt'"), std::string::npos) << message;
  EXPECT_NE(message.find("sqdem-drag-corrupt.so"), std::string::npos) << message;
  EXPECT_NE(message.find("the file is not a shared library (no ELF header)"), std::string::npos) << message;
}

TEST(Registry, ModelNamesArePlainNames) {
  sqdem::Registry r({SQDEM_BAD_PLUGIN_DIR});
  for (const std::string name : {"../drag/abi-mismatch", "a/b", "..", ".hidden", ""}) {
    const std::string message = failure(r, name);
    EXPECT_NE(message.find("drag model name '" + name + "' is not a plain name"), std::string::npos)
        << message;
  }
}

TEST(Registry, LibstdcxxConfigurationMismatchSaysWhatToRebuild) {
  const sqdem::PluginAbi core = sqdem::PluginAbi::current();
  sqdem::PluginAbi plugin = core;
  EXPECT_EQ(core.mismatch(plugin), "");
  plugin.libstdcxx_checks = 1 - core.libstdcxx_checks;  // same layouts: accepted
  EXPECT_EQ(core.mismatch(plugin), "");
  plugin.cxx11_abi = 1 - core.cxx11_abi;
  plugin.libstdcxx_debug = 1 - core.libstdcxx_debug;
  const std::string message = core.mismatch(plugin);
  EXPECT_NE(message.find("libstdc++ dual ABI: the plugin was built with _GLIBCXX_USE_CXX11_ABI=" +
                         std::to_string(plugin.cxx11_abi)),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("libstdc++ debug mode: the plugin was built with"), std::string::npos) << message;
  EXPECT_NE(message.find("rebuild the plugin"), std::string::npos) << message;
}

TEST(Registry, SearchPathEnvironmentComesFirst) {
  setenv("SQDEM_PLUGIN_PATH", "/nonexistent/a:/nonexistent/b", 1);
  const auto path = sqdem::Registry::default_search_path();
  unsetenv("SQDEM_PLUGIN_PATH");
  ASSERT_GE(path.size(), 3u);
  EXPECT_EQ(path[0], "/nonexistent/a");
  EXPECT_EQ(path[1], "/nonexistent/b");
  EXPECT_EQ(path[2].filename(), "plugins");
}

TEST(Registry, BadSearchPathEntriesAreWarnings) {
  const std::string file = std::string(SQDEM_BAD_PLUGIN_DIR) + "/sqdem-drag-corrupt.so";
  setenv("SQDEM_PLUGIN_PATH", ("/nonexistent/a:" + file + ":" + SQDEM_BAD_PLUGIN_DIR).c_str(), 1);
  std::vector<std::string> warnings;
  const auto path = sqdem::Registry::default_search_path(warnings);
  unsetenv("SQDEM_PLUGIN_PATH");
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[0], "SQDEM_PLUGIN_PATH entry '/nonexistent/a' does not exist");
  EXPECT_NE(warnings[1].find("SQDEM_PLUGIN_PATH entry '" + file + "' is not a folder"), std::string::npos)
      << warnings[1];
  EXPECT_EQ(path.size(), 4u);  // kept: a folder may appear later
}

}  // namespace
