// Canonical manifest JSON and DOT output of the entity lump.
#include "gbsp/entity/canonical.h"

#include <nlohmann/json.hpp>

#include <string_view>
#include <unordered_set>

#include "gbsp/entity/condition.h"

namespace gbsp::entity {
namespace {

using Json = nlohmann::ordered_json;

void putIfNotEmpty(Json& object, const char* key, const std::string& value) {
  if (!value.empty()) object[key] = value;
}

std::string messageName(const EntityLump& lump, int32_t id) {
  const Message* m = lump.findMessage(id);
  return m ? m->name : std::to_string(id);
}

Json stateJson(const EntityLump& lump, const StateMachine& machine, const State& state) {
  Json s;
  // The global state's name is left out when it is the default (docs/entities.md).
  if (!(state.flags & kStateGlobal) || state.name != kDefaultGlobalStateName) s["name"] = state.name;
  const auto action = [&](const char* key, uint32_t index) {
    if (index != kNone) s[key] = machine.actions[index];
  };
  action("enter", state.enter);
  action("execute", state.execute);
  action("exit", state.exit);
  if (state.flags & kStateFinal) s["final"] = true;
  if (!state.handlers.empty()) {
    Json handlers = Json::array();
    for (const Handler& h : state.handlers) {
      Json handler;
      handler["message"] = messageName(lump, h.messageId);
      if (h.action != kNone) handler["action"] = machine.actions[h.action];
      if (h.next != kNone) handler["to"] = machine.states[h.next].name;
      handlers.push_back(std::move(handler));
    }
    s["messages"] = std::move(handlers);
  }
  return s;
}

std::string dotQuote(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string canonicalManifest(const EntityLump& lump) {
  Json root;
  root["schema_version"] = kManifestVersion;
  Json messages = Json::array();
  for (const Message& m : lump.messages) messages.push_back({{"name", m.name}, {"id", m.id}});
  root["messages"] = std::move(messages);

  Json plugins = Json::array();
  for (const PluginDescriptor& p : lump.plugins) {
    Json plugin;
    plugin["title"] = p.title;
    putIfNotEmpty(plugin, "description", p.description);
    putIfNotEmpty(plugin, "copyright", p.copyright);
    plugin["version"] = p.version;
    putIfNotEmpty(plugin, "package", p.package);
    putIfNotEmpty(plugin, "library", p.library);
    Json classes = Json::array();
    for (const ClassDescriptor& c : p.classes) {
      Json descriptor;
      descriptor["class_name"] = c.className;
      if (c.superClass != static_cast<uint32_t>(SuperClass::Entity)) {
        descriptor["super_class"] = superClassName(c.superClass);  // ENTITY is the default
      }
      putIfNotEmpty(descriptor, "title", c.title);
      putIfNotEmpty(descriptor, "description", c.description);
      descriptor["version"] = c.version;
      classes.push_back(std::move(descriptor));
    }
    plugin["classes"] = std::move(classes);
    plugins.push_back(std::move(plugin));
  }
  root["plugins"] = std::move(plugins);

  Json machines = Json::array();
  for (const StateMachine& m : lump.stateMachines) {
    Json machine;
    machine["name"] = m.name;
    machine["initial"] = m.states[m.initial].name;
    if (m.global != kNone) machine["global"] = stateJson(lump, m, m.states[m.global]);
    Json states = Json::array();
    for (uint32_t s = 0; s < m.states.size(); ++s) {
      if (s != m.global) states.push_back(stateJson(lump, m, m.states[s]));
    }
    machine["states"] = std::move(states);
    Json rows = Json::array();
    for (const Transition& t : m.transitions) {
      rows.push_back({{"from", m.states[t.from].name},
                      {"condition", conditionText(t.code, m.conditions)},
                      {"to", m.states[t.to].name}});
    }
    machine["transitions"] = std::move(rows);
    machines.push_back(std::move(machine));
  }
  root["state_machines"] = std::move(machines);

  Json entities = Json::array();
  for (const Entity& e : lump.entities) {
    Json entity;
    entity["classname"] = e.classname;
    putIfNotEmpty(entity, "name", e.name);
    entity["origin"] = e.origin;
    if (e.angles != std::array<double, 3>{0.0, 0.0, 0.0}) entity["angles"] = e.angles;
    if (!e.keys.empty()) {
      Json keys = Json::object();
      for (const auto& [key, value] : e.keys) keys[key] = value;
      entity["keys"] = std::move(keys);
    }
    if (e.stateMachine != kNone) entity["fsm"] = lump.stateMachines[e.stateMachine].name;
    entities.push_back(std::move(entity));
  }
  root["entities"] = std::move(entities);
  // Strings from an untrusted lump may not be UTF-8; replace bad bytes instead of throwing.
  return root.dump(1, ' ', false, Json::error_handler_t::replace) + "\n";
}

std::string stateMachineDot(const EntityLump& lump, const StateMachine& machine) {
  std::string out = "digraph " + dotQuote(machine.name) + " {\n";
  out += "  rankdir=LR;\n  node [shape=box, style=rounded];\n";
  // The start marker is a point with an arrow to the initial state. Its node name must be no
  // state's name (a state may be called "__start"): underscores are added until it is unique.
  std::unordered_set<std::string_view> names;
  for (const State& state : machine.states) names.insert(state.name);
  std::string marker = "__start";
  while (names.count(marker)) marker += "_";
  out += "  " + dotQuote(marker) + " [shape=point, label=\"\"];\n";
  out += "  " + dotQuote(marker) + " -> " + dotQuote(machine.states[machine.initial].name) + ";\n";
  for (uint32_t s = 0; s < machine.states.size(); ++s) {
    const State& state = machine.states[s];
    std::string label = state.name + (s == machine.global ? " (global)" : "");
    if (state.enter != kNone) label += "\nenter: " + machine.actions[state.enter];
    if (state.execute != kNone) label += "\nexecute: " + machine.actions[state.execute];
    if (state.exit != kNone) label += "\nexit: " + machine.actions[state.exit];
    for (const Handler& h : state.handlers) {
      label += "\non " + messageName(lump, h.messageId) + (h.action != kNone ? ": " + machine.actions[h.action] : "");
    }
    std::string attributes = "label=" + dotQuote(label);
    if (s == machine.global) attributes += ", shape=note, style=\"\"";
    if (state.flags & kStateFinal) attributes += ", peripheries=2";
    out += "  " + dotQuote(state.name) + " [" + attributes + "];\n";
  }
  for (const Transition& t : machine.transitions) {
    out += "  " + dotQuote(machine.states[t.from].name) + " -> " + dotQuote(machine.states[t.to].name) +
           " [label=" + dotQuote(conditionText(t.code, machine.conditions)) + "];\n";
  }
  for (uint32_t s = 0; s < machine.states.size(); ++s) {
    for (const Handler& h : machine.states[s].handlers) {
      if (h.next == kNone) continue;
      out += "  " + dotQuote(machine.states[s].name) + " -> " + dotQuote(machine.states[h.next].name) +
             " [label=" + dotQuote("message " + messageName(lump, h.messageId)) + ", style=dashed];\n";
    }
  }
  out += "}\n";
  return out;
}

}  // namespace gbsp::entity
