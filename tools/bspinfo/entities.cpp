#include "bspinfo/entities.h"

#include "common/tool_common.h"
#include "gbsp/entity/canonical.h"

namespace gbsp::tools {

std::string runEntities(const BspinfoOptions& options, const GbspFile& file) {
  const entity::EntityLump lump = file.entities.value_or(entity::EntityLump{});
  if (options.fsm.empty()) return entity::canonicalManifest(lump);
  const uint32_t index = lump.findStateMachine(options.fsm);
  if (index == entity::kNone) {
    std::string names;
    for (const entity::StateMachine& m : lump.stateMachines) names += (names.empty() ? "" : ", ") + m.name;
    throwInputError(options.input, 0, "",
                    "no state machine named '" + options.fsm +
                        "' (the map has: " + (names.empty() ? std::string("none") : names) + ")");
  }
  return entity::stateMachineDot(lump, lump.stateMachines[index]);
}

}  // namespace gbsp::tools
