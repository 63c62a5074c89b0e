/* The gbsp plugin C ABI, version 1: what a plugin shared library exports so that bspc can
 * read its descriptors and a game's PluginManager can create its classes by name.
 *
 * It follows the plugin system of the seed document (PluginInfo, PluginClassInfo, an exported
 * entry point the manager looks up after loading the library), in plain C so that any
 * compiler can build a plugin and no C++ object crosses the library boundary.
 *
 * A plugin:
 *   1. defines one GbspClassInfo per class it hosts (class_name is the class's unique id
 *      across all plugins of a map; version in 1..65535; super_class_id one of GBSP_SUPER_*),
 *   2. defines one GbspPluginInfo listing them, with abi_version = GBSP_PLUGIN_ABI_VERSION,
 *   3. exports `const GbspPluginInfo* gbsp_plugin_info(void)` (GBSP_PLUGIN_ENTRY_NAME)
 *      returning a pointer to it; the data must stay valid while the library is loaded.
 * All strings are NUL-terminated UTF-8; NULL stands for "". The host never writes to them.
 *
 * Classes that drive entities with a state machine fill `behaviour`: the host asks once,
 * by name, for the id of every condition and action the map's state machine names, then
 * calls test_condition / run_action with those ids on every update. Actions receive a
 * GbspHost for logging and sending messages to other entities.
 */
#ifndef GBSP_PLUGIN_ABI_H
#define GBSP_PLUGIN_ABI_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GBSP_PLUGIN_ABI_VERSION 1u
#define GBSP_PLUGIN_ENTRY_NAME "gbsp_plugin_info"

#if defined(_WIN32)
#define GBSP_PLUGIN_EXPORT __declspec(dllexport)
#else
#define GBSP_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

/* Super class ids: the base class a plugin class derives from. */
enum {
  GBSP_SUPER_ENTITY = 1,
  GBSP_SUPER_EDITOR = 2,
  GBSP_SUPER_UTILITY = 3,
  GBSP_SUPER_RENDERER = 4,
  GBSP_SUPER_SOUND = 5,
  GBSP_SUPER_INPUT = 6,
  GBSP_SUPER_PROVIDER = 7
};

/* A message being handled: entity indices of the map and the message's integer id. */
typedef struct GbspMessage {
  uint32_t sender;
  uint32_t receiver;
  int32_t id;
} GbspMessage;

/* Services the host offers to actions. `context` is the host's; pass it back unchanged. */
typedef struct GbspHost {
  void* context;
  /* Prints one line of the game's transcript on behalf of entity `self`. */
  void (*log)(void* context, uint32_t self, const char* text);
  /* The value of key `key` of entity `entity`, or NULL when it has none. */
  const char* (*key)(void* context, uint32_t entity, const char* key);
  /* The index of the entity named `name`, or UINT32_MAX. */
  uint32_t (*find_entity)(void* context, const char* name);
  /* Sends message `message_name` from entity `self` to entity `receiver`, delivered at once.
   * Returns 1 when the receiver handled it, 0 when it did not, -1 when the receiver or the
   * message is unknown. */
  int (*send_message)(void* context, uint32_t self, uint32_t receiver, const char* message_name);
} GbspHost;

/* How a class's instances answer a state machine's conditions and run its actions. */
typedef struct GbspBehaviour {
  /* The id (>= 0) of a condition or action name, or -1 when the class does not know it. */
  int32_t (*find_condition)(const char* name);
  int32_t (*find_action)(const char* name);
  /* Non-zero when condition `condition` holds for `instance`. Must not change the instance. */
  int (*test_condition)(const void* instance, int32_t condition);
  /* Runs action `action`; `message` is the message being handled, or NULL. */
  void (*run_action)(void* instance, int32_t action, const GbspHost* host, uint32_t self, const GbspMessage* message);
} GbspBehaviour;

/* The seed's PluginClassInfo. */
typedef struct GbspClassInfo {
  const char* class_name; /* unique id, as the class is named in its source */
  const char* title;
  const char* description;
  int32_t super_class_id;      /* GBSP_SUPER_* */
  int32_t version;             /* 1..65535 */
  void* (*new_instance)(void); /* NULL when the class cannot be instantiated */
  void (*delete_instance)(void* instance);
  const GbspBehaviour* behaviour; /* NULL when the class drives no state machine */
  void* user_data;
} GbspClassInfo;

/* The seed's PluginInfo. */
typedef struct GbspPluginInfo {
  uint32_t abi_version; /* GBSP_PLUGIN_ABI_VERSION */
  const char* title;
  const char* description;
  const char* copyright;
  int32_t version;          /* 1..65535 */
  const char* package_name; /* a grouping, e.g. "ENTITY_PACKAGE" */
  int32_t class_count;
  const GbspClassInfo* classes;
  void* user_data;
} GbspPluginInfo;

typedef const GbspPluginInfo* (*GbspPluginEntry)(void);

#ifdef __cplusplus
}
#endif

#endif /* GBSP_PLUGIN_ABI_H */
