// The entity lump's encoder (gbsp/gbspfile/entity_lump.h), in the little-endian fields of the
// .gbsp codec (gbsp/gbspfile/byte_codec.h).
#include "gbsp/gbspfile/byte_codec.h"
#include "gbsp/gbspfile/entity_lump.h"

namespace gbsp::entity {

std::vector<uint8_t> encodeEntityLump(const EntityLump& lump) {
  StringTable strings;
  ByteWriter messages, plugins, classes, machines, states, transitions, handlers, code, names, entities, keyValues;
  uint32_t classCount = 0, stateCount = 0, transitionCount = 0, handlerCount = 0, codeCount = 0, nameCount = 0,
           keyValueCount = 0;

  for (const Message& m : lump.messages) {
    messages.u32(strings.intern(m.name));
    messages.i32(m.id);
  }
  for (const PluginDescriptor& p : lump.plugins) {
    plugins.u32(strings.intern(p.title));
    plugins.u32(strings.intern(p.description));
    plugins.u32(strings.intern(p.copyright));
    plugins.u32(strings.intern(p.package));
    plugins.u32(strings.intern(p.library));
    plugins.u32(p.version);
    plugins.u32(classCount);
    plugins.u32(static_cast<uint32_t>(p.classes.size()));
    for (const ClassDescriptor& c : p.classes) {
      classes.u32(strings.intern(c.className));
      classes.u32(c.superClass);
      classes.u32(strings.intern(c.title));
      classes.u32(strings.intern(c.description));
      classes.u32(c.version);
      ++classCount;
    }
  }
  for (const StateMachine& m : lump.stateMachines) {
    machines.u32(strings.intern(m.name));
    machines.u32(stateCount);
    machines.u32(static_cast<uint32_t>(m.states.size()));
    machines.u32(m.initial);
    machines.u32(m.global);
    machines.u32(nameCount);
    machines.u32(static_cast<uint32_t>(m.conditions.size()));
    machines.u32(static_cast<uint32_t>(m.actions.size()));
    machines.u32(0);  // reserved
    for (uint32_t s = 0; s < m.states.size(); ++s) {
      const State& state = m.states[s];
      const std::span<const Transition> rows = m.rowsOf(s);
      states.u32(strings.intern(state.name));
      states.u32(state.enter);
      states.u32(state.execute);
      states.u32(state.exit);
      states.u32(state.flags);
      states.u32(transitionCount);
      states.u32(static_cast<uint32_t>(rows.size()));
      states.u32(handlerCount);
      states.u32(static_cast<uint32_t>(state.handlers.size()));
      for (const Transition& row : rows) {
        transitions.u32(row.to);
        transitions.u32(codeCount);
        transitions.u32(static_cast<uint32_t>(row.code.size()));
        for (uint32_t word : row.code) code.u32(word);
        codeCount += static_cast<uint32_t>(row.code.size());
        ++transitionCount;
      }
      for (const Handler& h : state.handlers) {
        handlers.i32(h.messageId);
        handlers.u32(h.action);
        handlers.u32(h.next);
        ++handlerCount;
      }
    }
    stateCount += static_cast<uint32_t>(m.states.size());
    for (const std::string& n : m.conditions) names.u32(strings.intern(n));
    for (const std::string& n : m.actions) names.u32(strings.intern(n));
    nameCount += static_cast<uint32_t>(m.conditions.size() + m.actions.size());
  }
  for (const Entity& e : lump.entities) {
    entities.u32(strings.intern(e.classname));
    entities.u32(strings.intern(e.name));
    for (double d : e.origin) entities.f64(d);
    for (double d : e.angles) entities.f64(d);
    entities.u32(keyValueCount);
    entities.u32(static_cast<uint32_t>(e.keys.size()));
    entities.u32(e.stateMachine);
    entities.u32(0);  // reserved
    for (const auto& [key, value] : e.keys) {
      keyValues.u32(strings.intern(key));
      keyValues.u32(strings.intern(value));
      ++keyValueCount;
    }
  }

  // The strings bare, one after another, behind a table of their start offsets.
  ByteWriter out;
  const uint32_t stringBytes = strings.byteSize(false);
  out.u32(kEntityLumpMagic);
  out.u32(kEntityLumpVersion);
  out.u32(static_cast<uint32_t>(strings.size()));
  out.u32(stringBytes);
  out.u32(static_cast<uint32_t>(lump.messages.size()));
  out.u32(static_cast<uint32_t>(lump.plugins.size()));
  out.u32(classCount);
  out.u32(static_cast<uint32_t>(lump.stateMachines.size()));
  out.u32(stateCount);
  out.u32(transitionCount);
  out.u32(handlerCount);
  out.u32(codeCount);
  out.u32(nameCount);
  out.u32(static_cast<uint32_t>(lump.entities.size()));
  out.u32(keyValueCount);
  out.u32(0);  // reserved
  for (uint32_t i = 0; i < strings.size(); ++i) out.u32(strings.offsetOf(i, false));
  out.u32(stringBytes);
  strings.write(out, false);
  out.zeros((4 - out.size() % 4) % 4);
  for (const ByteWriter* section : {&messages, &plugins, &classes, &machines, &states, &transitions, &handlers, &code,
                                    &names, &entities, &keyValues}) {
    out.bytes(section->buffer());
  }
  return out.take();
}

}  // namespace gbsp::entity
