// The entity dump leaves documented defaults out, the state-machine DOT never confuses a state
// with its start marker, and the manifest's limits and messages: a nesting of exactly 64
// levels is accepted, quoted values are capped, JSON positions count from 1, a member given
// twice is an error (docs/entities.md).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <regex>

#include "gbsp/entity/canonical.h"
#include "gbsp/entity/condition.h"
#include "gbsp/entity/manifest.h"

using namespace gbsp;
using namespace gbsp::entity;

namespace {

EntityLump compile(const std::string& text) {
  Diagnostics diagnostics;
  return compileManifest("test.ents.json", text, ManifestOptions{}, diagnostics);
}

// The message of the error compiling `text` throws ("" when it compiles).
std::string errorOf(const std::string& text) {
  try {
    compile(text);
  } catch (const Error& error) {
    EXPECT_EQ(error.kind(), ErrorKind::BadInput);
    return error.diagnostic().format();
  }
  return "";
}

#define EXPECT_CONTAINS(haystack, needle) EXPECT_NE((haystack).find(needle), std::string::npos) << (haystack)

std::string machine(const std::string& states, const std::string& more = "") {
  return R"({"schema_version": 1, "entities": [{"classname": "thing", "fsm": {"name": "m", "initial": "A", )" + more +
         R"("states": )" + states + R"(, "transitions": [{"from": "A", "condition": "go", "to": "B"}]}}]})";
}

const std::string kStates = R"([{"name": "A"}, {"name": "B", "final": true}])";

}  // namespace

TEST(canonicalManifest, leavesOutTheDefaultSuperClassAndGlobalStateName) {
  const std::string text = R"({"schema_version": 1,
    "plugins": [{"title": "P", "version": 1, "classes": [
      {"class_name": "Plain", "super_class": "ENTITY", "version": 1},
      {"class_name": "Tool", "super_class": "EDITOR", "version": 1}]}],
    "entities": [{"classname": "Plain", "fsm": {"name": "m", "initial": "A", "global": {"execute": "tick"},
      "states": [{"name": "A"}, {"name": "B", "final": true}],
      "transitions": [{"from": "A", "condition": "go", "to": "B"}]}},
      {"classname": "Tool", "fsm": {"name": "n", "initial": "A", "global": {"name": "Watcher", "execute": "tick"},
      "states": [{"name": "A"}, {"name": "B", "final": true}],
      "transitions": [{"from": "A", "condition": "go", "to": "B"}]}}]})";
  const EntityLump lump = compile(text);
  const std::string dump = canonicalManifest(lump);
  const nlohmann::json json = nlohmann::json::parse(dump);
  EXPECT_EQ(json["schema_version"], 1);
  EXPECT_FALSE(json.contains("version")) << "the manifest version is schema_version";
  const auto& classes = json["plugins"][0]["classes"];
  EXPECT_FALSE(classes[0].contains("super_class")) << dump;  // ENTITY, the default
  EXPECT_EQ(classes[1]["super_class"], "EDITOR");
  const auto& machines = json["state_machines"];
  ASSERT_EQ(machines.size(), 2u);
  EXPECT_FALSE(machines[0]["global"].contains("name")) << dump;  // "Global", the default
  EXPECT_EQ(machines[1]["global"]["name"], "Watcher");
  EXPECT_EQ(dump.find("\"Global\""), std::string::npos) << dump;
  EXPECT_EQ(dump.find("\"ENTITY\""), std::string::npos) << dump;
  // Compiling the dump gives the same lump and the same dump: the defaults come back.
  const EntityLump again = compile(dump);
  EXPECT_EQ(again.stateMachines[0].states[again.stateMachines[0].global].name, "Global");
  EXPECT_EQ(canonicalManifest(again), dump);
}

TEST(compileManifest, readsSchemaVersionAndTheOlderVersionButNotBoth) {
  EXPECT_EQ(errorOf(R"({"schema_version": 1})"), "");
  EXPECT_EQ(errorOf(R"({"version": 1})"), "");
  EXPECT_CONTAINS(errorOf(R"({"schema_version": 1, "version": 1})"), "give the manifest version once");
  EXPECT_CONTAINS(errorOf(R"({"schema_version": 2})"), "/schema_version: manifest version 2 is out of range");
}

TEST(stateMachineDot, aStateNamedLikeTheStartMarkerStaysAState) {
  const EntityLump lump =
      compile(machine(R"([{"name": "A"}, {"name": "B", "final": true}, {"name": "__start", "final": true}])"));
  const std::string plain = stateMachineDot(lump, lump.stateMachines[0]);
  EXPECT_CONTAINS(plain, "\"__start\" [label=\"__start\"");  // the state, drawn as a state
  // The marker is a point under another name, and its one arrow goes to the initial state.
  const std::regex point("\"(_+start_+)\" \\[shape=point");
  std::smatch found;
  ASSERT_TRUE(std::regex_search(plain, found, point)) << plain;
  const std::string marker = found[1];
  EXPECT_NE(marker, "__start");
  EXPECT_CONTAINS(plain, "\"" + marker + "\" -> \"A\";");
  EXPECT_EQ(plain.find("\"__start\" [shape=point"), std::string::npos) << plain;
  EXPECT_EQ(plain.find("\"__start\" -> \"A\";"), std::string::npos) << plain;
  // Without such a state the marker keeps its plain name.
  const EntityLump other = compile(machine(kStates));
  EXPECT_CONTAINS(stateMachineDot(other, other.stateMachines[0]), "\"__start\" [shape=point");
}

TEST(compileCondition, acceptsANestingOfExactly64AndRejects65) {
  auto nested = [](int levels, const std::string& open, const std::string& close) {
    std::string text;
    for (int i = 0; i < levels; ++i) text += open;
    text += "a";
    for (int i = 0; i < levels; ++i) text += close;
    return text;
  };
  for (const auto& [open, close] : {std::pair{"(", ")"}, std::pair{"!", ""}}) {
    std::vector<std::string> names;
    std::vector<uint32_t> code;
    ConditionError error;
    EXPECT_TRUE(compileCondition(nested(64, open, close), names, code, error)) << open << ": " << error.message;
    EXPECT_EQ(checkConditionCode(code, uint32_t(names.size())), "");
    EXPECT_FALSE(compileCondition(nested(65, open, close), names, code, error)) << open;
    EXPECT_NE(error.message.find("deeper than 64 levels"), std::string::npos) << error.message;
  }
}

TEST(compileCondition, keepsAtMost64OperandsPendingSoTheCodeFitsTheEvaluator) {
  // a0 && (a1 && (a2 && ...)): n operands pending before the first && is applied.
  auto chain = [](int operands) {
    std::string text;
    for (int i = 0; i < operands; ++i) text += (i ? " && (a" : "a") + std::to_string(i);
    for (int i = 1; i < operands; ++i) text += ")";
    return text;
  };
  std::vector<std::string> names;
  std::vector<uint32_t> code;
  ConditionError error;
  ASSERT_TRUE(compileCondition(chain(64), names, code, error)) << error.message;
  EXPECT_EQ(checkConditionCode(code, uint32_t(names.size())), "");
  EXPECT_TRUE(evaluateCondition(code, [](uint32_t) { return true; }));
  EXPECT_FALSE(evaluateCondition(code, [](uint32_t id) { return id != 63; }));
  EXPECT_FALSE(compileCondition(chain(65), names, code, error));
  EXPECT_NE(error.message.find("more than 64 operands pending"), std::string::npos) << error.message;
}

TEST(compileManifest, capsAQuotedBadValue) {
  const std::string huge(5 * 1024 * 1024, 'x');
  const std::string message =
      errorOf(R"({"schema_version": 1, "entities": [{"classname": "thing", "fsm": ")" + huge + R"("}]})");
  EXPECT_CONTAINS(message, "unknown state machine 'xxxx");
  EXPECT_CONTAINS(message, "\u2026'");
  EXPECT_LT(message.size(), 400u) << message.size();
  // A long member name, in the message and in the JSON path, is capped too.
  const std::string member =
      errorOf(R"({"schema_version": 1, "entities": [{"classname": "thing", ")" + huge + R"(": 1}]})");
  EXPECT_CONTAINS(member, "unknown member 'xxx");
  EXPECT_LT(member.size(), 800u) << member.size();
  // A multi-byte character is never cut in half.
  std::string accents;
  for (int i = 0; i < 100; ++i) accents += "\u00e9";
  const std::string utf8 =
      errorOf(R"({"schema_version": 1, "entities": [{"classname": "thing", "fsm": ")" + accents + R"("}]})");
  EXPECT_CONTAINS(utf8, "\u00e9\u2026'");
}

TEST(compileManifest, countsJsonColumnsFromOne) {
  // nlohmann reports an error on a line's newline as "line 2, column 0".
  const std::string message = errorOf("{\"schema_version\": 1, \"entities\": [{\"classname\": \"abc\n\"}]}");
  EXPECT_CONTAINS(message, "test.ents.json:1: not valid JSON: ");
  EXPECT_CONTAINS(message, "at line 1, column 54");  // the newline, the 54th byte of line 1
  EXPECT_EQ(message.find("column 0"), std::string::npos) << message;
  EXPECT_CONTAINS(errorOf("{\"entities\": [\n  {\"classname\": }]}"),
                  "test.ents.json:2: not valid JSON: parse error at line 2, column 17");
}

TEST(compileManifest, rejectsAMemberGivenTwiceNamingItAndItsLine) {
  const std::string text =
      "{\"schema_version\": 1,\n \"entities\": [{\"classname\": \"a\",\n   \"name\": \"one\", \"name\": \"two\"}]}";
  const std::string message = errorOf(text);
  EXPECT_CONTAINS(
      message,
      "test.ents.json:3: column 19: the member 'name' appears twice in one object (first at line 3, column 4)");
  // The same name in two objects, or as a value, is fine.
  EXPECT_EQ(
      errorOf(
          R"({"schema_version": 1, "entities": [{"classname": "a", "name": "name"}, {"classname": "b", "name": "c"}]})"),
      "");
  EXPECT_CONTAINS(errorOf(R"({"schema_version": 1, "schema_version": 1})"),
                  "the member 'schema_version' appears twice");
}
