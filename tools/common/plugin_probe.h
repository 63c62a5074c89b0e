// Plugin descriptors are read in a child process (docs/entities.md, docs/exit-codes.md): the
// tool runs itself again in probe mode (`bspc --probe-plugin LIB`, not for users), which
// loads the library, copies its descriptors and prints them as data; the tool reads that
// data within a time limit and checks it with the library (entity::describePlugin). A plugin
// that crashes (a data symbol for gbsp_plugin_info, a bad pointer), hangs or exits in its
// constructors gives a clear error, exit 3, and costs the tool nothing; nothing is written.
#pragma once

#include <string>

#include "gbsp/entity/plugin.h"

namespace gbsp::tools {

// The probe mode's argument, checked by main before parsing options.
inline constexpr const char* kProbePluginArgument = "--probe-plugin";

// The probe process: loads `path`, writes its descriptors (entity::encodePluginInfoData) or
// "error KIND\nMESSAGE" on stdout; returns the exit status.
int runPluginProbe(const std::string& path);

// Runs the probe on `path` in a child process and returns the checked descriptors. Throws
// Error(Io) for a missing or non-regular file, Error(BadInput) for a library that is no
// plugin, crashes, or does not answer within the time limit (10 s; GBSP_PLUGIN_TIMEOUT
// overrides it, in seconds).
entity::PluginDescriptor probePluginLibrary(const std::string& path);

}  // namespace gbsp::tools
