// Whether stderr is a terminal, and whether to colour it (NO_COLOR respected).
#pragma once

namespace gbsp::tools {

bool stderrIsTerminal();
// Colour on stderr: only on a terminal, and never when NO_COLOR is set to a non-empty value.
bool stderrColor();

}  // namespace gbsp::tools
