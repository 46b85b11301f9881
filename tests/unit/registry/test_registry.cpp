// Plugin registry: finds plugins by name on its search path, refuses
// libraries with another ABI, reports dlopen failures with dlerror().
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

TEST(Registry, DlopenFailureCarriesDlerror) {
  sqdem::Registry r({SQDEM_BAD_PLUGIN_DIR});
  const std::string message = failure(r, "corrupt");
  EXPECT_NE(message.find("cannot load drag model 'corrupt'"), std::string::npos) << message;
  EXPECT_NE(message.find("sqdem-drag-corrupt.so"), std::string::npos) << message;
  EXPECT_NE(message.find("invalid ELF header"), std::string::npos) << message;  // dlerror()'s words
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

}  // namespace
