// The sample plugin: the knight and the squire of the seed's state machine demo as plugin
// classes (gbsp_plugin_abi.h). Each class keeps its needs (fatigue, hunger, thirst, ...) and
// answers the conditions and runs the actions that the map's state machines name; the state
// machines themselves (states, rows, message handlers) come from the compiled map.
#include <cstdio>
#include <cstring>
#include <string>

#include "gbsp/entity/gbsp_plugin_abi.h"

namespace {

void say(const GbspHost* host, uint32_t self, const std::string& text) { host->log(host->context, self, text.c_str()); }

int32_t indexOf(const char* const* names, int32_t count, const char* name) {
  for (int32_t i = 0; i < count; ++i)
    if (std::strcmp(names[i], name) == 0) return i;
  return -1;
}

// ---- the knight ---------------------------------------------------------------------------
struct Knight {
  int fatigue = 3;
  int hunger = 2;
  int thirst = 1;
  int skill = 0;
  int time = 0;         // updates lived, counted by every execute action
  int enemyHealth = 0;  // an enemy shows up at time 12
  bool armed = false;
};

enum KnightCondition { kTired, kRested, kHungry, kThirsty, kEnemyNear, kArmed, kKnightConditionCount };
const char* const kKnightConditions[] = {"tired", "rested", "hungry", "thirsty", "enemyNear", "armed"};

enum KnightAction {
  kSitDown,
  kRest,
  kEat,
  kDrink,
  kTrain,
  kFight,
  kAskForWeapons,
  kTakeWeapons,
  kPutAwayWeapons,
  kKnightActionCount
};
const char* const kKnightActions[] = {"sitDown", "rest",          "eat",         "drink",         "train",
                                      "fight",   "askForWeapons", "takeWeapons", "putAwayWeapons"};

int32_t knightFindCondition(const char* name) { return indexOf(kKnightConditions, kKnightConditionCount, name); }
int32_t knightFindAction(const char* name) { return indexOf(kKnightActions, kKnightActionCount, name); }

int knightTest(const void* instance, int32_t condition) {
  const Knight& k = *static_cast<const Knight*>(instance);
  switch (condition) {
    case kTired:
      return k.fatigue >= 6;
    case kRested:
      return k.fatigue == 0;
    case kHungry:
      return k.hunger >= 4;
    case kThirsty:
      return k.thirst >= 4;
    case kEnemyNear:
      return k.enemyHealth > 0;
    case kArmed:
      return k.armed;
    default:
      return 0;
  }
}

void knightTick(Knight& k) {
  ++k.time;
  if (k.time == 12) k.enemyHealth = 3;
}

void knightRun(void* instance, int32_t action, const GbspHost* host, uint32_t self, const GbspMessage*) {
  Knight& k = *static_cast<Knight*>(instance);
  char line[160];
  switch (action) {
    case kSitDown:
      say(host, self, "sits down by the fire");
      break;
    case kRest:
      knightTick(k);
      k.fatigue = k.fatigue > 3 ? k.fatigue - 3 : 0;
      k.hunger += 1;
      std::snprintf(line, sizeof line, "rests (fatigue %d, hunger %d, thirst %d)", k.fatigue, k.hunger, k.thirst);
      say(host, self, line);
      break;
    case kEat:
      knightTick(k);
      k.hunger = 0;
      k.thirst += 1;
      say(host, self, "eats a loaf of bread and a roast chicken");
      break;
    case kDrink:
      knightTick(k);
      k.thirst = 0;
      say(host, self, "drinks a jug of water");
      break;
    case kTrain:
      knightTick(k);
      k.fatigue += 2;
      k.hunger += 1;
      k.thirst += 2;
      k.skill += 1;
      std::snprintf(line, sizeof line, "trains with the sword (skill %d, fatigue %d)", k.skill, k.fatigue);
      say(host, self, line);
      break;
    case kFight:
      knightTick(k);
      k.fatigue += 3;
      k.thirst += 2;
      k.enemyHealth -= k.armed ? 2 : 1;
      if (k.enemyHealth < 0) k.enemyHealth = 0;
      std::snprintf(line, sizeof line, "fights the enemy (enemy health %d, fatigue %d)", k.enemyHealth, k.fatigue);
      say(host, self, line);
      if (k.enemyHealth == 0) say(host, self, "the enemy flees");
      break;
    case kAskForWeapons: {
      const char* squireName = host->key(host->context, self, "squire");
      if (!squireName) {
        say(host, self, "has no squire to ask for weapons");
        break;
      }
      std::snprintf(line, sizeof line, "calls: \"%s, my weapons!\"", squireName);
      say(host, self, line);
      const uint32_t squire = host->find_entity(host->context, squireName);
      if (host->send_message(host->context, self, squire, "AskForWeapons") != 1) say(host, self, "gets no answer");
      break;
    }
    case kTakeWeapons:
      k.armed = true;
      say(host, self, "takes the sword and the shield");
      break;
    case kPutAwayWeapons:
      k.armed = false;
      say(host, self, "puts the weapons away");
      break;
    default:
      break;
  }
}

// ---- the squire ---------------------------------------------------------------------------
struct Squire {
  int hunger = 0;
  int thirst = 2;
  int weaponsGiven = 0;
};

enum SquireCondition { kSquireHungry, kSquireThirsty, kSquireConditionCount };
const char* const kSquireConditions[] = {"hungry", "thirsty"};

enum SquireAction { kPassTime, kIdle, kSquireEat, kSquireDrink, kGiveWeapons, kSquireActionCount };
const char* const kSquireActions[] = {"passTime", "idle", "eat", "drink", "giveWeapons"};

int32_t squireFindCondition(const char* name) { return indexOf(kSquireConditions, kSquireConditionCount, name); }
int32_t squireFindAction(const char* name) { return indexOf(kSquireActions, kSquireActionCount, name); }

int squireTest(const void* instance, int32_t condition) {
  const Squire& s = *static_cast<const Squire*>(instance);
  switch (condition) {
    case kSquireHungry:
      return s.hunger >= 6;
    case kSquireThirsty:
      return s.thirst >= 5;
    default:
      return 0;
  }
}

void squireRun(void* instance, int32_t action, const GbspHost* host, uint32_t self, const GbspMessage* message) {
  Squire& s = *static_cast<Squire*>(instance);
  switch (action) {
    case kPassTime:
      s.hunger += 1;
      s.thirst += 1;
      break;
    case kIdle:
      say(host, self, "rests under a tree");
      break;
    case kSquireEat:
      s.hunger = 0;
      say(host, self, "eats some cheese");
      break;
    case kSquireDrink:
      s.thirst = 0;
      say(host, self, "drinks from the well");
      break;
    case kGiveWeapons: {
      s.weaponsGiven += 1;
      char line[96];
      std::snprintf(line, sizeof line, "brings the weapons to his knight (time no. %d)", s.weaponsGiven);
      say(host, self, line);
      if (message) host->send_message(host->context, self, message->sender, "WeaponsGiven");
      break;
    }
    default:
      break;
  }
}

template <typename T>
void* newInstance() {
  return new T();
}
template <typename T>
void deleteInstance(void* instance) {
  delete static_cast<T*>(instance);
}

const GbspBehaviour kKnightBehaviour = {knightFindCondition, knightFindAction, knightTest, knightRun};
const GbspBehaviour kSquireBehaviour = {squireFindCondition, squireFindAction, squireTest, squireRun};

const GbspClassInfo kClasses[] = {
    {"Knight", "Knight", "A knight who rests, eats, drinks, trains and fights", GBSP_SUPER_ENTITY, 1,
     newInstance<Knight>, deleteInstance<Knight>, &kKnightBehaviour, nullptr},
    {"Squire", "Squire", "The knight's squire: rests, eats, drinks and brings the weapons", GBSP_SUPER_ENTITY, 1,
     newInstance<Squire>, deleteInstance<Squire>, &kSquireBehaviour, nullptr},
};

const GbspPluginInfo kPlugin = {GBSP_PLUGIN_ABI_VERSION,
                                "Knights",
                                "The knight and squire of the state machine demo",
                                "(C) the gbsp authors; free to use",
                                1,
                                "ENTITY_PACKAGE",
                                2,
                                kClasses,
                                nullptr};

}  // namespace

extern "C" GBSP_PLUGIN_EXPORT const GbspPluginInfo* gbsp_plugin_info(void) { return &kPlugin; }
