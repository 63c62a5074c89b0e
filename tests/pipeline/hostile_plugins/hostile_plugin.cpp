// Plugins that misbehave, one per HOSTILE_KIND (tests/pipeline/hardening.sh): bspc reads
// plugin descriptors in a probe process, so none of them may crash, hang or fool the compiler.
#include <unistd.h>

#include "gbsp/entity/gbsp_plugin_abi.h"

namespace {
const GbspClassInfo kClasses[] = {
    {"Lamp", "Lamp", "A lamp", GBSP_SUPER_ENTITY, 1, nullptr, nullptr, nullptr, nullptr},
};
#if HOSTILE_KIND == 4
// Invalid UTF-8 in the title: a lone continuation byte and a truncated sequence.
const GbspPluginInfo kPlugin = {
    GBSP_PLUGIN_ABI_VERSION, "Lamp \x80\xe2\x82", "", "", 1, "ENTITY_PACKAGE", 1, kClasses, nullptr};
#else
const GbspPluginInfo kPlugin = {GBSP_PLUGIN_ABI_VERSION, "Lamp", "", "", 1, "ENTITY_PACKAGE", 1, kClasses, nullptr};
#endif
}  // namespace

#if HOSTILE_KIND == 1
// A data symbol by the entry point's name: "calling" it would jump into data.
extern "C" GBSP_PLUGIN_EXPORT const GbspPluginInfo gbsp_plugin_info = kPlugin;
#elif HOSTILE_KIND == 2
// Crashes when asked (a write through a null pointer).
extern "C" GBSP_PLUGIN_EXPORT const GbspPluginInfo* gbsp_plugin_info(void) {
  volatile int* nowhere = nullptr;
  *nowhere = 1;
  return &kPlugin;
}
#elif HOSTILE_KIND == 3
// Never answers.
extern "C" GBSP_PLUGIN_EXPORT const GbspPluginInfo* gbsp_plugin_info(void) {
  for (;;) ::pause();
  return &kPlugin;
}
#else
extern "C" GBSP_PLUGIN_EXPORT const GbspPluginInfo* gbsp_plugin_info(void) { return &kPlugin; }
#endif
