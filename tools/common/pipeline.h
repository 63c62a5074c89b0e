// What makes the tools good citizens of build pipelines (docs/cli.md):
//   depfiles      Make/Ninja dependency files listing every input that was read (-MD, -MF)
//   terminal      colour and progress only when stderr is a terminal, NO_COLOR respected
//   progress      a status line on stderr for work longer than about a second
//   -v            the effective options and where each value came from
//   provenance    tool version and options in their own lump, skipped by canonical hashing
//   canonical     the bytes of a .gbsp file without its provenance, and their SHA-256
//
// One file per concern in tools/common/: command_line.h (-MD/-MF arguments, parse errors, -v),
// depfile.h, terminal.h, progress.h and canonical.h; this header includes them all.
#pragma once

#include "common/canonical.h"
#include "common/command_line.h"
#include "common/depfile.h"
#include "common/progress.h"
#include "common/terminal.h"
