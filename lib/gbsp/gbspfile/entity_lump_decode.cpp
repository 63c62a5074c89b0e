// Encoder and checked decoder of the binary entity lump, in the little-endian fields of the
// .gbsp codec (gbsp/gbspfile/byte_codec.h).
#include "gbsp/entity/entity_lump.h"

#include <cmath>

#include "gbsp/entity/condition.h"
#include "gbsp/gbspfile/byte_codec.h"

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

EntityDecodeStatus decodeEntityLump(std::span<const uint8_t> bytes, EntityLump& out) {
  out = EntityLump{};
  const auto bad = [](std::string message) { return EntityDecodeStatus{false, "entity lump: " + std::move(message)}; };
  if (bytes.size() < kEntityLumpHeaderSize) {
    return bad(std::to_string(bytes.size()) + " bytes, shorter than the " + std::to_string(kEntityLumpHeaderSize) +
               "-byte header");
  }
  ByteReader header(bytes);
  const uint32_t magic = header.u32();
  const uint32_t version = header.u32();
  if (magic != kEntityLumpMagic) return bad("bad magic (not \"GENT\")");
  if (version != kEntityLumpVersion) return bad("version " + std::to_string(version) + " (this reader knows 1)");
  // Plain variables, not a structured binding: lambdas below capture them.
  const uint32_t stringCount = header.u32(), stringBytes = header.u32(), messageCount = header.u32(),
                 pluginCount = header.u32(), classCount = header.u32(), machineCount = header.u32(),
                 stateCount = header.u32(), transitionCount = header.u32(), handlerCount = header.u32(),
                 codeCount = header.u32(), nameCount = header.u32(), entityCount = header.u32(),
                 keyValueCount = header.u32(), reserved = header.u32();
  if (reserved != 0) return bad("reserved header field is not zero");

  // Section layout, in 64-bit arithmetic so no count can overflow it.
  uint64_t offset = kEntityLumpHeaderSize;
  const uint64_t offsetsAt = offset;
  offset += (uint64_t{stringCount} + 1) * 4;
  const uint64_t stringsAt = offset;
  offset += (uint64_t{stringBytes} + 3) / 4 * 4;
  const auto section = [&](uint64_t count, uint64_t recordSize) {
    const uint64_t at = offset;
    offset += count * recordSize;
    return at;
  };
  const uint64_t messagesAt = section(messageCount, kMessageRecordSize);
  const uint64_t pluginsAt = section(pluginCount, kPluginRecordSize);
  const uint64_t classesAt = section(classCount, kClassRecordSize);
  const uint64_t machinesAt = section(machineCount, kStateMachineRecordSize);
  const uint64_t statesAt = section(stateCount, kStateRecordSize);
  const uint64_t transitionsAt = section(transitionCount, kTransitionRecordSize);
  const uint64_t handlersAt = section(handlerCount, kHandlerRecordSize);
  const uint64_t codeAt = section(codeCount, 4);
  const uint64_t namesAt = section(nameCount, 4);
  const uint64_t entitiesAt = section(entityCount, kEntityRecordSize);
  const uint64_t keyValuesAt = section(keyValueCount, kKeyValueRecordSize);
  if (offset != bytes.size()) {
    return bad("the counts describe " + std::to_string(offset) + " bytes but the lump has " +
               std::to_string(bytes.size()));
  }

  // Strings.
  std::vector<std::string> strings(stringCount);
  {
    ByteReader r(bytes, offsetsAt);
    uint32_t previous = r.u32();
    if (previous != 0) return bad("string 0 does not start at offset 0");
    for (uint32_t i = 0; i < stringCount; ++i) {
      const uint32_t end = r.u32();
      if (end < previous || end > stringBytes)
        return bad("string " + std::to_string(i) + ": bad end offset " + std::to_string(end));
      strings[i].assign(reinterpret_cast<const char*>(bytes.data() + stringsAt + previous), end - previous);
      previous = end;
    }
    if (previous != stringBytes) return bad("the string offsets do not end at the string bytes' size");
    for (uint64_t pad = stringsAt + stringBytes; pad < messagesAt; ++pad) {
      if (bytes[pad] != 0) return bad("string padding is not zero");
    }
  }
  std::string error;
  const auto str = [&](uint32_t index, const std::string& where) -> std::string {
    if (index >= stringCount) {
      if (error.empty())
        error = where + ": string index " + std::to_string(index) + " out of range (" + std::to_string(stringCount) +
                " strings)";
      return {};
    }
    return strings[index];
  };
  const auto range = [&](uint32_t first, uint32_t count, uint32_t total, const std::string& where) {
    if (uint64_t{first} + count > total) {
      if (error.empty())
        error = where + ": range [" + std::to_string(first) + ", +" + std::to_string(count) + ") exceeds " +
                std::to_string(total);
      return false;
    }
    return true;
  };
  const auto versionOk = [&](uint32_t v, const std::string& where) {
    if ((v < kMinVersion || v > kMaxVersion) && error.empty())
      error = where + ": version " + std::to_string(v) + " out of range";
  };

  {
    ByteReader r(bytes, messagesAt);
    for (uint32_t i = 0; i < messageCount; ++i) {
      Message m;
      m.name = str(r.u32(), "message " + std::to_string(i));
      m.id = r.i32();
      if (m.id < 0 && error.empty()) error = "message " + std::to_string(i) + ": negative id";
      if (!out.messages.empty() && out.messages.back().id >= m.id && error.empty()) {
        error = "message " + std::to_string(i) + ": ids are not strictly ascending";
      }
      out.messages.push_back(std::move(m));
    }
  }
  {
    ByteReader r(bytes, pluginsAt);
    for (uint32_t i = 0; i < pluginCount; ++i) {
      const std::string where = "plugin " + std::to_string(i);
      PluginDescriptor p;
      p.title = str(r.u32(), where);
      p.description = str(r.u32(), where);
      p.copyright = str(r.u32(), where);
      p.package = str(r.u32(), where);
      p.library = str(r.u32(), where);
      p.version = r.u32();
      versionOk(p.version, where);
      const uint32_t first = r.u32();
      const uint32_t count = r.u32();
      if (range(first, count, classCount, where + " classes")) {
        ByteReader c(bytes, classesAt + uint64_t{first} * kClassRecordSize);
        for (uint32_t k = 0; k < count; ++k) {
          const std::string cwhere = "class " + std::to_string(first + k);
          ClassDescriptor d;
          d.className = str(c.u32(), cwhere);
          d.superClass = c.u32();
          d.title = str(c.u32(), cwhere);
          d.description = str(c.u32(), cwhere);
          d.version = c.u32();
          if (!superClassName(d.superClass) && error.empty())
            error = cwhere + ": unknown super class " + std::to_string(d.superClass);
          versionOk(d.version, cwhere);
          p.classes.push_back(std::move(d));
        }
      }
      out.plugins.push_back(std::move(p));
    }
  }
  {
    ByteReader r(bytes, machinesAt);
    for (uint32_t i = 0; i < machineCount && error.empty(); ++i) {
      const std::string where = "state machine " + std::to_string(i);
      StateMachine m;
      m.name = str(r.u32(), where);
      const uint32_t firstState = r.u32();
      const uint32_t count = r.u32();
      m.initial = r.u32();
      m.global = r.u32();
      const uint32_t firstName = r.u32();
      const uint32_t conditionCount = r.u32();
      const uint32_t actionCount = r.u32();
      if (r.u32() != 0) return bad(where + ": reserved field is not zero");
      if (count == 0) return bad(where + ": no states");
      if (!range(firstState, count, stateCount, where + " states") ||
          !range(firstName, conditionCount + actionCount, nameCount, where + " names") ||
          uint64_t{conditionCount} + actionCount > nameCount) {
        return bad(error.empty() ? where + ": bad name counts" : error);
      }
      if (m.initial >= count) return bad(where + ": initial state " + std::to_string(m.initial) + " out of range");
      if (m.global != kNone && m.global != count - 1) return bad(where + ": the global state is not the last state");
      if (m.global == m.initial) return bad(where + ": the initial state is the global state");
      ByteReader n(bytes, namesAt + uint64_t{firstName} * 4);
      for (uint32_t k = 0; k < conditionCount; ++k) m.conditions.push_back(str(n.u32(), where + " condition names"));
      for (uint32_t k = 0; k < actionCount; ++k) m.actions.push_back(str(n.u32(), where + " action names"));
      const auto stateIndexOk = [&](uint32_t s, bool allowNone) {
        return (allowNone && s == kNone) || (s < count && s != m.global);
      };
      ByteReader sr(bytes, statesAt + uint64_t{firstState} * kStateRecordSize);
      for (uint32_t s = 0; s < count && error.empty(); ++s) {
        const std::string swhere = where + " state " + std::to_string(s);
        State state;
        state.name = str(sr.u32(), swhere);
        state.enter = sr.u32();
        state.execute = sr.u32();
        state.exit = sr.u32();
        state.flags = sr.u32();
        for (uint32_t a : {state.enter, state.execute, state.exit}) {
          if (a != kNone && a >= actionCount) return bad(swhere + ": action " + std::to_string(a) + " out of range");
        }
        if (state.flags & ~(kStateFinal | kStateGlobal)) return bad(swhere + ": unknown flags");
        if (((state.flags & kStateGlobal) != 0) != (s == m.global)) return bad(swhere + ": global flag mismatch");
        if ((state.flags & kStateGlobal) && (state.flags & kStateFinal))
          return bad(swhere + ": the global state is marked final");
        const uint32_t firstRow = sr.u32();
        const uint32_t rowCount = sr.u32();
        const uint32_t firstHandler = sr.u32();
        const uint32_t handlerCountOfState = sr.u32();
        if (!range(firstRow, rowCount, transitionCount, swhere + " rows") ||
            !range(firstHandler, handlerCountOfState, handlerCount, swhere + " handlers")) {
          return bad(error);
        }
        if (rowCount != 0 && s == m.global) return bad(swhere + ": the global state has transition rows");
        ByteReader tr(bytes, transitionsAt + uint64_t{firstRow} * kTransitionRecordSize);
        for (uint32_t t = 0; t < rowCount; ++t) {
          const std::string twhere = swhere + " row " + std::to_string(t);
          Transition row;
          row.from = s;
          row.to = tr.u32();
          const uint32_t firstCode = tr.u32();
          const uint32_t length = tr.u32();
          if (!stateIndexOk(row.to, false))
            return bad(twhere + ": target state " + std::to_string(row.to) + " out of range");
          if (!range(firstCode, length, codeCount, twhere + " code")) return bad(error);
          ByteReader cr(bytes, codeAt + uint64_t{firstCode} * 4);
          for (uint32_t w = 0; w < length && w <= kMaxConditionLength; ++w) row.code.push_back(cr.u32());
          const std::string codeError = checkConditionCode(row.code, conditionCount);
          if (!codeError.empty()) return bad(twhere + ": " + codeError);
          m.transitions.push_back(std::move(row));
        }
        ByteReader hr(bytes, handlersAt + uint64_t{firstHandler} * kHandlerRecordSize);
        for (uint32_t h = 0; h < handlerCountOfState; ++h) {
          const std::string hwhere = swhere + " handler " + std::to_string(h);
          Handler handler;
          handler.messageId = hr.i32();
          handler.action = hr.u32();
          handler.next = hr.u32();
          if (!out.findMessage(handler.messageId))
            return bad(hwhere + ": undeclared message id " + std::to_string(handler.messageId));
          if (!state.handlers.empty() && state.handlers.back().messageId >= handler.messageId) {
            return bad(hwhere + ": message ids are not strictly ascending");
          }
          if (handler.action != kNone && handler.action >= actionCount) return bad(hwhere + ": action out of range");
          if (!stateIndexOk(handler.next, true)) return bad(hwhere + ": target state out of range");
          state.handlers.push_back(handler);
        }
        m.states.push_back(std::move(state));
      }
      out.stateMachines.push_back(std::move(m));
    }
  }
  if (!error.empty()) return bad(error);
  {
    ByteReader r(bytes, entitiesAt);
    for (uint32_t i = 0; i < entityCount; ++i) {
      const std::string where = "entity " + std::to_string(i);
      Entity e;
      e.classname = str(r.u32(), where);
      e.name = str(r.u32(), where);
      for (double& d : e.origin) d = r.f64();
      for (double& d : e.angles) d = r.f64();
      for (double d : e.origin)
        if (!std::isfinite(d) && error.empty()) error = where + ": origin is not finite";
      for (double d : e.angles)
        if (!std::isfinite(d) && error.empty()) error = where + ": angles are not finite";
      const uint32_t firstKey = r.u32();
      const uint32_t keyCount = r.u32();
      e.stateMachine = r.u32();
      if (r.u32() != 0 && error.empty()) error = where + ": reserved field is not zero";
      if (e.stateMachine != kNone && e.stateMachine >= machineCount && error.empty()) {
        error = where + ": state machine " + std::to_string(e.stateMachine) + " out of range";
      }
      if (range(firstKey, keyCount, keyValueCount, where + " keys")) {
        ByteReader k(bytes, keyValuesAt + uint64_t{firstKey} * kKeyValueRecordSize);
        for (uint32_t j = 0; j < keyCount; ++j) {
          std::string key = str(k.u32(), where + " key");
          std::string value = str(k.u32(), where + " value");
          e.keys.emplace_back(std::move(key), std::move(value));
        }
      }
      out.entities.push_back(std::move(e));
      if (!error.empty()) break;
    }
  }
  if (!error.empty()) return bad(error);
  return {};
}

}  // namespace gbsp::entity
