// bspinfo --entities and --fsm NAME: the entity lump as the canonical manifest JSON, or one of
// its state machines as Graphviz DOT (docs/entities.md); and the lump for the other outputs.
#pragma once

#include <string>

#include "bspinfo/bspinfo_options.h"
#include "gbsp/gbspfile/gbsp_format.h"

namespace gbsp::tools {

// The text --entities or --fsm prints (an unknown state machine is bad input).
std::string runEntities(const BspinfoOptions& options, const GbspFile& file);

}  // namespace gbsp::tools
