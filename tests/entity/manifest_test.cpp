// The manifest compiler: the demo manifest, and each validation rule with its JSON path.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "gbsp/entity/manifest.h"

using namespace gbsp;
using namespace gbsp::entity;

namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A small valid manifest that each test changes in one place.
std::string baseManifest(const std::string& fsm, const std::string& extra = "") {
  return R"({"version": 1, "messages": [{"name": "Ping", "id": 7}], )" + extra +
         R"("entities": [{"classname": "thing", "name": "a", "fsm": )" + fsm + "}]}";
}

std::string fsmWith(const std::string& states, const std::string& rows, const std::string& more = "") {
  return R"({"name": "m", "initial": "A", )" + more + R"("states": )" + states + R"(, "transitions": )" + rows + "}";
}

const std::string kTwoStates = R"([{"name": "A", "execute": "doA"}, {"name": "B", "final": true}])";
const std::string kOneRow = R"([{"from": "A", "condition": "go", "to": "B"}])";

// The message of the error compiling `text` throws ("" when it compiles).
std::string errorOf(const std::string& text, bool allowUnknown = false) {
  Diagnostics diagnostics;
  ManifestOptions options;
  options.allowUnknownClasses = allowUnknown;
  try {
    compileManifest("test.ents.json", text, options, diagnostics);
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::BadInput);
    EXPECT_EQ(error.diagnostic().file, "test.ents.json");
    return error.diagnostic().format();
  }
  return "";
}

std::vector<std::string> warningsOf(const std::string& text) {
  Diagnostics diagnostics;
  compileManifest("test.ents.json", text, ManifestOptions{}, diagnostics);
  std::vector<std::string> out;
  for (const Diagnostic& d : diagnostics.list()) out.push_back(d.format());
  return out;
}

#define EXPECT_CONTAINS(haystack, needle) EXPECT_NE((haystack).find(needle), std::string::npos) << (haystack)

}  // namespace

TEST(compileManifest, compilesTheKnightsDemo) {
  const std::string path = std::string(GBSP_SOURCE_DIR) + "/maps/knights/knights.ents.json";
  Diagnostics diagnostics;
  const EntityLump lump = compileManifest(path, readText(path), ManifestOptions{}, diagnostics);
  EXPECT_EQ(diagnostics.list().size(), 0u);
  ASSERT_EQ(lump.entities.size(), 2u);
  ASSERT_EQ(lump.stateMachines.size(), 2u);
  const StateMachine& knight = lump.stateMachines[lump.entities[0].stateMachine];
  EXPECT_EQ(knight.name, "knight");
  EXPECT_EQ(knight.states.size(), 5u);
  EXPECT_EQ(knight.global, kNone);
  EXPECT_EQ(knight.transitions.size(), 11u);
  EXPECT_EQ(knight.rowsOf(knight.findState("Rest")).size(), 4u);
  const StateMachine& squire = lump.stateMachines[lump.entities[1].stateMachine];
  ASSERT_NE(squire.global, kNone);
  EXPECT_EQ(squire.states[squire.global].name, "SquireGlobal");
  ASSERT_EQ(squire.states[squire.global].handlers.size(), 1u);
  EXPECT_EQ(squire.states[squire.global].handlers[0].messageId, 1);
  EXPECT_EQ(lump.plugins.size(), 1u);
  EXPECT_EQ(lump.findClass("Squire"), (std::pair<uint32_t, uint32_t>{0, 1}));
}

TEST(compileManifest, groupsRowsByStateKeepingTheirOrderAndNumbersNamesCanonically) {
  const std::string rows = R"([{"from": "B", "condition": "y", "to": "A"},
                               {"from": "A", "condition": "x && y", "to": "B"},
                               {"from": "A", "condition": "x", "to": "A"}])";
  Diagnostics diagnostics;
  const EntityLump lump = compileManifest("t.json", baseManifest(fsmWith(R"([{"name": "A"}, {"name": "B"}])", rows)),
                                          ManifestOptions{}, diagnostics);
  const StateMachine& m = lump.stateMachines[0];
  ASSERT_EQ(m.transitions.size(), 3u);
  EXPECT_EQ(m.transitions[0].from, 0u);
  EXPECT_EQ(m.transitions[1].from, 0u);
  EXPECT_EQ(m.transitions[1].to, 0u);  // "x" stays after "x && y"
  EXPECT_EQ(m.transitions[2].from, 1u);
  EXPECT_EQ(m.conditions, (std::vector<std::string>{"x", "y"}));
}

TEST(compileManifest, namesFileAndJsonPathOfConditionSyntaxErrors) {
  const std::string rows =
      R"([{"from": "A", "condition": "go", "to": "B"}, {"from": "A", "condition": "go &&", "to": "B"}])";
  EXPECT_EQ(errorOf(baseManifest(fsmWith(kTwoStates, rows))),
            "test.ents.json: /entities/0/fsm/transitions/1/condition: column 6: expected a condition name, 'true', '!' "
            "or '(', found the end of the condition in \"go &&\"");
}

TEST(compileManifest, rejectsEachBrokenRule) {
  // Unknown state (row target, initial, handler target).
  EXPECT_CONTAINS(errorOf(baseManifest(fsmWith(kTwoStates, R"([{"from": "A", "condition": "go", "to": "C"}])"))),
                  "/entities/0/fsm/transitions/0/to: unknown state 'C' (states: A, B)");
  EXPECT_CONTAINS(errorOf(baseManifest(R"({"name": "m", "initial": "Z", "states": [{"name": "A", "final": true}]})")),
                  "/entities/0/fsm/initial: unknown state 'Z'");
  // Unknown message.
  EXPECT_CONTAINS(errorOf(baseManifest(fsmWith(
                      R"([{"name": "A", "messages": [{"message": "Pong"}]}, {"name": "B", "final": true}])", kOneRow))),
                  "/entities/0/fsm/states/0/messages/0/message: unknown message 'Pong' (declared messages: Ping)");
  // Duplicate state names.
  EXPECT_CONTAINS(
      errorOf(baseManifest(fsmWith(R"([{"name": "A"}, {"name": "A"}])", "[]"))),
      "/entities/0/fsm/states/1/name: duplicate state name 'A' (first defined at /entities/0/fsm/states/0)");
  // Two rows of one state with the same condition (after canonicalization).
  EXPECT_CONTAINS(
      errorOf(baseManifest(fsmWith(
          kTwoStates,
          R"J([{"from": "A", "condition": "a && b", "to": "B"}, {"from": "A", "condition": "(a) && (b)", "to": "A"}])J"))),
      "/entities/0/fsm/transitions/1/condition: state 'A' already has a row with condition \"a && b\"");
  // No initial state.
  EXPECT_CONTAINS(errorOf(baseManifest(R"({"name": "m", "states": [{"name": "A", "final": true}]})")),
                  "/entities/0/fsm: no initial state");
  // Versions out of range.
  EXPECT_CONTAINS(errorOf(R"({"version": 2})"), "/version: manifest version 2 is out of range");
  EXPECT_CONTAINS(errorOf(R"({"plugins": [{"title": "P", "version": 0}]})"),
                  "/plugins/0/version: version 0 is out of range [1, 65535]");
  EXPECT_CONTAINS(
      errorOf(R"({"plugins": [{"title": "P", "version": 1, "classes": [{"class_name": "C", "version": 70000}]}]})"),
      "/plugins/0/classes/0/version: version 70000 is out of range");
  // Duplicate class names across plugins.
  EXPECT_CONTAINS(errorOf(R"({"plugins": [{"title": "P", "version": 1, "classes": [{"class_name": "C", "version": 1}]},
                                          {"title": "Q", "version": 1, "classes": [{"class_name": "C", "version": 1}]}]})"),
                  "/plugins/1/classes/0/class_name: duplicate class name 'C' (also declared at test.ents.json: "
                  "/plugins/0/classes/0/class_name)");
  // Unknown classname when plugins are declared, unless allowed.
  const std::string plugin =
      R"("plugins": [{"title": "P", "version": 1, "classes": [{"class_name": "C", "version": 1}]}], )";
  const std::string unknownClass = baseManifest(fsmWith(kTwoStates, kOneRow), plugin);
  EXPECT_CONTAINS(errorOf(unknownClass),
                  "/entities/0/classname: no declared plugin provides class 'thing' (declared classes: C");
  EXPECT_EQ(errorOf(unknownClass, true), "");
  // Message and structure errors.
  EXPECT_CONTAINS(errorOf(R"({"messages": [{"name": "A", "id": 1}, {"name": "B", "id": 1}]})"),
                  "/messages/1/id: duplicate message id 1");
  EXPECT_CONTAINS(errorOf(R"({"messages": [{"name": "A", "id": -1}]})"),
                  "/messages/0/id: message id -1 is out of range");
  EXPECT_CONTAINS(errorOf(R"({"entities": [{"classname": "x", "orign": [0, 0, 0]}]})"),
                  "/entities/0/orign: unknown member 'orign'");
  EXPECT_CONTAINS(errorOf(R"({"entities": [{"classname": "x", "origin": [0, 0]}]})"),
                  "/entities/0/origin: expected an array of 3 numbers");
  EXPECT_CONTAINS(errorOf("{\"entities\": [\n  {\"classname\": }]}"),
                  "test.ents.json:2: not valid JSON: parse error at line 2, column 17");
  EXPECT_CONTAINS(errorOf(R"({"entities": [{"classname": "x", "fsm": "nope"}]})"),
                  "/entities/0/fsm: unknown state machine 'nope'");
}

TEST(compileManifest, warnsAboutUnreachableStatesAndStatesWithNoWayOut) {
  const std::string states = R"([{"name": "A"}, {"name": "B"}, {"name": "C", "final": true}, {"name": "D"}])";
  const std::vector<std::string> warnings = warningsOf(baseManifest(fsmWith(
      states, R"([{"from": "A", "condition": "go", "to": "B"}, {"from": "D", "condition": "go", "to": "A"}])")));
  ASSERT_EQ(warnings.size(), 3u);
  EXPECT_CONTAINS(warnings[0], "/entities/0/fsm/states/1: state 'B' of state machine 'm' has no way out");
  EXPECT_CONTAINS(warnings[1], "/entities/0/fsm/states/2: state 'C' of state machine 'm' cannot be reached");
  EXPECT_CONTAINS(warnings[2], "/entities/0/fsm/states/3: state 'D' of state machine 'm' cannot be reached");
  // A global handler that changes state is a way out of every state and reaches its target.
  const std::string global = R"("global": {"messages": [{"message": "Ping", "to": "C"}]}, )";
  EXPECT_TRUE(warningsOf(baseManifest(fsmWith(R"([{"name": "A"}, {"name": "C"}])", "[]", global))).empty());
}

TEST(compileEntities, joinsTheMapsEntitiesAfterTheManifests) {
  Map map;
  map.sourceFile = "level.obj";
  MapEntity lamp;
  lamp.name = "lamp";
  lamp.keyValues = {{"classname", "light"}, {"light", "300"}};
  lamp.origin = Vec3{1, 2, 3};
  map.entities.push_back(lamp);
  MapEntity world;
  world.number = 0;
  world.place = "entity 0";
  world.keyValues = entityKeysFromJson(R"({"classname": "worldspawn", "wad": "base.wad"})", "level.obj", 1, "entity 0");
  map.entities.push_back(world);
  EntitySources sources;
  sources.manifestFile = "m.json";
  sources.manifestText =
      R"([{"index": 5, "classname": "info_player_start", "origin": [8, 0, 24], "keys": {"classname": "info_player_start", "origin": "8 0 24"}}])";
  sources.map = &map;
  Diagnostics diagnostics;
  EntityNumbers numbers;
  const EntityLump lump = compileEntities(sources, ManifestOptions{}, diagnostics, &numbers);
  ASSERT_EQ(lump.entities.size(), 3u);
  // The numbered map entity's lump index (the lamp has no number).
  EXPECT_EQ(numbers, (EntityNumbers{{0u, 2u}}));
  EXPECT_EQ(lump.entities[0].classname, "info_player_start");
  EXPECT_EQ(lump.entities[0].origin, (std::array<double, 3>{8, 0, 24}));
  EXPECT_EQ(lump.entities[0].keys.size(), 1u);  // "origin"; the classname key is the classname
  EXPECT_EQ(lump.entities[1].name, "lamp");
  EXPECT_EQ(lump.entities[1].origin, (std::array<double, 3>{1, 2, 3}));
  EXPECT_EQ(lump.entities[2].classname, "worldspawn");
  EXPECT_EQ(lump.entities[2].keys, (std::vector<std::pair<std::string, std::string>>{{"wad", "base.wad"}}));
}

TEST(compileEntities, verifiesLoadedPluginsAgainstTheirDeclaration) {
  EntitySources sources;
  sources.manifestFile = "m.json";
  sources.manifestText =
      R"({"plugins": [{"title": "P", "version": 1, "library": "p", "classes": [{"class_name": "C", "version": 1}]}]})";
  PluginDescriptor loaded;
  loaded.title = "P";
  loaded.library = "p";
  loaded.classes.push_back({"C", 1, "", "", 1});
  sources.plugins.push_back({"libp.so", loaded});
  Diagnostics diagnostics;
  EXPECT_EQ(compileEntities(sources, ManifestOptions{}, diagnostics).plugins.size(), 1u);
  sources.plugins[0].descriptor.classes[0].version = 2;
  try {
    compileEntities(sources, ManifestOptions{}, diagnostics);
    FAIL() << "a differing plugin was accepted";
  } catch (const Error& error) {
    EXPECT_CONTAINS(error.diagnostic().format(),
                    "m.json: /plugins/0: the declared plugin 'p' differs from libp.so: class 'C' version 1 vs 2");
  }
}

TEST(defaultManifestPath, replacesTheMapsExtension) {
  EXPECT_EQ(defaultManifestPath("maps/knights/knights.obj"), "maps/knights/knights.ents.json");
  EXPECT_EQ(defaultManifestPath("a.b/level"), "a.b/level.ents.json");
}
