// The tools' command lines: make-style -MD/-MF arguments, parse errors and their exit code,
// and -v (the effective options and where each value came from).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace gbsp::tools {

// The compiler-style -MD and -MF are spelled --MD and --MF for the parser (it takes one
// letter after a single dash): this rewrites "-MD", "-MF path" and "-MFpath" and keeps every
// other argument as it is. argv[0] is kept.
std::vector<std::string> makeStyleArguments(int argc, const char* const* argv);

// Prints every option of `app` (after parsing) with its effective value and its source —
// "command line", "environment (NAME)" or "default" — one per line on stderr.
void printEffectiveOptions(const char* tool, const CLI::App& app, int argc, const char* const* argv);

// A command-line parse result: --help and --version print on stdout and give exit 0; any
// other parse error prints `TOOL: error: MESSAGE` and a pointer to --help on stderr and
// gives the usage exit code (docs/exit-codes.md: every non-zero exit has an error line).
int reportParseError(const char* tool, const CLI::App& app, const CLI::ParseError& error);

}  // namespace gbsp::tools
