// Printing a decoded entity lump: the canonical manifest (JSON that compiles back to the same
// lump bytes) and a state machine as a Graphviz DOT graph.
#pragma once

#include <string>

#include "gbsp/entity/entity_model.h"

namespace gbsp::entity {

// The canonical manifest: members in a fixed order, optional members omitted when they hold
// their default, conditions in canonical text (condition.h), state machines listed at the top
// level and named by the entities that use them. Indented by one space, ending in a newline.
std::string canonicalManifest(const EntityLump& lump);

// `machine` as a DOT digraph: states as boxes labelled with their actions, final states with a
// double border, the global state as a note, rows as solid edges labelled with their
// condition, message handlers that change state as dashed edges labelled with the message.
std::string stateMachineDot(const EntityLump& lump, const StateMachine& machine);

}  // namespace gbsp::entity
