// Make/Ninja dependency files listing every input that was read (-MD, -MF; docs/cli.md).
#pragma once

#include <string>
#include <vector>

namespace gbsp::tools {

// A Makefile fragment "target: input1 input2 ..." followed by one empty rule per input (so
// deleting an input makes Make rebuild instead of failing). Spaces, '#' and '\' in paths are
// escaped with '\', '$' as "$$"; duplicates are dropped, first occurrence kept.
std::string formatDepfile(const std::string& target, const std::vector<std::string>& inputs);

// The depfile path for -MD: `explicitPath` when given (-MF), else target + ".d".
std::string depfilePath(const std::string& target, const std::string& explicitPath);

// Writes the depfile atomically (Error(Io) on failure).
void writeDepfile(const std::string& path, const std::string& target, const std::vector<std::string>& inputs);

}  // namespace gbsp::tools
