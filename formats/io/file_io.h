// File access for the readers and writers. Writes are atomic: the bytes go to a temporary
// file in the destination's folder, are flushed to disk, then renamed over the destination,
// so a failed or interrupted run never leaves a partial file and never harms an existing one.
// SIGINT, SIGTERM and SIGHUP are held back while the temporary file exists and delivered
// once it is renamed or removed.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace gbsp {

// Throw Error(Io) naming the path and the system's reason.
std::string readFileText(const std::string& path);
std::vector<uint8_t> readFileBytes(const std::string& path);
void writeFileAtomically(const std::string& path, std::span<const uint8_t> bytes);
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace gbsp
