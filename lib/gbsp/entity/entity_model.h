// The compiled entity lump as the library holds it in memory: entities with their key/values,
// finite-state machines as index tables (states, transition rows, message handlers, postfix
// condition code over condition ids) and the plugin and class descriptors a map names.
//
// The same structure is produced by the manifest compiler (manifest.h), written and read by the
// lump codec (gbsp/gbspfile/entity_lump.h) and printed as the canonical manifest (canonical.h). Every table is
// in its canonical order (see canonicalizeStateMachine), so equal content gives equal bytes.
//
// The state machine model follows the FSM article of the seed document: each state has enter,
// execute and exit actions; an optional global state runs on every update; a state transition
// table lists (current state, condition, next state) rows; states and the global state handle
// messages identified by integers.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace gbsp::entity {

// The sentinel for "no index" (no action, no global state, no name, no state machine).
inline constexpr uint32_t kNone = 0xFFFFFFFFu;

// The manifest format version this library reads and writes.
inline constexpr uint32_t kManifestVersion = 1;
// The global state's name when the manifest gives none.
inline constexpr const char* kDefaultGlobalStateName = "Global";
// Plugin and class versions are integers in [kMinVersion, kMaxVersion].
inline constexpr int64_t kMinVersion = 1;
inline constexpr int64_t kMaxVersion = 65535;
// Message ids are integers in [0, kMaxMessageId].
inline constexpr int64_t kMaxMessageId = 0x7FFFFFFF;

// Super class ids of plugin classes (the seed's ID_ENTITY, ID_EDITOR, ID_UTILITY, ...).
enum class SuperClass : uint32_t {
  Entity = 1,
  Editor = 2,
  Utility = 3,
  Renderer = 4,
  Sound = 5,
  Input = 6,
  Provider = 7,
};
inline constexpr uint32_t kSuperClassCount = 7;

// "ENTITY", "EDITOR", ... or nullptr for an id outside the table.
const char* superClassName(uint32_t id);
// The id of a super class name, or kNone.
uint32_t superClassFromName(std::string_view name);

// Condition code: postfix instructions, one 32-bit word each: the low 8 bits are the opcode,
// the high 24 bits the operand (a condition id for Op::Condition, zero otherwise).
enum class Op : uint8_t {
  Condition = 1,  // push the value of condition `operand`
  Not = 2,        // pop a, push !a
  And = 3,        // pop b, pop a, push a && b
  Or = 4,         // pop b, pop a, push a || b
  True = 5,       // push true (the condition "true": an unconditional row)
};
inline constexpr uint32_t kMaxConditionOperand = 0x00FFFFFFu;
inline constexpr uint32_t instruction(Op op, uint32_t operand = 0) {
  return (operand << 8) | static_cast<uint32_t>(op);
}
inline Op opcodeOf(uint32_t word) { return static_cast<Op>(word & 0xFFu); }
inline uint32_t operandOf(uint32_t word) { return word >> 8; }

enum StateFlags : uint32_t {
  kStateFinal = 1u << 0,   // the state may have no way out (no warning)
  kStateGlobal = 1u << 1,  // the machine's global state (runs on every update)
};

// A state handles message `messageId` by running `action` (kNone: none) and then, when `next`
// is not kNone, changing to state `next`.
struct Handler {
  int32_t messageId = 0;
  uint32_t action = kNone;
  uint32_t next = kNone;
  friend bool operator==(const Handler&, const Handler&) = default;
};

struct State {
  std::string name;
  uint32_t enter = kNone;  // index into StateMachine::actions, or kNone
  uint32_t execute = kNone;
  uint32_t exit = kNone;
  uint32_t flags = 0;             // StateFlags
  std::vector<Handler> handlers;  // sorted by messageId
  friend bool operator==(const State&, const State&) = default;
};

// One row of the state transition table. Rows are grouped by `from` (ascending); within a
// state they keep the manifest's order, which is the order they are tried in.
struct Transition {
  uint32_t from = 0;
  uint32_t to = 0;
  std::vector<uint32_t> code;  // postfix condition code
  friend bool operator==(const Transition&, const Transition&) = default;
};

struct StateMachine {
  std::string name;
  std::vector<std::string> conditions;  // names the game binds, in first-use order
  std::vector<std::string> actions;     // names the game binds, in first-use order
  std::vector<State> states;            // the global state, when present, is the last one
  uint32_t initial = 0;
  uint32_t global = kNone;
  std::vector<Transition> transitions;

  uint32_t findState(std::string_view stateName) const;
  // The rows of state `state` (a contiguous range of `transitions`).
  std::span<const Transition> rowsOf(uint32_t state) const;
  friend bool operator==(const StateMachine&, const StateMachine&) = default;
};

struct Message {
  std::string name;
  int32_t id = 0;
  friend bool operator==(const Message&, const Message&) = default;
};

// The seed's PluginClassInfo without the factory: what a map records about a class.
struct ClassDescriptor {
  std::string className;  // the class's unique id
  uint32_t superClass = static_cast<uint32_t>(SuperClass::Entity);
  std::string title;
  std::string description;
  uint32_t version = 1;
  friend bool operator==(const ClassDescriptor&, const ClassDescriptor&) = default;
};

// The seed's PluginInfo: `library` names the shared library (without "lib" and ".so") a game
// loads the plugin from; empty when the map only declares the classes.
struct PluginDescriptor {
  std::string title;
  std::string description;
  std::string copyright;
  uint32_t version = 1;
  std::string package;
  std::string library;
  std::vector<ClassDescriptor> classes;
  friend bool operator==(const PluginDescriptor&, const PluginDescriptor&) = default;
};

struct Entity {
  std::string classname;
  std::string name;  // unique among the map's entities when not empty
  std::array<double, 3> origin{0.0, 0.0, 0.0};
  std::array<double, 3> angles{0.0, 0.0, 0.0};            // pitch, yaw, roll in degrees
  std::vector<std::pair<std::string, std::string>> keys;  // free key/values in input order
  uint32_t stateMachine = kNone;                          // index into EntityLump::stateMachines
  friend bool operator==(const Entity&, const Entity&) = default;
};

struct EntityLump {
  std::vector<Message> messages;  // sorted by id
  std::vector<PluginDescriptor> plugins;
  std::vector<StateMachine> stateMachines;
  std::vector<Entity> entities;

  bool empty() const { return messages.empty() && plugins.empty() && stateMachines.empty() && entities.empty(); }
  uint32_t findEntity(std::string_view name) const;        // by Entity::name, or kNone
  uint32_t findStateMachine(std::string_view name) const;  // or kNone
  const Message* findMessage(int32_t id) const;
  const Message* findMessage(std::string_view name) const;
  // The plugin and class that provide `className`, or {kNone, kNone}.
  std::pair<uint32_t, uint32_t> findClass(std::string_view className) const;
  friend bool operator==(const EntityLump&, const EntityLump&) = default;
};

}  // namespace gbsp::entity
