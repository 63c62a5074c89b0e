// What a game needs at run time from a compiled map's entity lump: the map read-only (from
// the lump the .gbsp codec decoded), entity look-ups, and state machine instances driven the way the
// seed's CStateMachine drives them:
//
//   update():         the global state's execute action, then the current state's, then the
//                     current state's rows in order; the first whose condition holds changes
//                     state (exit action of the old state, enter action of the new one).
//   handleMessage():  the current state's handler first, then the global state's; returns
//                     whether one handled it (the seed's HandleMessage).
//
// Conditions and actions are bound by name once, when the instance is made; from then on the
// instance works with ids only.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "gbsp/entity/entity_model.h"
#include "gbsp/entity/gbsp_plugin_abi.h"

namespace gbsp::entity {

using MessageEvent = GbspMessage;

class EntityMap {
 public:
  // The entities of a decoded file's entity lump (gbsp/gbspfile/gbsp_format.h: readGbspFile
  // or decodeGbsp gives GbspFile::entities; a file without one has no entities).
  EntityMap() = default;
  explicit EntityMap(EntityLump lump) : lump_(std::move(lump)) {}

  const EntityLump& lump() const { return lump_; }
  const Entity& entity(uint32_t index) const { return lump_.entities[index]; }
  size_t entityCount() const { return lump_.entities.size(); }
  uint32_t findEntity(std::string_view name) const { return lump_.findEntity(name); }
  std::vector<uint32_t> entitiesOfClass(std::string_view classname) const;
  // The state machine that drives entity `index`, or nullptr.
  const StateMachine* stateMachineOf(uint32_t index) const;

 private:
  EntityLump lump_;
};

// Predicates and actions by name. An action receives the message being handled, or nullptr
// when it runs as an enter, execute or exit action.
class FsmBindings {
 public:
  using Condition = std::function<bool()>;
  using Action = std::function<void(const MessageEvent*)>;
  FsmBindings& condition(const std::string& name, Condition predicate);
  FsmBindings& action(const std::string& name, Action action);

  const Condition* findCondition(const std::string& name) const;
  const Action* findAction(const std::string& name) const;

 private:
  std::vector<std::pair<std::string, Condition>> conditions_;
  std::vector<std::pair<std::string, Action>> actions_;
};

class FsmInstance {
 public:
  // Binds every condition and action `machine` names; throws Error(BadInput) listing the
  // names `bindings` lacks. `machine` must outlive the instance.
  FsmInstance(const StateMachine& machine, const FsmBindings& bindings);

  // Runs the global state's and the initial state's enter actions (once, before updates).
  void start();
  void update();
  bool handleMessage(const MessageEvent& message);
  // Exit action of the current state, then the enter action of `state` (a regular state).
  void changeState(uint32_t state);

  uint32_t currentState() const { return current_; }
  const std::string& currentStateName() const { return machine_->states[current_].name; }
  uint32_t previousState() const { return previous_; }
  const StateMachine& machine() const { return *machine_; }
  uint64_t updateCount() const { return updates_; }

 private:
  void run(uint32_t action, const MessageEvent* message);
  bool handleIn(uint32_t state, const MessageEvent& message);

  const StateMachine* machine_;
  std::vector<FsmBindings::Condition> conditions_;
  std::vector<FsmBindings::Action> actions_;
  std::vector<std::pair<uint32_t, uint32_t>> rows_;  // per state: first row, row count
  uint32_t current_;
  uint32_t previous_ = kNone;
  uint64_t updates_ = 0;
  bool started_ = false;
};

}  // namespace gbsp::entity
