// State machines at run time: the seed's EVADE/PATROL/ATTACK table, update order, messages
// handled by the current state first and then the global state.
#include <gtest/gtest.h>

#include "gbsp/entity/manifest.h"
#include "gbsp/entity/runtime.h"
#include "gbsp/gbspfile/gbsp_format.h"

using namespace gbsp;
using namespace gbsp::entity;

namespace {

// The seed's transition table, plus a global state that handles Alarm.
const char* kGuard = R"({
  "messages": [{"name": "Alarm", "id": 1}, {"name": "AllClear", "id": 2}],
  "entities": [{"classname": "guard", "name": "g", "fsm": {
    "name": "guard", "initial": "PATROL",
    "global": {"execute": "tick", "messages": [{"message": "Alarm", "action": "shout", "to": "ATTACK"},
                                               {"message": "AllClear", "action": "relax"}]},
    "states": [
      {"name": "EVADE", "enter": "enterEvade", "execute": "evade", "exit": "exitEvade"},
      {"name": "PATROL", "execute": "followPath", "messages": [{"message": "AllClear", "action": "yawn"}]},
      {"name": "ATTACK", "execute": "engageEnemy"}],
    "transitions": [
      {"from": "EVADE", "condition": "isSafe", "to": "PATROL"},
      {"from": "ATTACK", "condition": "!StrongerThanEnemy", "to": "EVADE"},
      {"from": "PATROL", "condition": "isThreatened && StrongerThanEnemy", "to": "ATTACK"},
      {"from": "PATROL", "condition": "isThreatened && !StrongerThanEnemy", "to": "EVADE"}]}}]})";

struct Guard {
  bool safe = false, threatened = false, stronger = false;
  std::vector<std::string> log;
  FsmBindings bindings() {
    FsmBindings b;
    b.condition("isSafe", [this] { return safe; });
    b.condition("isThreatened", [this] { return threatened; });
    b.condition("StrongerThanEnemy", [this] { return stronger; });
    for (const char* action :
         {"tick", "shout", "relax", "enterEvade", "evade", "exitEvade", "followPath", "yawn", "engageEnemy"}) {
      b.action(action, [this, action](const MessageEvent* m) {
        log.push_back(std::string(action) + (m ? "(" + std::to_string(m->id) + ")" : ""));
      });
    }
    return b;
  }
};

EntityLump guardLump() {
  Diagnostics diagnostics;
  return compileManifest("guard.json", kGuard, ManifestOptions{}, diagnostics);
}

}  // namespace

TEST(FsmInstance, followsTheSeedsTransitionTable) {
  const EntityLump lump = guardLump();
  Guard guard;
  FsmInstance fsm(lump.stateMachines[0], guard.bindings());
  fsm.start();
  EXPECT_EQ(fsm.currentStateName(), "PATROL");
  fsm.update();
  EXPECT_EQ(guard.log, (std::vector<std::string>{"tick", "followPath"}));
  EXPECT_EQ(fsm.currentStateName(), "PATROL");
  guard.threatened = true;
  guard.log.clear();
  fsm.update();  // threatened and weaker: evade
  EXPECT_EQ(fsm.currentStateName(), "EVADE");
  EXPECT_EQ(guard.log, (std::vector<std::string>{"tick", "followPath", "enterEvade"}));
  guard.log.clear();
  fsm.update();  // not safe yet
  EXPECT_EQ(fsm.currentStateName(), "EVADE");
  guard.safe = true;
  fsm.update();
  EXPECT_EQ(fsm.currentStateName(), "PATROL");
  EXPECT_EQ(guard.log, (std::vector<std::string>{"tick", "evade", "tick", "evade", "exitEvade"}));
  guard.stronger = true;
  fsm.update();
  EXPECT_EQ(fsm.currentStateName(), "ATTACK");
  guard.stronger = false;
  fsm.update();
  EXPECT_EQ(fsm.currentStateName(), "EVADE");
  EXPECT_EQ(fsm.updateCount(), 6u);
}

TEST(FsmInstance, handlesMessagesInTheCurrentStateBeforeTheGlobalState) {
  const EntityLump lump = guardLump();
  Guard guard;
  FsmInstance fsm(lump.stateMachines[0], guard.bindings());
  fsm.start();
  EXPECT_TRUE(fsm.handleMessage({0, 0, 2}));  // PATROL handles AllClear itself
  EXPECT_EQ(guard.log, (std::vector<std::string>{"yawn(2)"}));
  guard.log.clear();
  EXPECT_TRUE(fsm.handleMessage({0, 0, 1}));  // only the global state handles Alarm; it changes state
  EXPECT_EQ(guard.log, (std::vector<std::string>{"shout(1)"}));
  EXPECT_EQ(fsm.currentStateName(), "ATTACK");
  guard.log.clear();
  EXPECT_TRUE(fsm.handleMessage({0, 0, 2}));  // ATTACK does not handle AllClear: the global state does
  EXPECT_EQ(guard.log, (std::vector<std::string>{"relax(2)"}));
  EXPECT_FALSE(fsm.handleMessage({0, 0, 9}));  // nobody handles message 9
}

TEST(FsmInstance, refusesUnboundNames) {
  const EntityLump lump = guardLump();
  FsmBindings bindings;
  bindings.condition("isSafe", [] { return true; });
  try {
    FsmInstance fsm(lump.stateMachines[0], bindings);
    FAIL() << "unbound names were accepted";
  } catch (const Error& error) {
    EXPECT_NE(error.diagnostic().message.find("condition 'isThreatened'"), std::string::npos);
    EXPECT_NE(error.diagnostic().message.find("action 'tick'"), std::string::npos);
  }
}

TEST(EntityMap, holdsTheEntityLumpAGbspImageDecodesTo) {
  const EntityLump lump = guardLump();
  GbspFile written;
  written.tree.epsilon = 1e-6;
  written.entities = lump;
  const std::vector<uint8_t> bytes = encodeGbsp(written);
  GbspFile file;
  const DecodeStatus status = decodeGbsp(bytes, file);
  ASSERT_TRUE(status.ok) << status.message;
  ASSERT_TRUE(file.entities.has_value());
  const EntityMap map(std::move(*file.entities));
  EXPECT_EQ(map.lump(), lump);
  EXPECT_EQ(map.findEntity("g"), 0u);
  EXPECT_EQ(map.findEntity("nobody"), kNone);
  EXPECT_EQ(map.entitiesOfClass("guard"), (std::vector<uint32_t>{0}));
  ASSERT_NE(map.stateMachineOf(0), nullptr);
  EXPECT_EQ(map.stateMachineOf(0)->name, "guard");

  GbspFile missing;
  EXPECT_FALSE(readGbspFile("/nonexistent/map.gbsp", missing).ok);
  std::vector<uint8_t> broken = bytes;
  broken.resize(broken.size() - 3);
  EXPECT_FALSE(decodeGbsp(broken, missing).ok);
}
