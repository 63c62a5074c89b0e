// The entity lump's checked decoder (gbsp/gbspfile/entity_lump.h), in the little-endian fields
// of the .gbsp codec (gbsp/gbspfile/byte_codec.h). It runs in steps, one per section of the
// lump: the header and the section layout, the strings, the messages, the plugins and their
// classes, the state machines (each state, its transition rows and its message handlers), the
// entities and their key/values.
//
// Two kinds of failure: a fatal one ends the decoding at once; a deferred one (a string index
// or a range out of bounds met while a section is read) is kept, the first one only, and
// reported after the section. A fatal failure wins over a deferred one.
#include <cmath>

#include "gbsp/entity/condition.h"
#include "gbsp/gbspfile/byte_codec.h"
#include "gbsp/gbspfile/entity_lump.h"

namespace gbsp::entity {

namespace {

// The header's counts, and where each section starts (64-bit: no count can overflow it).
struct EntityLumpLayout {
  uint32_t stringCount = 0, stringBytes = 0, messageCount = 0, pluginCount = 0, classCount = 0, machineCount = 0,
           stateCount = 0, transitionCount = 0, handlerCount = 0, codeCount = 0, nameCount = 0, entityCount = 0,
           keyValueCount = 0;
  uint64_t offsetsAt = 0, stringsAt = 0, messagesAt = 0, pluginsAt = 0, classesAt = 0, machinesAt = 0, statesAt = 0,
           transitionsAt = 0, handlersAt = 0, codeAt = 0, namesAt = 0, entitiesAt = 0, keyValuesAt = 0, end = 0;
};

class EntityLumpDecoder {
 public:
  EntityLumpDecoder(std::span<const uint8_t> bytes, EntityLump& out) : bytes_(bytes), out_(out) {}

  DecodeStatus run() {
    if (readLayout() && readStrings()) {
      readMessages();
      readPlugins();
      if (readStateMachines() && error_.empty()) readEntities();
    }
    if (!fatal_.empty()) return decodeFailure("entity lump: " + fatal_);
    if (!error_.empty()) return decodeFailure("entity lump: " + error_);
    return {};
  }

 private:
  bool fail(std::string message) {
    fatal_ = std::move(message);
    return false;
  }
  // A deferred failure: the first one is kept.
  void defer(std::string message) {
    if (error_.empty()) error_ = std::move(message);
  }
  std::string str(uint32_t index, const std::string& where) {
    if (index < strings_.size()) return strings_[index];
    defer(where + ": string index " + std::to_string(index) + " out of range (" + std::to_string(strings_.size()) +
          " strings)");
    return {};
  }
  bool range(uint32_t first, uint32_t count, uint32_t total, const std::string& where) {
    if (uint64_t{first} + count <= total) return true;
    defer(where + ": range [" + std::to_string(first) + ", +" + std::to_string(count) + ") exceeds " +
          std::to_string(total));
    return false;
  }
  void checkVersion(uint32_t v, const std::string& where) {
    if (v < kMinVersion || v > kMaxVersion) defer(where + ": version " + std::to_string(v) + " out of range");
  }

  bool readLayout();
  bool readStrings();
  void readMessages();
  void readPlugins();
  ClassDescriptor readClass(ByteReader& c, uint32_t index);
  bool readStateMachines();
  bool readStateMachine(ByteReader& r, const std::string& where, StateMachine& m);
  bool readState(ByteReader& sr, const StateMachine& m, uint32_t s, uint32_t count, const std::string& swhere,
                 State& state, std::vector<Transition>& rows);
  bool readHandlers(uint32_t firstHandler, uint32_t count, const StateMachine& m, uint32_t states,
                    const std::string& swhere, State& state);
  void readEntities();

  std::span<const uint8_t> bytes_;
  EntityLump& out_;
  EntityLumpLayout at_;
  std::vector<std::string> strings_;
  std::string fatal_, error_;
};

bool EntityLumpDecoder::readLayout() {
  if (bytes_.size() < kEntityLumpHeaderSize) {
    return fail(std::to_string(bytes_.size()) + " bytes, shorter than the " + std::to_string(kEntityLumpHeaderSize) +
                "-byte header");
  }
  ByteReader header(bytes_);
  const uint32_t magic = header.u32();
  const uint32_t version = header.u32();
  if (magic != kEntityLumpMagic) return fail("bad magic (not \"GENT\")");
  if (version != kEntityLumpVersion) return fail("version " + std::to_string(version) + " (this reader knows 1)");
  EntityLumpLayout& a = at_;
  for (uint32_t* count :
       {&a.stringCount, &a.stringBytes, &a.messageCount, &a.pluginCount, &a.classCount, &a.machineCount, &a.stateCount,
        &a.transitionCount, &a.handlerCount, &a.codeCount, &a.nameCount, &a.entityCount, &a.keyValueCount}) {
    *count = header.u32();
  }
  if (header.u32() != 0) return fail("reserved header field is not zero");

  uint64_t offset = kEntityLumpHeaderSize;
  a.offsetsAt = offset;
  offset += (uint64_t{a.stringCount} + 1) * 4;
  a.stringsAt = offset;
  offset += (uint64_t{a.stringBytes} + 3) / 4 * 4;
  const auto section = [&](uint64_t count, uint64_t recordSize) {
    const uint64_t start = offset;
    offset += count * recordSize;
    return start;
  };
  a.messagesAt = section(a.messageCount, kMessageRecordSize);
  a.pluginsAt = section(a.pluginCount, kPluginRecordSize);
  a.classesAt = section(a.classCount, kClassRecordSize);
  a.machinesAt = section(a.machineCount, kStateMachineRecordSize);
  a.statesAt = section(a.stateCount, kStateRecordSize);
  a.transitionsAt = section(a.transitionCount, kTransitionRecordSize);
  a.handlersAt = section(a.handlerCount, kHandlerRecordSize);
  a.codeAt = section(a.codeCount, 4);
  a.namesAt = section(a.nameCount, 4);
  a.entitiesAt = section(a.entityCount, kEntityRecordSize);
  a.keyValuesAt = section(a.keyValueCount, kKeyValueRecordSize);
  a.end = offset;
  if (offset != bytes_.size()) {
    return fail("the counts describe " + std::to_string(offset) + " bytes but the lump has " +
                std::to_string(bytes_.size()));
  }
  return true;
}

bool EntityLumpDecoder::readStrings() {
  strings_.resize(at_.stringCount);
  ByteReader r(bytes_, at_.offsetsAt);
  uint32_t previous = r.u32();
  if (previous != 0) return fail("string 0 does not start at offset 0");
  for (uint32_t i = 0; i < at_.stringCount; ++i) {
    const uint32_t end = r.u32();
    if (end < previous || end > at_.stringBytes) {
      return fail("string " + std::to_string(i) + ": bad end offset " + std::to_string(end));
    }
    strings_[i].assign(reinterpret_cast<const char*>(bytes_.data() + at_.stringsAt + previous), end - previous);
    previous = end;
  }
  if (previous != at_.stringBytes) return fail("the string offsets do not end at the string bytes' size");
  for (uint64_t pad = at_.stringsAt + at_.stringBytes; pad < at_.messagesAt; ++pad) {
    if (bytes_[pad] != 0) return fail("string padding is not zero");
  }
  return true;
}

void EntityLumpDecoder::readMessages() {
  ByteReader r(bytes_, at_.messagesAt);
  for (uint32_t i = 0; i < at_.messageCount; ++i) {
    Message m;
    m.name = str(r.u32(), "message " + std::to_string(i));
    m.id = r.i32();
    if (m.id < 0) defer("message " + std::to_string(i) + ": negative id");
    if (!out_.messages.empty() && out_.messages.back().id >= m.id) {
      defer("message " + std::to_string(i) + ": ids are not strictly ascending");
    }
    out_.messages.push_back(std::move(m));
  }
}

ClassDescriptor EntityLumpDecoder::readClass(ByteReader& c, uint32_t index) {
  const std::string where = "class " + std::to_string(index);
  ClassDescriptor d;
  d.className = str(c.u32(), where);
  d.superClass = c.u32();
  d.title = str(c.u32(), where);
  d.description = str(c.u32(), where);
  d.version = c.u32();
  if (!superClassName(d.superClass)) defer(where + ": unknown super class " + std::to_string(d.superClass));
  checkVersion(d.version, where);
  return d;
}

void EntityLumpDecoder::readPlugins() {
  ByteReader r(bytes_, at_.pluginsAt);
  for (uint32_t i = 0; i < at_.pluginCount; ++i) {
    const std::string where = "plugin " + std::to_string(i);
    PluginDescriptor p;
    p.title = str(r.u32(), where);
    p.description = str(r.u32(), where);
    p.copyright = str(r.u32(), where);
    p.package = str(r.u32(), where);
    p.library = str(r.u32(), where);
    p.version = r.u32();
    checkVersion(p.version, where);
    const uint32_t first = r.u32();
    const uint32_t count = r.u32();
    if (range(first, count, at_.classCount, where + " classes")) {
      ByteReader c(bytes_, at_.classesAt + uint64_t{first} * kClassRecordSize);
      for (uint32_t k = 0; k < count; ++k) p.classes.push_back(readClass(c, first + k));
    }
    out_.plugins.push_back(std::move(p));
  }
}

bool EntityLumpDecoder::readStateMachines() {
  ByteReader r(bytes_, at_.machinesAt);
  for (uint32_t i = 0; i < at_.machineCount && error_.empty(); ++i) {
    StateMachine m;
    if (!readStateMachine(r, "state machine " + std::to_string(i), m)) return false;
    out_.stateMachines.push_back(std::move(m));
  }
  return true;
}

// One state machine record, its bound names and its states.
bool EntityLumpDecoder::readStateMachine(ByteReader& r, const std::string& where, StateMachine& m) {
  m.name = str(r.u32(), where);
  const uint32_t firstState = r.u32();
  const uint32_t count = r.u32();
  m.initial = r.u32();
  m.global = r.u32();
  const uint32_t firstName = r.u32();
  const uint32_t conditionCount = r.u32();
  const uint32_t actionCount = r.u32();
  if (r.u32() != 0) return fail(where + ": reserved field is not zero");
  if (count == 0) return fail(where + ": no states");
  if (!range(firstState, count, at_.stateCount, where + " states") ||
      !range(firstName, conditionCount + actionCount, at_.nameCount, where + " names") ||
      uint64_t{conditionCount} + actionCount > at_.nameCount) {
    return fail(error_.empty() ? where + ": bad name counts" : error_);
  }
  if (m.initial >= count) return fail(where + ": initial state " + std::to_string(m.initial) + " out of range");
  if (m.global != kNone && m.global != count - 1) return fail(where + ": the global state is not the last state");
  if (m.global == m.initial) return fail(where + ": the initial state is the global state");
  ByteReader n(bytes_, at_.namesAt + uint64_t{firstName} * 4);
  for (uint32_t k = 0; k < conditionCount; ++k) m.conditions.push_back(str(n.u32(), where + " condition names"));
  for (uint32_t k = 0; k < actionCount; ++k) m.actions.push_back(str(n.u32(), where + " action names"));
  ByteReader sr(bytes_, at_.statesAt + uint64_t{firstState} * kStateRecordSize);
  for (uint32_t s = 0; s < count && error_.empty(); ++s) {
    State state;
    if (!readState(sr, m, s, count, where + " state " + std::to_string(s), state, m.transitions)) return false;
    m.states.push_back(std::move(state));
  }
  return true;
}

// State `s` of `count` of machine `m` (its names read): the record, its rows (appended to
// `rows`) and its handlers.
bool EntityLumpDecoder::readState(ByteReader& sr, const StateMachine& m, uint32_t s, uint32_t count,
                                  const std::string& swhere, State& state, std::vector<Transition>& rows) {
  const uint32_t actionCount = static_cast<uint32_t>(m.actions.size());
  state.name = str(sr.u32(), swhere);
  state.enter = sr.u32();
  state.execute = sr.u32();
  state.exit = sr.u32();
  state.flags = sr.u32();
  for (uint32_t a : {state.enter, state.execute, state.exit}) {
    if (a != kNone && a >= actionCount) return fail(swhere + ": action " + std::to_string(a) + " out of range");
  }
  if (state.flags & ~(kStateFinal | kStateGlobal)) return fail(swhere + ": unknown flags");
  if (((state.flags & kStateGlobal) != 0) != (s == m.global)) return fail(swhere + ": global flag mismatch");
  if ((state.flags & kStateGlobal) && (state.flags & kStateFinal)) {
    return fail(swhere + ": the global state is marked final");
  }
  const uint32_t firstRow = sr.u32();
  const uint32_t rowCount = sr.u32();
  const uint32_t firstHandler = sr.u32();
  const uint32_t handlerCountOfState = sr.u32();
  if (!range(firstRow, rowCount, at_.transitionCount, swhere + " rows") ||
      !range(firstHandler, handlerCountOfState, at_.handlerCount, swhere + " handlers")) {
    return fail(error_);
  }
  if (rowCount != 0 && s == m.global) return fail(swhere + ": the global state has transition rows");
  ByteReader tr(bytes_, at_.transitionsAt + uint64_t{firstRow} * kTransitionRecordSize);
  for (uint32_t t = 0; t < rowCount; ++t) {
    const std::string twhere = swhere + " row " + std::to_string(t);
    Transition row;
    row.from = s;
    row.to = tr.u32();
    const uint32_t firstCode = tr.u32();
    const uint32_t length = tr.u32();
    if (row.to >= count || row.to == m.global) {
      return fail(twhere + ": target state " + std::to_string(row.to) + " out of range");
    }
    if (!range(firstCode, length, at_.codeCount, twhere + " code")) return fail(error_);
    ByteReader cr(bytes_, at_.codeAt + uint64_t{firstCode} * 4);
    for (uint32_t w = 0; w < length && w <= kMaxConditionLength; ++w) row.code.push_back(cr.u32());
    const std::string codeError = checkConditionCode(row.code, static_cast<uint32_t>(m.conditions.size()));
    if (!codeError.empty()) return fail(twhere + ": " + codeError);
    rows.push_back(std::move(row));
  }
  return readHandlers(firstHandler, handlerCountOfState, m, count, swhere, state);
}

bool EntityLumpDecoder::readHandlers(uint32_t firstHandler, uint32_t count, const StateMachine& m, uint32_t states,
                                     const std::string& swhere, State& state) {
  ByteReader hr(bytes_, at_.handlersAt + uint64_t{firstHandler} * kHandlerRecordSize);
  for (uint32_t h = 0; h < count; ++h) {
    const std::string hwhere = swhere + " handler " + std::to_string(h);
    Handler handler;
    handler.messageId = hr.i32();
    handler.action = hr.u32();
    handler.next = hr.u32();
    if (!out_.findMessage(handler.messageId)) {
      return fail(hwhere + ": undeclared message id " + std::to_string(handler.messageId));
    }
    if (!state.handlers.empty() && state.handlers.back().messageId >= handler.messageId) {
      return fail(hwhere + ": message ids are not strictly ascending");
    }
    if (handler.action != kNone && handler.action >= m.actions.size()) return fail(hwhere + ": action out of range");
    if (handler.next != kNone && (handler.next >= states || handler.next == m.global)) {
      return fail(hwhere + ": target state out of range");
    }
    state.handlers.push_back(handler);
  }
  return true;
}

void EntityLumpDecoder::readEntities() {
  ByteReader r(bytes_, at_.entitiesAt);
  for (uint32_t i = 0; i < at_.entityCount; ++i) {
    const std::string where = "entity " + std::to_string(i);
    Entity e;
    e.classname = str(r.u32(), where);
    e.name = str(r.u32(), where);
    for (double& d : e.origin) d = r.f64();
    for (double& d : e.angles) d = r.f64();
    for (double d : e.origin) {
      if (!std::isfinite(d)) defer(where + ": origin is not finite");
    }
    for (double d : e.angles) {
      if (!std::isfinite(d)) defer(where + ": angles are not finite");
    }
    const uint32_t firstKey = r.u32();
    const uint32_t keyCount = r.u32();
    e.stateMachine = r.u32();
    if (r.u32() != 0) defer(where + ": reserved field is not zero");
    if (e.stateMachine != kNone && e.stateMachine >= at_.machineCount) {
      defer(where + ": state machine " + std::to_string(e.stateMachine) + " out of range");
    }
    if (range(firstKey, keyCount, at_.keyValueCount, where + " keys")) {
      ByteReader k(bytes_, at_.keyValuesAt + uint64_t{firstKey} * kKeyValueRecordSize);
      for (uint32_t j = 0; j < keyCount; ++j) {
        std::string key = str(k.u32(), where + " key");
        std::string value = str(k.u32(), where + " value");
        e.keys.emplace_back(std::move(key), std::move(value));
      }
    }
    out_.entities.push_back(std::move(e));
    if (!error_.empty()) break;
  }
}

}  // namespace

DecodeStatus decodeEntityLump(std::span<const uint8_t> bytes, EntityLump& out) {
  out = EntityLump{};
  return EntityLumpDecoder(bytes, out).run();
}

}  // namespace gbsp::entity
