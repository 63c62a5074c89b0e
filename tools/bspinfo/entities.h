// bspinfo --entities and --fsm NAME: the entity lump as the canonical manifest JSON, or one of
// its state machines as Graphviz DOT (docs/entities.md); and the lump for the other outputs.
#pragma once

#include <string>

#include "bspinfo/bspinfo_options.h"
#include "gbsp/entity/entity_lump.h"
#include "gbsp/gbspfile/gbsp_format.h"

namespace gbsp::tools {

// The file's entity lump (empty when it has none); a damaged lump is bad input.
entity::EntityLump decodeEntities(const BspinfoOptions& options, const GbspFile& file);

// The text --entities or --fsm prints (an unknown state machine is bad input).
std::string runEntities(const BspinfoOptions& options, const GbspFile& file);

}  // namespace gbsp::tools
