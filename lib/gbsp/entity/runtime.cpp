// The run-time side of the entity lump: entity look-ups and state machine instances.
#include "gbsp/entity/runtime.h"

#include "gbsp/entity/condition.h"
#include "gbsp/model/diagnostics.h"

namespace gbsp::entity {

std::vector<uint32_t> EntityMap::entitiesOfClass(std::string_view classname) const {
  std::vector<uint32_t> out;
  for (uint32_t i = 0; i < lump_.entities.size(); ++i)
    if (lump_.entities[i].classname == classname) out.push_back(i);
  return out;
}

const StateMachine* EntityMap::stateMachineOf(uint32_t index) const {
  const uint32_t machine = lump_.entities[index].stateMachine;
  return machine == kNone ? nullptr : &lump_.stateMachines[machine];
}

FsmBindings& FsmBindings::condition(const std::string& name, Condition predicate) {
  conditions_.emplace_back(name, std::move(predicate));
  return *this;
}

FsmBindings& FsmBindings::action(const std::string& name, Action action) {
  actions_.emplace_back(name, std::move(action));
  return *this;
}

const FsmBindings::Condition* FsmBindings::findCondition(const std::string& name) const {
  for (auto it = conditions_.rbegin(); it != conditions_.rend(); ++it)
    if (it->first == name) return &it->second;
  return nullptr;
}

const FsmBindings::Action* FsmBindings::findAction(const std::string& name) const {
  for (auto it = actions_.rbegin(); it != actions_.rend(); ++it)
    if (it->first == name) return &it->second;
  return nullptr;
}

FsmInstance::FsmInstance(const StateMachine& machine, const FsmBindings& bindings)
    : machine_(&machine), current_(machine.initial) {
  std::string missing;
  for (const std::string& name : machine.conditions) {
    const FsmBindings::Condition* c = bindings.findCondition(name);
    if (!c) missing += (missing.empty() ? "" : ", ") + ("condition '" + name + "'");
    conditions_.push_back(c ? *c : FsmBindings::Condition());
  }
  for (const std::string& name : machine.actions) {
    const FsmBindings::Action* a = bindings.findAction(name);
    if (!a) missing += (missing.empty() ? "" : ", ") + ("action '" + name + "'");
    actions_.push_back(a ? *a : FsmBindings::Action());
  }
  if (!missing.empty()) {
    throwInputError("", 0, "state machine '" + machine.name + "'", "unbound names: " + missing);
  }
  rows_.assign(machine.states.size(), {0, 0});
  for (uint32_t i = 0; i < machine.transitions.size(); ++i) {
    auto& [first, count] = rows_[machine.transitions[i].from];
    if (count == 0) first = i;
    ++count;
  }
}

void FsmInstance::run(uint32_t action, const MessageEvent* message) {
  if (action != kNone) actions_[action](message);
}

void FsmInstance::start() {
  if (started_) return;
  started_ = true;
  if (machine_->global != kNone) run(machine_->states[machine_->global].enter, nullptr);
  run(machine_->states[current_].enter, nullptr);
}

void FsmInstance::changeState(uint32_t state) {
  run(machine_->states[current_].exit, nullptr);
  previous_ = current_;
  current_ = state;
  run(machine_->states[current_].enter, nullptr);
}

void FsmInstance::update() {
  start();
  ++updates_;
  if (machine_->global != kNone) run(machine_->states[machine_->global].execute, nullptr);
  const uint32_t before = current_;
  run(machine_->states[current_].execute, nullptr);
  // A message handled during the execute action may already have changed the state; the new
  // state's rows are tried on the next update.
  if (current_ != before) return;
  const auto [first, count] = rows_[current_];
  const auto value = [this](uint32_t id) { return conditions_[id](); };
  for (uint32_t i = first; i < first + count; ++i) {
    const Transition& row = machine_->transitions[i];
    if (evaluateCondition(row.code, value)) {
      changeState(row.to);
      return;
    }
  }
}

bool FsmInstance::handleIn(uint32_t state, const MessageEvent& message) {
  for (const Handler& h : machine_->states[state].handlers) {
    if (h.messageId != message.id) continue;
    run(h.action, &message);
    if (h.next != kNone) changeState(h.next);
    return true;
  }
  return false;
}

bool FsmInstance::handleMessage(const MessageEvent& message) {
  if (handleIn(current_, message)) return true;
  return machine_->global != kNone && handleIn(machine_->global, message);
}

}  // namespace gbsp::entity
