// The entity manifest compiler: parse (JSON → lump, with a JSON path for every value), join the
// map's and the plugins' contributions, then validate cross-references once, then canonicalize.
#include "gbsp/entity/manifest.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "gbsp/entity/condition.h"
#include "gbsp/entity/plugin.h"
#include "gbsp/model/json_check.h"

namespace gbsp::entity {
namespace {

using Json = nlohmann::ordered_json;

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : ", ") + item;
  return out;
}

const char* typeName(const Json& value) {
  switch (value.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::boolean:
      return "a boolean";
    case Json::value_t::string:
      return "a string";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::object:
      return "an object";
    case Json::value_t::number_float:
      return "a number";
    default:
      return "an integer";
  }
}

// Input quoted in a message: in single quotes, at most kMaxQuotedBytes bytes (cut at a UTF-8
// character boundary, then "…"), so a 5 MB value is not echoed whole.
constexpr size_t kMaxQuotedBytes = 80;
constexpr size_t kMaxQuotedConditionBytes = 200;

std::string capped(std::string_view text, size_t limit) {
  if (text.size() <= limit) return std::string(text);
  size_t end = limit;
  while (end > 0 && (static_cast<unsigned char>(text[end]) & 0xC0) == 0x80) --end;  // not inside a character
  return std::string(text.substr(0, end)) + "\u2026";
}

std::string quote(std::string_view text) { return "'" + capped(text, kMaxQuotedBytes) + "'"; }

// 1-based line and column (in bytes) of byte `offset` of `text`.
std::pair<uint32_t, uint32_t> lineAndColumn(std::string_view text, size_t offset) {
  offset = std::min(offset, text.size());
  uint32_t line = 1;
  size_t lineStart = 0;
  for (size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      lineStart = i + 1;
    }
  }
  return {line, static_cast<uint32_t>(offset - lineStart + 1)};
}

// One object of JSON text, from a linear scan: where its '{' is and how many members it has.
// Objects are numbered in the order their '{' appear, which is the pre-order of the document.
struct ScannedObject {
  size_t offset = 0;
  size_t members = 0;
};

size_t skipSpace(std::string_view text, size_t i) {
  while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\n' || text[i] == '\r')) ++i;
  return i;
}

// The end (one past the closing quote) of the string starting at text[start] == '"'.
size_t stringEnd(std::string_view text, size_t start) {
  size_t i = start + 1;
  for (; i < text.size() && text[i] != '"'; ++i) {
    if (text[i] == '\\') ++i;
  }
  return std::min(i + 1, text.size());
}

// Every object of JSON text that nlohmann has parsed (so it is well formed), with its member
// count as written: a name given twice counts twice. No recursion.
std::vector<ScannedObject> scanObjects(std::string_view text) {
  std::vector<ScannedObject> objects;
  std::vector<size_t> open;  // the objects and arrays being read: object index, or npos for an array
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      const size_t end = stringEnd(text, i);
      const size_t after = skipSpace(text, end);
      if (after < text.size() && text[after] == ':' && !open.empty() && open.back() != std::string::npos) {
        ++objects[open.back()].members;
      }
      i = end - 1;
    } else if (c == '{') {
      open.push_back(objects.size());
      objects.push_back({i, 0});
    } else if (c == '[') {
      open.push_back(std::string::npos);
    } else if ((c == '}' || c == ']') && !open.empty()) {
      open.pop_back();
    }
  }
  return objects;
}

// The first object of `root` (in pre-order) with fewer members than the text gives it: where a
// member was given twice and nlohmann kept one. npos when there is none.
size_t firstShortObject(const Json& root, const std::vector<ScannedObject>& objects) {
  size_t next = 0;  // the pre-order number of the next object met
  std::vector<const Json*> pending{&root};
  while (!pending.empty()) {
    const Json* value = pending.back();
    pending.pop_back();
    if (value->is_object()) {
      const size_t index = next++;
      if (index < objects.size() && objects[index].members != value->size()) return index;
    }
    if (value->is_structured()) {
      // Children in reverse, so that the first child is visited first.
      std::vector<const Json*> children;
      for (const auto& child : *value) children.push_back(&child);
      for (auto it = children.rbegin(); it != children.rend(); ++it) pending.push_back(*it);
    }
  }
  return std::string::npos;
}

// A problem of JSON text at a 1-based line and column. A syntax error's message is nlohmann's
// and already says where ("parse error at line L, column C: ..."); `located` tells.
struct JsonProblem {
  uint32_t line = 1;
  uint32_t column = 1;
  std::string message;
  bool located = false;
};

// Builds the document nlohmann's own parser would (an object given a member twice keeps the
// member's first place and its last value), in time linear in the text: nlohmann's ordered
// object looks a new member up among those so far, so an object of N members would cost N²
// (an entity of 100,000 keys: seconds). Here each open object has a hash of its member names.
class LinearDomBuilder final : public nlohmann::json_sax<Json> {
 public:
  explicit LinearDomBuilder(Json& root) : root_(root) {}

  bool null() override { return put(Json(nullptr)); }
  bool boolean(bool value) override { return put(Json(value)); }
  bool number_integer(number_integer_t value) override { return put(Json(value)); }
  bool number_unsigned(number_unsigned_t value) override { return put(Json(value)); }
  bool number_float(number_float_t value, const string_t&) override { return put(Json(value)); }
  bool string(string_t& value) override { return put(Json(std::move(value))); }
  bool binary(binary_t& value) override { return put(Json::binary(std::move(value))); }
  bool start_object(std::size_t) override { return open(Json::object()); }
  bool key(string_t& name) override {
    Frame& frame = stack_.back();
    auto& members = static_cast<Json::object_t::Container&>(frame.value->get_ref<Json::object_t&>());
    const auto [at, added] = frame.names.try_emplace(name, members.size());
    if (added) members.emplace_back(std::move(name), Json());
    frame.slot = at->second;
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(Json::array()); }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& error) override {
    error_ = error.what();
    byte_ = 0;
    if (const auto* parse = dynamic_cast<const nlohmann::detail::parse_error*>(&error)) {
      byte_ = parse->byte;
      isParseError_ = true;
    }
    return false;
  }

  const std::string& error() const { return error_; }
  size_t byte() const { return byte_; }
  bool isParseError() const { return isParseError_; }

 private:
  struct Frame {
    Json* value;
    std::unordered_map<std::string, size_t> names;  // objects: member name -> its place
    size_t slot = 0;                                // objects: the member the next value is for
  };
  // Where the next value goes: the root, the end of the open array, the open object's member.
  Json* place() {
    if (stack_.empty()) return &root_;
    Frame& frame = stack_.back();
    if (frame.value->is_array()) {
      auto& items = frame.value->get_ref<Json::array_t&>();
      items.emplace_back();
      return &items.back();
    }
    auto& members = static_cast<Json::object_t::Container&>(frame.value->get_ref<Json::object_t&>());
    return &members[frame.slot].second;
  }
  bool put(Json value) {
    *place() = std::move(value);
    return true;
  }
  bool open(Json value) {
    Json* at = place();
    *at = std::move(value);
    stack_.push_back(Frame{at, {}, 0});
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  Json& root_;
  std::vector<Frame> stack_;
  std::string error_;
  size_t byte_ = 0;
  bool isParseError_ = false;
};

// Parses JSON text that has passed checkJsonText. A syntax error, or an object with the same
// member twice (nlohmann would keep the last silently), gives a problem with its line and
// column counted from 1 (nlohmann counts the column of an error at a line's end as 0).
std::optional<JsonProblem> parseJson(std::string_view text, Json& root) {
  LinearDomBuilder builder(root);
  bool parsed = false;
  try {
    parsed = Json::sax_parse(text.begin(), text.end(), &builder);
  } catch (const Json::exception& error) {
    return JsonProblem{1, 1, error.what(), true};
  }
  if (!parsed && !builder.isParseError()) return JsonProblem{1, 1, builder.error(), true};
  if (!parsed) {
    // error.byte counts the characters read; the offending one is the last of them.
    const size_t byte = builder.byte();
    const auto [line, column] = lineAndColumn(text, byte > 0 ? byte - 1 : 0);
    // nlohmann's message says "parse error at line L, column C: ..."; its tag "[json...] " is
    // dropped and its position replaced by ours.
    std::string what = builder.error();
    const size_t tag = what.find("] ");
    if (tag != std::string::npos) what = what.substr(tag + 2);
    const size_t at = what.find(" at line ");
    const size_t end = at == std::string::npos ? std::string::npos : what.find(':', at);
    const std::string position = " at line " + std::to_string(line) + ", column " + std::to_string(column);
    what = end == std::string::npos ? what + position : what.substr(0, at) + position + what.substr(end);
    return JsonProblem{line, column, what, true};
  }
  // A member given twice: nlohmann keeps one silently, so the parsed object is smaller than
  // the text's. (A scan and a walk of the document: linear, unlike a parser callback.)
  const std::vector<ScannedObject> objects = scanObjects(text);
  const size_t shortObject = firstShortObject(root, objects);
  if (shortObject == std::string::npos) return std::nullopt;
  // Its members in order, decoded, until a name comes again.
  std::unordered_map<std::string, size_t> seen;  // name -> offset of its first occurrence
  size_t depth = 0;
  for (size_t i = objects[shortObject].offset + 1; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      const size_t end = stringEnd(text, i);
      const size_t after = skipSpace(text, end);
      if (depth == 0 && after < text.size() && text[after] == ':') {
        const std::string name = Json::parse(text.substr(i, end - i)).get<std::string>();
        const auto [it, added] = seen.try_emplace(name, i);
        if (!added) {
          const auto [firstLine, firstColumn] = lineAndColumn(text, it->second);
          const auto [line, column] = lineAndColumn(text, i);
          return JsonProblem{line, column,
                             "the member " + quote(name) + " appears twice in one object (first at line " +
                                 std::to_string(firstLine) + ", column " + std::to_string(firstColumn) + ")",
                             false};
        }
      }
      i = end - 1;
    } else if (c == '{' || c == '[') {
      ++depth;
    } else if (c == '}' || c == ']') {
      if (depth == 0) break;
      --depth;
    }
  }
  const auto [line, column] = lineAndColumn(text, objects[shortObject].offset);
  return JsonProblem{line, column, "an object has a member twice", false};
}

// Where each part of the lump came from, for errors found after parsing.
struct Origins {
  std::vector<std::pair<std::string, std::string>> entities;  // (file, path) per entity
  std::vector<std::pair<std::string, std::string>> plugins;   // (file, path) per plugin
  std::vector<std::string> stateMachines;                     // path per state machine (manifest file)
};

class ManifestReader {
  mutable std::unordered_map<std::string, uint32_t> actionIndex_;  // the current machine's actions by name

 public:
  ManifestReader(std::string file, Diagnostics& diagnostics) : file_(std::move(file)), diagnostics_(diagnostics) {}

  // A path holds member names from the input: it is capped like a quoted value.
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throwInputError(file_, 0, path.empty() ? "/" : capped(path, 2 * kMaxQuotedBytes), message);
  }

  void read(std::string_view text, EntityLump& lump, Origins& origins) {
    // Nesting and numbers beyond a double are found before parsing, with their position
    // (model/json_check.h).
    if (auto problem = checkJsonText(text)) {
      throwInputError(file_, problem->line, "", "column " + std::to_string(problem->column) + ": " + problem->message);
    }
    Json root;
    if (auto problem = parseJson(text, root)) {
      throwInputError(file_, problem->line, "",
                      problem->located ? "not valid JSON: " + problem->message
                                       : "column " + std::to_string(problem->column) + ": " + problem->message);
    }
    if (root.is_array()) {
      // The list form: an array of entities (as the Quake levels' NAME.entities.json).
      readEntities(root, "", lump, origins);
      return;
    }
    if (!root.is_object())
      fail("", std::string("expected an object (or an array of entities), found ") + typeName(root));
    checkMembers(root, "",
                 {"$schema", "schema_version", "version", "messages", "plugins", "state_machines", "entities"});
    // `schema_version`, as in every JSON document of gbsp; `version` is its older spelling,
    // still read.
    if (root.contains("schema_version") && root.contains("version")) {
      fail("/version", "give the manifest version once, as \"schema_version\" (\"version\" is its older spelling)");
    }
    for (const char* key : {"schema_version", "version"}) {
      if (!root.contains(key)) continue;
      const std::string where = std::string("/") + key;
      const int64_t version = integer(root[key], where);
      if (version != kManifestVersion) {
        fail(where, "manifest version " + std::to_string(version) + " is out of range (this compiler reads version " +
                        std::to_string(kManifestVersion) + ")");
      }
    }
    if (root.contains("messages")) readMessages(array(root["messages"], "/messages"), lump);
    if (root.contains("plugins")) {
      const Json& plugins = array(root["plugins"], "/plugins");
      for (size_t i = 0; i < plugins.size(); ++i) {
        const std::string path = "/plugins/" + std::to_string(i);
        lump.plugins.push_back(readPlugin(plugins[i], path));
        origins.plugins.emplace_back(file_, path);
      }
    }
    if (root.contains("state_machines")) {
      const Json& machines = array(root["state_machines"], "/state_machines");
      for (size_t i = 0; i < machines.size(); ++i) {
        addStateMachine(machines[i], "/state_machines/" + std::to_string(i), lump, origins);
      }
    }
    if (root.contains("entities")) readEntities(array(root["entities"], "/entities"), "/entities", lump, origins);
  }

 private:
  // ---- typed access -------------------------------------------------------------------
  void checkMembers(const Json& object, const std::string& path, std::initializer_list<const char*> allowed) const {
    for (const auto& [key, value] : object.items()) {
      bool known = false;
      for (const char* name : allowed) known = known || key == name;
      if (!known) {
        std::vector<std::string> names;
        for (const char* name : allowed)
          if (name[0] != '$') names.emplace_back(name);
        fail(path + "/" + key, "unknown member " + quote(key) + " (expected one of: " + join(names) + ")");
      }
    }
  }
  const Json& object(const Json& value, const std::string& path) const {
    if (!value.is_object()) fail(path, std::string("expected an object, found ") + typeName(value));
    return value;
  }
  const Json& array(const Json& value, const std::string& path) const {
    if (!value.is_array()) fail(path, std::string("expected an array, found ") + typeName(value));
    return value;
  }
  const Json& required(const Json& object, const char* key, const std::string& path) const {
    if (!object.contains(key)) fail(path, std::string("missing required member '") + key + "'");
    return object[key];
  }
  std::string string(const Json& value, const std::string& path) const {
    if (!value.is_string()) fail(path, std::string("expected a string, found ") + typeName(value));
    return value.get<std::string>();
  }
  std::string optionalString(const Json& object, const char* key, const std::string& path) const {
    return object.contains(key) ? string(object[key], path + "/" + key) : std::string();
  }
  std::string name(const Json& value, const std::string& path) const {
    std::string text = string(value, path);
    if (text.empty()) fail(path, "the name is empty");
    return text;
  }
  int64_t integer(const Json& value, const std::string& path) const {
    if (value.is_number_integer()) return value.get<int64_t>();
    if (value.is_number_float()) {
      const double d = value.get<double>();
      if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9.0e15) return static_cast<int64_t>(d);
    }
    fail(path, std::string("expected an integer, found ") + (value.is_number() ? value.dump() : typeName(value)));
  }
  uint32_t version(const Json& value, const std::string& path) const {
    const int64_t v = integer(value, path);
    if (v < kMinVersion || v > kMaxVersion) {
      fail(path, "version " + std::to_string(v) + " is out of range [" + std::to_string(kMinVersion) + ", " +
                     std::to_string(kMaxVersion) + "]");
    }
    return static_cast<uint32_t>(v);
  }
  std::array<double, 3> vector3(const Json& value, const std::string& path) const {
    if (!value.is_array() || value.size() != 3) fail(path, "expected an array of 3 numbers");
    std::array<double, 3> out{};
    for (size_t i = 0; i < 3; ++i) {
      if (!value[i].is_number())
        fail(path + "/" + std::to_string(i), std::string("expected a number, found ") + typeName(value[i]));
      out[i] = value[i].get<double>();
      if (!std::isfinite(out[i])) fail(path + "/" + std::to_string(i), "the number is not finite");
      if (out[i] == 0.0) out[i] = 0.0;  // -0 and 0 are one value
    }
    return out;
  }

  // ---- sections -------------------------------------------------------------------------
  void readMessages(const Json& messages, EntityLump& lump) const {
    std::map<std::string, std::string> names;
    std::map<int64_t, std::string> ids;
    for (size_t i = 0; i < messages.size(); ++i) {
      const std::string path = "/messages/" + std::to_string(i);
      const Json& m = object(messages[i], path);
      checkMembers(m, path, {"name", "id"});
      Message message;
      message.name = name(required(m, "name", path), path + "/name");
      const int64_t id = integer(required(m, "id", path), path + "/id");
      if (id < 0 || id > kMaxMessageId) {
        fail(path + "/id",
             "message id " + std::to_string(id) + " is out of range [0, " + std::to_string(kMaxMessageId) + "]");
      }
      message.id = static_cast<int32_t>(id);
      if (auto [it, added] = names.try_emplace(message.name, path); !added) {
        fail(path + "/name",
             "duplicate message name " + quote(message.name) + " (first declared at " + it->second + ")");
      }
      if (auto [it, added] = ids.try_emplace(id, path); !added) {
        fail(path + "/id", "duplicate message id " + std::to_string(id) + " (first used at " + it->second + ")");
      }
      lump.messages.push_back(std::move(message));
    }
    std::stable_sort(lump.messages.begin(), lump.messages.end(),
                     [](const Message& a, const Message& b) { return a.id < b.id; });
  }

  PluginDescriptor readPlugin(const Json& value, const std::string& path) const {
    const Json& p = object(value, path);
    checkMembers(p, path, {"title", "description", "copyright", "version", "package", "library", "classes"});
    PluginDescriptor plugin;
    plugin.title = name(required(p, "title", path), path + "/title");
    plugin.description = optionalString(p, "description", path);
    plugin.copyright = optionalString(p, "copyright", path);
    plugin.version = version(required(p, "version", path), path + "/version");
    plugin.package = optionalString(p, "package", path);
    plugin.library = optionalString(p, "library", path);
    if (p.contains("classes")) {
      const Json& classes = array(p["classes"], path + "/classes");
      for (size_t i = 0; i < classes.size(); ++i) {
        const std::string cpath = path + "/classes/" + std::to_string(i);
        const Json& c = object(classes[i], cpath);
        checkMembers(c, cpath, {"class_name", "super_class", "title", "description", "version"});
        ClassDescriptor descriptor;
        descriptor.className = name(required(c, "class_name", cpath), cpath + "/class_name");
        if (c.contains("super_class")) {
          const std::string super = string(c["super_class"], cpath + "/super_class");
          descriptor.superClass = superClassFromName(super);
          if (descriptor.superClass == kNone) {
            std::vector<std::string> known;
            for (uint32_t s = 1; s <= kSuperClassCount; ++s) known.emplace_back(superClassName(s));
            fail(cpath + "/super_class",
                 "unknown super class " + quote(super) + " (expected one of: " + join(known) + ")");
          }
        }
        descriptor.title = optionalString(c, "title", cpath);
        descriptor.description = optionalString(c, "description", cpath);
        descriptor.version = version(required(c, "version", cpath), cpath + "/version");
        plugin.classes.push_back(std::move(descriptor));
      }
    }
    return plugin;
  }

  void readEntities(const Json& entities, const std::string& base, EntityLump& lump, Origins& origins) {
    for (size_t i = 0; i < entities.size(); ++i) {
      const std::string path = base + "/" + std::to_string(i);
      const Json& e = object(entities[i], path);
      checkMembers(e, path, {"classname", "name", "origin", "angles", "keys", "fsm", "index"});
      Entity entity;
      entity.classname = name(required(e, "classname", path), path + "/classname");
      entity.name = optionalString(e, "name", path);
      if (e.contains("origin")) entity.origin = vector3(e["origin"], path + "/origin");
      if (e.contains("angles")) entity.angles = vector3(e["angles"], path + "/angles");
      if (e.contains("index")) integer(e["index"], path + "/index");  // the list form's source index; not kept
      if (e.contains("keys")) {
        const Json& keys = object(e["keys"], path + "/keys");
        for (const auto& [key, v] : keys.items()) {
          // The list form repeats the classname among the keys; it is the entity's classname.
          if (key == "classname") {
            const std::string text = string(v, path + "/keys/classname");
            if (text != entity.classname) {
              fail(path + "/keys/classname",
                   quote(text) + " differs from the entity's classname " + quote(entity.classname));
            }
            continue;
          }
          if (key.empty()) fail(path + "/keys", "a key is empty");
          entity.keys.emplace_back(key, string(v, path + "/keys/" + key));
        }
      }
      if (e.contains("fsm")) {
        const Json& fsm = e["fsm"];
        if (fsm.is_string()) {
          pendingReferences_.push_back({lump.entities.size(), fsm.get<std::string>(), path + "/fsm"});
        } else {
          entity.stateMachine = addStateMachine(fsm, path + "/fsm", lump, origins);
        }
      }
      lump.entities.push_back(std::move(entity));
      origins.entities.emplace_back(file_, path);
    }
  }

 public:
  // Entities that name a state machine defined elsewhere; resolved once all are read.
  struct Reference {
    size_t entity;
    std::string name;
    std::string path;
  };
  std::vector<Reference> pendingReferences_;

  void resolveReferences(EntityLump& lump) const {
    for (const Reference& r : pendingReferences_) {
      const uint32_t index = lump.findStateMachine(r.name);
      if (index == kNone) {
        std::vector<std::string> names;
        for (const StateMachine& m : lump.stateMachines) names.push_back(m.name);
        fail(r.path,
             "unknown state machine " + quote(r.name) + " (defined: " + (names.empty() ? "none" : join(names)) + ")");
      }
      lump.entities[r.entity].stateMachine = index;
    }
  }

 private:
  // ---- state machines ------------------------------------------------------------------
  uint32_t addStateMachine(const Json& value, const std::string& path, EntityLump& lump, Origins& origins) {
    StateMachine machine = readStateMachine(value, path, lump);
    for (size_t i = 0; i < lump.stateMachines.size(); ++i) {
      if (lump.stateMachines[i].name == machine.name) {
        fail(path + "/name", "duplicate state machine name " + quote(machine.name) + " (first defined at " +
                                 origins.stateMachines[i] + ")");
      }
    }
    lump.stateMachines.push_back(std::move(machine));
    origins.stateMachines.push_back(path);
    return static_cast<uint32_t>(lump.stateMachines.size() - 1);
  }

  uint32_t internAction(StateMachine& machine, const Json& object, const char* key, const std::string& path) const {
    if (!object.contains(key)) return kNone;
    const std::string action = name(object[key], path + "/" + key);
    // By name through an index: a machine of 50,000 states stays linear.
    const auto [it, added] = actionIndex_.try_emplace(action, static_cast<uint32_t>(machine.actions.size()));
    if (added) machine.actions.push_back(action);
    return it->second;
  }

  State readState(StateMachine& machine, const Json& value, const std::string& path, bool global) const {
    const Json& s = object(value, path);
    if (global)
      checkMembers(s, path, {"name", "enter", "execute", "exit", "messages"});
    else
      checkMembers(s, path, {"name", "enter", "execute", "exit", "final", "messages"});
    State state;
    state.name = global ? (s.contains("name") ? name(s["name"], path + "/name") : std::string(kDefaultGlobalStateName))
                        : name(required(s, "name", path), path + "/name");
    state.enter = internAction(machine, s, "enter", path);
    state.execute = internAction(machine, s, "execute", path);
    state.exit = internAction(machine, s, "exit", path);
    if (global) state.flags |= kStateGlobal;
    if (s.contains("final")) {
      if (!s["final"].is_boolean())
        fail(path + "/final", std::string("expected a boolean, found ") + typeName(s["final"]));
      if (s["final"].get<bool>()) state.flags |= kStateFinal;
    }
    return state;
  }

  StateMachine readStateMachine(const Json& value, const std::string& path, const EntityLump& lump) const {
    const Json& f = object(value, path);
    checkMembers(f, path, {"name", "initial", "global", "states", "transitions"});
    StateMachine machine;
    actionIndex_.clear();
    machine.name = name(required(f, "name", path), path + "/name");
    const Json& states = array(required(f, "states", path), path + "/states");
    if (states.empty()) fail(path + "/states", "a state machine needs at least one state");

    std::map<std::string, std::string> seen;  // state name -> path
    for (size_t i = 0; i < states.size(); ++i) {
      const std::string spath = path + "/states/" + std::to_string(i);
      State state = readState(machine, states[i], spath, false);
      if (auto [it, added] = seen.try_emplace(state.name, spath); !added) {
        fail(spath + "/name", "duplicate state name " + quote(state.name) + " (first defined at " + it->second + ")");
      }
      machine.states.push_back(std::move(state));
    }
    if (f.contains("global")) {
      const std::string gpath = path + "/global";
      State global = readState(machine, f["global"], gpath, true);
      if (auto it = seen.find(global.name); it != seen.end()) {
        fail(gpath + "/name",
             "the global state's name " + quote(global.name) + " is also the name of the state at " + it->second);
      }
      seen.emplace(global.name, gpath);
      machine.states.push_back(std::move(global));
      machine.global = static_cast<uint32_t>(machine.states.size() - 1);
    }

    const auto stateNames = [&] {
      std::vector<std::string> names;
      for (const State& s : machine.states)
        if (!(s.flags & kStateGlobal)) names.push_back(s.name);
      return join(names);
    };
    // A regular state by name (the global state is not part of the transition graph), through
    // an index of the names.
    std::unordered_map<std::string, uint32_t> stateIndex;
    for (uint32_t i = 0; i < machine.states.size(); ++i) stateIndex.try_emplace(machine.states[i].name, i);
    const auto findState = [&](const std::string& stateName, const std::string& where) {
      const auto found = stateIndex.find(stateName);
      const uint32_t index = found == stateIndex.end() ? kNone : found->second;
      if (index == kNone) fail(where, "unknown state " + quote(stateName) + " (states: " + stateNames() + ")");
      if (index == machine.global)
        fail(where, "the global state " + quote(stateName) + " cannot be entered or left by rows or handlers");
      return index;
    };

    if (!f.contains("initial")) fail(path, "no initial state: add \"initial\": one of " + stateNames());
    machine.initial = findState(name(f["initial"], path + "/initial"), path + "/initial");

    // Message handlers (read after all states exist, so "to" can name any of them).
    for (size_t i = 0; i < machine.states.size(); ++i) {
      const bool global = machine.states[i].flags & kStateGlobal;
      const std::string spath = global ? path + "/global" : path + "/states/" + std::to_string(i);
      const Json& s = global ? f["global"] : states[i];
      if (!s.contains("messages")) continue;
      const Json& handlers = array(s["messages"], spath + "/messages");
      std::map<int32_t, std::string> handled;
      for (size_t h = 0; h < handlers.size(); ++h) {
        const std::string hpath = spath + "/messages/" + std::to_string(h);
        const Json& hj = object(handlers[h], hpath);
        checkMembers(hj, hpath, {"message", "action", "to"});
        const std::string messageName = name(required(hj, "message", hpath), hpath + "/message");
        const Message* message = lump.findMessage(messageName);
        if (!message) {
          std::vector<std::string> names;
          for (const Message& m : lump.messages) names.push_back(m.name);
          fail(hpath + "/message", "unknown message " + quote(messageName) +
                                       " (declared messages: " + (names.empty() ? "none" : join(names)) + ")");
        }
        Handler handler;
        handler.messageId = message->id;
        handler.action = internAction(machine, hj, "action", hpath);
        if (hj.contains("to")) handler.next = findState(name(hj["to"], hpath + "/to"), hpath + "/to");
        if (auto [it, added] = handled.try_emplace(message->id, hpath); !added) {
          fail(hpath + "/message", "state " + quote(machine.states[i].name) + " already handles message " +
                                       quote(messageName) + " at " + it->second);
        }
        machine.states[i].handlers.push_back(handler);
      }
    }

    // The state transition table.
    std::vector<std::string> rowPaths;
    std::unordered_map<std::string, uint32_t> conditionIndex;                     // machine.conditions by name
    std::map<std::pair<uint32_t, std::vector<uint32_t>>, size_t> rowOfCondition;  // (from, code) -> row
    if (f.contains("transitions")) {
      const Json& rows = array(f["transitions"], path + "/transitions");
      for (size_t r = 0; r < rows.size(); ++r) {
        const std::string rpath = path + "/transitions/" + std::to_string(r);
        const Json& row = object(rows[r], rpath);
        checkMembers(row, rpath, {"from", "condition", "to"});
        Transition transition;
        transition.from = findState(name(required(row, "from", rpath), rpath + "/from"), rpath + "/from");
        transition.to = findState(name(required(row, "to", rpath), rpath + "/to"), rpath + "/to");
        const std::string text = string(required(row, "condition", rpath), rpath + "/condition");
        ConditionError error;
        if (!compileCondition(text, machine.conditions, conditionIndex, transition.code, error)) {
          // A long condition is quoted by its start only (a 4.8 MB condition must not be echoed);
          // more of it than of other values, so that the column usually falls inside the quote.
          const std::string quoted = capped(text, kMaxQuotedConditionBytes);
          fail(rpath + "/condition",
               "column " + std::to_string(error.column) + ": " + error.message + " in \"" + quoted + "\"");
        }
        // Two rows of one state with the same condition: the second could never fire.
        if (auto [it, added] =
                rowOfCondition.try_emplace({transition.from, transition.code}, machine.transitions.size());
            !added) {
          const size_t earlier = it->second;
          const Transition& other = machine.transitions[earlier];
          fail(rpath + "/condition", "state " + quote(machine.states[transition.from].name) +
                                         " already has a row with condition \"" +
                                         conditionText(other.code, machine.conditions) + "\" (" + rowPaths[earlier] +
                                         "); this row could never fire");
        }
        machine.transitions.push_back(std::move(transition));
        rowPaths.push_back(rpath);
      }
    }
    warnAboutGraph(machine, path, rowPaths);
    return machine;
  }

  // Unreachable states and states with no way out are suspicious but legal: warnings.
  void warnAboutGraph(const StateMachine& machine, const std::string& path, const std::vector<std::string>&) const {
    const size_t n = machine.states.size();
    std::vector<std::vector<uint32_t>> next(n);
    for (const Transition& t : machine.transitions) next[t.from].push_back(t.to);
    bool globalMoves = false;
    std::vector<uint32_t> globalTargets;
    for (size_t s = 0; s < n; ++s) {
      for (const Handler& h : machine.states[s].handlers) {
        if (h.next == kNone) continue;
        if (s == machine.global) {
          globalMoves = true;
          globalTargets.push_back(h.next);
        } else {
          next[s].push_back(h.next);
        }
      }
    }
    std::vector<bool> reached(n, false);
    std::vector<uint32_t> work{machine.initial};
    work.insert(work.end(), globalTargets.begin(), globalTargets.end());
    while (!work.empty()) {
      const uint32_t s = work.back();
      work.pop_back();
      if (reached[s]) continue;
      reached[s] = true;
      for (uint32_t t : next[s]) work.push_back(t);
    }
    for (size_t s = 0; s < n; ++s) {
      if (s == machine.global) continue;
      const State& state = machine.states[s];
      const std::string spath = path + "/states/" + std::to_string(s);
      if (!reached[s]) {
        diagnostics_.warn(file_, 0, spath,
                          "state " + quote(state.name) + " of state machine " + quote(machine.name) +
                              " cannot be reached from the initial state " +
                              quote(machine.states[machine.initial].name) + "");
      }
      const bool wayOut =
          std::any_of(next[s].begin(), next[s].end(), [&](uint32_t t) { return t != s; }) || globalMoves;
      if (!wayOut && !(state.flags & kStateFinal)) {
        diagnostics_.warn(
            file_, 0, spath,
            "state " + quote(state.name) + " of state machine " + quote(machine.name) +
                " has no way out (no row or handler leads elsewhere); mark it \"final\": true if that is meant");
      }
    }
  }

  std::string file_;
  Diagnostics& diagnostics_;
};

// Canonical order: rows grouped by state (stable), handlers by message id, condition and
// action ids renumbered in first-use order of that layout. Equal machines then encode equally.
void canonicalize(StateMachine& machine) {
  std::stable_sort(machine.transitions.begin(), machine.transitions.end(),
                   [](const Transition& a, const Transition& b) { return a.from < b.from; });
  for (State& state : machine.states) {
    std::sort(state.handlers.begin(), state.handlers.end(),
              [](const Handler& a, const Handler& b) { return a.messageId < b.messageId; });
  }
  std::vector<uint32_t> conditionMap(machine.conditions.size(), kNone);
  std::vector<std::string> conditions;
  for (Transition& t : machine.transitions) {
    for (uint32_t& word : t.code) {
      if (opcodeOf(word) != Op::Condition) continue;
      uint32_t& mapped = conditionMap[operandOf(word)];
      if (mapped == kNone) {
        mapped = static_cast<uint32_t>(conditions.size());
        conditions.push_back(machine.conditions[operandOf(word)]);
      }
      word = instruction(Op::Condition, mapped);
    }
  }
  machine.conditions = std::move(conditions);
  std::vector<uint32_t> actionMap(machine.actions.size(), kNone);
  std::vector<std::string> actions;
  const auto remap = [&](uint32_t& action) {
    if (action == kNone) return;
    uint32_t& mapped = actionMap[action];
    if (mapped == kNone) {
      mapped = static_cast<uint32_t>(actions.size());
      actions.push_back(machine.actions[action]);
    }
    action = mapped;
  };
  for (State& state : machine.states) {
    remap(state.enter);
    remap(state.execute);
    remap(state.exit);
    for (Handler& h : state.handlers) remap(h.action);
  }
  machine.actions = std::move(actions);
}

std::string describeDifference(const PluginDescriptor& declared, const PluginDescriptor& loaded) {
  if (declared.title != loaded.title) return "title " + quote(declared.title) + " vs " + quote(loaded.title);
  if (declared.description != loaded.description) return "the descriptions differ";
  if (declared.copyright != loaded.copyright) return "the copyrights differ";
  if (declared.version != loaded.version) {
    return "version " + std::to_string(declared.version) + " vs " + std::to_string(loaded.version);
  }
  if (declared.package != loaded.package) return "package " + quote(declared.package) + " vs " + quote(loaded.package);
  if (declared.classes.size() != loaded.classes.size()) {
    return std::to_string(declared.classes.size()) + " classes vs " + std::to_string(loaded.classes.size());
  }
  for (size_t i = 0; i < declared.classes.size(); ++i) {
    const ClassDescriptor& a = declared.classes[i];
    const ClassDescriptor& b = loaded.classes[i];
    if (a.className != b.className)
      return "class " + std::to_string(i) + " is " + quote(a.className) + " vs " + quote(b.className);
    if (a.version != b.version) {
      return "class " + quote(a.className) + " version " + std::to_string(a.version) + " vs " +
             std::to_string(b.version);
    }
    if (a != b) return "class " + quote(a.className) + " differs (super class, title or description)";
  }
  return "the descriptors differ";
}

// Key/values of the map's own entities: classname becomes the entity's classname; every other
// key is kept as text (the origin is the MapEntity's, which its reader parsed).
Entity entityFromKeys(const std::vector<std::pair<std::string, std::string>>& keyValues, const std::string& file,
                      uint32_t line, const std::string& place) {
  Entity entity;
  for (const auto& [key, value] : keyValues) {
    if (key == "classname")
      entity.classname = value;
    else
      entity.keys.emplace_back(key, value);
  }
  if (entity.classname.empty()) throwInputError(file, line, place, "the entity has no classname");
  return entity;
}

}  // namespace

EntityLump compileEntities(const EntitySources& sources, const ManifestOptions& options, Diagnostics& diagnostics,
                           EntityNumbers* numbers) {
  EntityLump lump;
  Origins origins;
  if (!sources.manifestFile.empty()) {
    ManifestReader reader(sources.manifestFile, diagnostics);
    reader.read(sources.manifestText, lump, origins);
    reader.resolveReferences(lump);
  }

  // The map's own entities.
  if (sources.map) {
    const Map& map = *sources.map;
    for (const MapEntity& mapEntity : map.entities) {
      const std::string& file = mapEntity.location.file.empty() ? map.sourceFile : mapEntity.location.file;
      const std::string place = mapEntity.place.empty() ? "node " + quote(mapEntity.name) : mapEntity.place;
      Entity entity = entityFromKeys(mapEntity.keyValues, file, mapEntity.location.line, place);
      entity.name = mapEntity.name;
      const Vec3 origin = mapEntity.origin.value_or(Vec3{});
      entity.origin = {origin.x == 0.0 ? 0.0 : origin.x, origin.y == 0.0 ? 0.0 : origin.y,
                       origin.z == 0.0 ? 0.0 : origin.z};
      if (numbers && mapEntity.number != kNoEntity)
        numbers->emplace(mapEntity.number, static_cast<uint32_t>(lump.entities.size()));
      lump.entities.push_back(std::move(entity));
      origins.entities.emplace_back(file, place);
    }
  }

  // Plugins loaded from shared libraries: verified against the manifest's declaration of the
  // same library, or added.
  for (const LoadedPlugin& loaded : sources.plugins) {
    checkPluginDescriptor(loaded.descriptor, loaded.path, "");
    bool declared = false;
    for (size_t i = 0; i < lump.plugins.size(); ++i) {
      if (lump.plugins[i].library.empty() || lump.plugins[i].library != loaded.descriptor.library) continue;
      if (lump.plugins[i] != loaded.descriptor) {
        throwInputError(origins.plugins[i].first, 0, origins.plugins[i].second,
                        "the declared plugin " + quote(lump.plugins[i].library) + " differs from " + loaded.path +
                            ": " + describeDifference(lump.plugins[i], loaded.descriptor));
      }
      declared = true;
    }
    if (!declared) {
      lump.plugins.push_back(loaded.descriptor);
      origins.plugins.emplace_back(loaded.path, "");
    }
  }

  // Class names are unique ids across all plugins.
  std::map<std::string, std::string> classes;  // class name -> where declared
  for (size_t p = 0; p < lump.plugins.size(); ++p) {
    for (size_t c = 0; c < lump.plugins[p].classes.size(); ++c) {
      const std::string& className = lump.plugins[p].classes[c].className;
      const auto& [file, path] = origins.plugins[p];
      const std::string place = path + "/classes/" + std::to_string(c) + "/class_name";
      const std::string where = file + ": " + place;
      if (auto [it, added] = classes.try_emplace(className, where); !added) {
        throwInputError(file, 0, place,
                        "duplicate class name " + quote(className) + " (also declared at " + it->second + ")");
      }
    }
  }

  // Entity names are unique; classnames must be provided by a declared class.
  std::map<std::string, size_t> names;
  for (size_t e = 0; e < lump.entities.size(); ++e) {
    const Entity& entity = lump.entities[e];
    const auto& [file, path] = origins.entities[e];
    if (!entity.name.empty()) {
      if (auto [it, added] = names.try_emplace(entity.name, e); !added) {
        const auto& [firstFile, firstPath] = origins.entities[it->second];
        throwInputError(
            file, 0, path + "/name",
            "duplicate entity name " + quote(entity.name) + " (first used by " + firstFile + ": " + firstPath + ")");
      }
    }
    if (!lump.plugins.empty() && !options.allowUnknownClasses && !classes.count(entity.classname)) {
      std::vector<std::string> known;
      for (const auto& [className, where] : classes) known.push_back(className);
      throwInputError(file, 0, path.empty() ? "/classname" : path + "/classname",
                      "no declared plugin provides class " + quote(entity.classname) + " (declared classes: " +
                          (known.empty() ? "none" : join(known)) + "; --allow-unknown-classes accepts it)");
    }
  }

  for (StateMachine& machine : lump.stateMachines) canonicalize(machine);
  return lump;
}

std::vector<std::pair<std::string, std::string>> entityKeysFromJson(std::string_view text, const std::string& file,
                                                                    uint32_t line, const std::string& place) {
  if (auto problem = checkJsonText(text)) {
    throwInputError(file, line, place, "the entity comment is not valid JSON: " + problem->format());
  }
  nlohmann::ordered_json keys;
  if (auto problem = parseJson(text, keys)) {
    throwInputError(file, line, place,
                    "the entity comment is not valid JSON: " +
                        (problem->located ? problem->message
                                          : "line " + std::to_string(problem->line) + ", column " +
                                                std::to_string(problem->column) + ": " + problem->message));
  }
  if (!keys.is_object()) throwInputError(file, line, place, "the entity comment is not a JSON object");
  std::vector<std::pair<std::string, std::string>> keyValues;
  for (const auto& [key, value] : keys.items()) {
    keyValues.emplace_back(key, value.is_string() ? value.get<std::string>() : value.dump());
  }
  return keyValues;
}

EntityLump compileManifest(const std::string& file, std::string_view text, const ManifestOptions& options,
                           Diagnostics& diagnostics) {
  EntitySources sources;
  sources.manifestFile = file;
  sources.manifestText = std::string(text);
  return compileEntities(sources, options, diagnostics);
}

std::string defaultManifestPath(const std::string& mapPath) {
  const size_t slash = mapPath.find_last_of('/');
  const size_t dot = mapPath.find_last_of('.');
  const bool hasExtension = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (hasExtension ? mapPath.substr(0, dot) : mapPath) + ".ents.json";
}

}  // namespace gbsp::entity
