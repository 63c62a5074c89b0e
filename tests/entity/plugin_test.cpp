// Plugin libraries: the sample plugin's descriptors, the plugin manager, and bad libraries.
#include <gtest/gtest.h>

#include "gbsp/entity/plugin.h"
#include "gbsp/model/diagnostics.h"

using namespace gbsp;
using namespace gbsp::entity;

TEST(libraryNameOf, dropsFolderPrefixAndExtension) {
  EXPECT_EQ(libraryNameOf("build/plugins/libknights.so"), "knights");
  EXPECT_EQ(libraryNameOf("tools.so"), "tools");
  EXPECT_EQ(libraryNameOf("lib"), "lib");
}

TEST(readPluginLibrary, readsTheSamplePluginsDescriptors) {
  const PluginDescriptor plugin = readPluginLibrary(GBSP_KNIGHTS_PLUGIN);
  EXPECT_EQ(plugin.title, "Knights");
  EXPECT_EQ(plugin.package, "ENTITY_PACKAGE");
  EXPECT_EQ(plugin.library, "knights");
  EXPECT_EQ(plugin.version, 1u);
  ASSERT_EQ(plugin.classes.size(), 2u);
  EXPECT_EQ(plugin.classes[0].className, "Knight");
  EXPECT_EQ(plugin.classes[1].className, "Squire");
  EXPECT_EQ(plugin.classes[1].superClass, static_cast<uint32_t>(SuperClass::Entity));
}

TEST(readPluginLibrary, distinguishesMissingFilesFromNonPlugins) {
  try {
    readPluginLibrary("/nonexistent/libnothing.so");
    FAIL();
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::Io);
  }
  // A text file is no shared library.
  const std::string notALibrary = std::string(GBSP_SOURCE_DIR) + "/maps/knights/knights.obj";
  try {
    readPluginLibrary(notALibrary);
    FAIL();
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::BadInput);
    EXPECT_NE(error.diagnostic().message.find("cannot be loaded as a plugin"), std::string::npos);
  }
}

TEST(describePlugin, checksTheAbiVersionAndVersions) {
  GbspClassInfo classes[1] = {{"C", "", "", GBSP_SUPER_UTILITY, 1, nullptr, nullptr, nullptr, nullptr}};
  GbspPluginInfo info{GBSP_PLUGIN_ABI_VERSION, "P", nullptr, nullptr, 1, nullptr, 1, classes, nullptr};
  EXPECT_EQ(describePlugin(info, "libp.so").classes[0].superClass, static_cast<uint32_t>(SuperClass::Utility));
  info.abi_version = 2;
  EXPECT_THROW(describePlugin(info, "libp.so"), Error);
  info.abi_version = GBSP_PLUGIN_ABI_VERSION;
  classes[0].version = 0;
  EXPECT_THROW(describePlugin(info, "libp.so"), Error);
  classes[0].version = 1;
  classes[0].super_class_id = 99;
  EXPECT_THROW(describePlugin(info, "libp.so"), Error);
}

TEST(pluginInfoData, roundTripsThroughItsTextFormByteForByte) {
  GbspClassInfo classes[1] = {{"Lamp", "A\nlamp", "", GBSP_SUPER_ENTITY, 3, nullptr, nullptr, nullptr, nullptr}};
  GbspPluginInfo info{GBSP_PLUGIN_ABI_VERSION, "P 12\n", "d", nullptr, 7, "PKG", 1, classes, nullptr};
  const PluginInfoData data = pluginInfoData(info);
  PluginInfoData back;
  std::string problem;
  ASSERT_TRUE(decodePluginInfoData(encodePluginInfoData(data), back, problem)) << problem;
  EXPECT_EQ(back.title, "P 12\n");
  EXPECT_EQ(back.classes.at(0).title, "A\nlamp");
  EXPECT_EQ(describePlugin(back, "libp.so"), describePlugin(info, "libp.so"));
  // Truncated, or with a trailing byte: refused.
  const std::string text = encodePluginInfoData(data);
  EXPECT_FALSE(decodePluginInfoData(text.substr(0, text.size() - 1), back, problem));
  EXPECT_FALSE(decodePluginInfoData(text + "x", back, problem));
  EXPECT_FALSE(decodePluginInfoData("", back, problem));
}

TEST(describePlugin, rejectsStringsThatAreNotUtf8) {
  GbspClassInfo classes[1] = {{"Lamp", "", "", GBSP_SUPER_ENTITY, 1, nullptr, nullptr, nullptr, nullptr}};
  GbspPluginInfo info{GBSP_PLUGIN_ABI_VERSION, "Caf\xc3\xa9", nullptr, nullptr, 1, nullptr, 1, classes, nullptr};
  EXPECT_NO_THROW(describePlugin(info, "libp.so"));
  for (const char* bad : {"\x80", "\xc3", "\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80"}) {
    classes[0].class_name = bad;
    try {
      describePlugin(info, "libp.so");
      ADD_FAILURE() << "accepted a class name that is not UTF-8";
    } catch (const Error& error) {
      EXPECT_NE(std::string(error.what()).find("/classes/0/class_name: the string is not valid UTF-8"),
                std::string::npos)
          << error.what();
    }
  }
}

TEST(PluginManager, loadsTheMapsPluginsFromAFolderAndCreatesClassesByName) {
  EntityLump lump;
  lump.plugins.push_back(readPluginLibrary(GBSP_KNIGHTS_PLUGIN));
  PluginManager manager;
  EXPECT_EQ(manager.loadForMap(lump, GBSP_PLUGIN_DIR), 1u);
  ASSERT_NE(manager.findClass("Knight"), nullptr);
  EXPECT_EQ(manager.findClass("Dragon"), nullptr);
  EXPECT_EQ(manager.classesWithSuperClass(GBSP_SUPER_ENTITY).size(), 2u);
  EXPECT_TRUE(manager.classesWithSuperClass(GBSP_SUPER_EDITOR).empty());
  ClassInstance knight = manager.create("Knight");
  ASSERT_TRUE(knight);
  const GbspBehaviour* behaviour = knight.info()->behaviour;
  ASSERT_NE(behaviour, nullptr);
  const int32_t rested = behaviour->find_condition("rested");
  ASSERT_GE(rested, 0);
  EXPECT_EQ(behaviour->test_condition(knight.get(), rested), 0);  // the knight starts tired
  EXPECT_EQ(behaviour->find_condition("flying"), -1);
  EXPECT_THROW(manager.create("Dragon"), Error);
  // Loading the same classes twice is refused.
  EXPECT_THROW(manager.load(GBSP_KNIGHTS_PLUGIN), Error);
}

TEST(PluginManager, refusesAMapWhosePluginDiffersFromTheLibrary) {
  EntityLump lump;
  lump.plugins.push_back(readPluginLibrary(GBSP_KNIGHTS_PLUGIN));
  lump.plugins[0].version = 2;
  PluginManager manager;
  EXPECT_THROW(manager.loadForMap(lump, GBSP_PLUGIN_DIR), Error);
  lump.plugins[0].library = "absent";
  try {
    PluginManager other;
    other.loadForMap(lump, GBSP_PLUGIN_DIR);
    FAIL();
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::Io);
  }
}
