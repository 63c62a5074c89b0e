// The knight and squire demo of the seed's state machine article, driven by a compiled map:
// the entities, their state machines and the plugin that implements them all come from the
// .gbsp file's entity lump. Every entity with a state machine is created through the plugin
// manager by its class name, bound to its class's conditions and actions, and updated
// N times (20, as in the seed); messages go straight to the receiver's state machine.
//
//   knights_demo MAP.gbsp --plugins DIR [--updates N]
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <memory>

#include "common/tool_common.h"
#include "gbsp/entity/plugin.h"
#include "gbsp/entity/runtime.h"
#include "gbsp/gbspfile/gbsp_format.h"

namespace {

using namespace gbsp;
using namespace gbsp::entity;
using namespace gbsp::tools;

struct Actor {
  uint32_t entity = kNone;
  ClassInstance object;
  const GbspBehaviour* behaviour = nullptr;
  std::unique_ptr<FsmInstance> machine;
};

class Demo {
 public:
  Demo(const EntityMap& map, const PluginManager& plugins) : map_(map) {
    host_.context = this;
    host_.log = [](void* context, uint32_t self, const char* text) { static_cast<Demo*>(context)->log(self, text); };
    host_.key = [](void* context, uint32_t entity, const char* key) {
      return static_cast<Demo*>(context)->key(entity, key);
    };
    host_.find_entity = [](void* context, const char* name) {
      const uint32_t index = static_cast<Demo*>(context)->map_.findEntity(name ? name : "");
      return index == kNone ? UINT32_MAX : index;
    };
    host_.send_message = [](void* context, uint32_t self, uint32_t receiver, const char* message) {
      return static_cast<Demo*>(context)->send(self, receiver, message ? message : "");
    };
    actorOf_.assign(map.entityCount(), kNone);
    actors_.reserve(map.entityCount());
    for (uint32_t e = 0; e < map.entityCount(); ++e) {
      const StateMachine* machine = map.stateMachineOf(e);
      if (!machine) continue;
      Actor& actor = actors_.emplace_back();
      actor.entity = e;
      actor.object = plugins.create(map.entity(e).classname);
      actor.behaviour = actor.object.info()->behaviour;
      if (!actor.behaviour) throwInputError("", 0, name(e), "class '" + map.entity(e).classname + "' has no behaviour");
      actor.machine = std::make_unique<FsmInstance>(*machine, bind(actor, *machine));
      actorOf_[e] = static_cast<uint32_t>(actors_.size() - 1);
    }
  }

  void run(int updates) {
    for (Actor& actor : actors_) actor.machine->start();
    for (int u = 1; u <= updates; ++u) {
      fmt::print("--- update {} ---\n", u);
      for (Actor& actor : actors_) actor.machine->update();
    }
  }

 private:
  FsmBindings bind(Actor& actor, const StateMachine& machine) {
    FsmBindings bindings;
    const GbspBehaviour* behaviour = actor.behaviour;
    void* object = actor.object.get();
    const uint32_t self = actor.entity;
    for (const std::string& condition : machine.conditions) {
      const int32_t id = behaviour->find_condition(condition.c_str());
      if (id < 0) continue;  // reported as unbound by FsmInstance
      bindings.condition(condition, [behaviour, object, id] { return behaviour->test_condition(object, id) != 0; });
    }
    for (const std::string& action : machine.actions) {
      const int32_t id = behaviour->find_action(action.c_str());
      if (id < 0) continue;
      bindings.action(action, [this, behaviour, object, id, self](const MessageEvent* message) {
        behaviour->run_action(object, id, &host_, self, message);
      });
    }
    return bindings;
  }

  std::string name(uint32_t e) const {
    const Entity& entity = map_.entity(e);
    return entity.name.empty() ? entity.classname : entity.name;
  }

  void log(uint32_t self, const char* text) {
    const uint32_t actor = self < actorOf_.size() ? actorOf_[self] : kNone;
    const std::string state = actor == kNone ? std::string("-") : actors_[actor].machine->currentStateName();
    fmt::print("{} [{}]: {}\n", self < map_.entityCount() ? name(self) : std::string("?"), state, text ? text : "");
  }

  const char* key(uint32_t entity, const char* wanted) const {
    if (entity >= map_.entityCount() || !wanted) return nullptr;
    for (const auto& [k, v] : map_.entity(entity).keys)
      if (k == wanted) return v.c_str();
    return nullptr;
  }

  int send(uint32_t self, uint32_t receiver, const std::string& messageName) {
    const Message* message = map_.lump().findMessage(messageName);
    if (!message || receiver >= actorOf_.size() || actorOf_[receiver] == kNone) return -1;
    const MessageEvent event{self, receiver, message->id};
    if (actors_[actorOf_[receiver]].machine->handleMessage(event)) return 1;
    fmt::print("Message could not be handled!\n");
    return 0;
  }

  const EntityMap& map_;
  GbspHost host_{};
  std::vector<Actor> actors_;
  std::vector<uint32_t> actorOf_;
};

}  // namespace

int main(int argc, char** argv) {
  std::string mapPath;
  std::string pluginFolder = ".";
  int updates = 20;
  CLI::App app{"knights_demo: the seed's knight and squire state machines, run from a compiled map", "knights_demo"};
  app.add_option("map", mapPath, "the compiled map (.gbsp)")->required();
  app.add_option("--plugins", pluginFolder, "folder of the plugins the map names (default: .)");
  app.add_option("--updates", updates, "how many times each entity is updated (default 20)")
      ->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    const int code = app.exit(error);
    return code == 0 ? kExitSuccess : kExitUsage;
  }
  return runGuarded("knights_demo", [&] {
    GbspFile file;
    const DecodeStatus status = readGbspFile(mapPath, file);
    if (!status.ok) throwInputError(mapPath, 0, "", status.message);
    const EntityMap map(file.entities ? std::move(*file.entities) : EntityLump{});
    PluginManager plugins;
    plugins.loadForMap(map.lump(), pluginFolder);
    {
      Demo demo(map, plugins);
      demo.run(updates);
    }
    return kExitSuccess;
  });
}
