#include "map/diagnostics.h"

#include <algorithm>

#include "map/map.h"

namespace gbsp {

std::string Diagnostic::format() const {
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line != 0) out += ":" + std::to_string(line);
    out += ": ";
  }
  if (!place.empty()) out += place + ": ";
  out += message;
  return out;
}

void Diagnostics::warn(std::string file, uint32_t line, std::string place, std::string message) {
  list_.push_back(Diagnostic{Severity::Warning, std::move(file), line, std::move(place), std::move(message)});
}

size_t Diagnostics::warningCount() const {
  return static_cast<size_t>(std::count_if(list_.begin(), list_.end(),
                                           [](const Diagnostic& d) { return d.severity == Severity::Warning; }));
}

size_t Diagnostics::errorCount() const { return list_.size() - warningCount(); }

void throwInputError(const std::string& file, uint32_t line, const std::string& place, const std::string& message) {
  throw Error(ErrorKind::BadInput, Diagnostic{Severity::Error, file, line, place, message});
}

uint32_t Map::internMaterial(const std::string& name) {
  auto [it, added] = materialIndex.try_emplace(name, static_cast<uint32_t>(materials.size()));
  if (added) materials.push_back(name);
  return it->second;
}

size_t Map::faceCount() const {
  size_t count = 0;
  for (const Brush& brush : brushes) count += brush.faces.size();
  return count;
}

}  // namespace gbsp
