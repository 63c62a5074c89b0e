// Look-ups over the entity model.
#include "gbsp/entity/entity_model.h"

#include <algorithm>

namespace gbsp::entity {
namespace {
constexpr const char* kSuperClassNames[kSuperClassCount] = {"ENTITY", "EDITOR", "UTILITY", "RENDERER",
                                                            "SOUND",  "INPUT",  "PROVIDER"};
}

const char* superClassName(uint32_t id) {
  return id >= 1 && id <= kSuperClassCount ? kSuperClassNames[id - 1] : nullptr;
}

uint32_t superClassFromName(std::string_view name) {
  for (uint32_t id = 1; id <= kSuperClassCount; ++id) {
    if (name == kSuperClassNames[id - 1]) return id;
  }
  return kNone;
}

uint32_t StateMachine::findState(std::string_view stateName) const {
  for (uint32_t i = 0; i < states.size(); ++i)
    if (states[i].name == stateName) return i;
  return kNone;
}

std::span<const Transition> StateMachine::rowsOf(uint32_t state) const {
  // Rows are sorted by state: two binary searches (a machine of 50,000 states stays fast).
  const auto begin =
      std::partition_point(transitions.begin(), transitions.end(), [&](const Transition& t) { return t.from < state; });
  const auto end = std::partition_point(begin, transitions.end(), [&](const Transition& t) { return t.from == state; });
  const size_t first = size_t(begin - transitions.begin());
  const size_t last = size_t(end - transitions.begin());
  return std::span<const Transition>(transitions).subspan(first, last - first);
}

uint32_t EntityLump::findEntity(std::string_view name) const {
  if (name.empty()) return kNone;
  for (uint32_t i = 0; i < entities.size(); ++i)
    if (entities[i].name == name) return i;
  return kNone;
}

uint32_t EntityLump::findStateMachine(std::string_view name) const {
  for (uint32_t i = 0; i < stateMachines.size(); ++i)
    if (stateMachines[i].name == name) return i;
  return kNone;
}

const Message* EntityLump::findMessage(int32_t id) const {
  for (const Message& m : messages)
    if (m.id == id) return &m;
  return nullptr;
}

const Message* EntityLump::findMessage(std::string_view name) const {
  for (const Message& m : messages)
    if (m.name == name) return &m;
  return nullptr;
}

std::pair<uint32_t, uint32_t> EntityLump::findClass(std::string_view className) const {
  for (uint32_t p = 0; p < plugins.size(); ++p) {
    for (uint32_t c = 0; c < plugins[p].classes.size(); ++c) {
      if (plugins[p].classes[c].className == className) return {p, c};
    }
  }
  return {kNone, kNone};
}

}  // namespace gbsp::entity
