#include "gbsp/model/diagnostics.h"

#include <charconv>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "gbsp/model/map.h"

namespace gbsp {

std::string Diagnostic::format() const {
  std::string out;
  if (!file.empty()) {
    out += file;
    if (line != 0) out += ":" + std::to_string(line);
    if (line != 0 && column != 0) out += ":" + std::to_string(column);
    out += ": ";
  }
  if (!place.empty()) out += place + ": ";
  out += message;
  return out;
}

std::string formatNumber(double value) {
  if (value == 0.0) value = 0.0;  // -0 prints as 0
  char buffer[64];                // ample for any double in its shortest form
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, value);
  return error == std::errc() ? std::string(buffer, end) : std::string("nan");
}

void Diagnostics::warn(std::string file, uint32_t line, std::string place, std::string message) {
  add(Diagnostic{Severity::Warning, std::move(file), line, std::move(place), std::move(message)});
}

void Diagnostics::add(Diagnostic diagnostic) {
  list_.push_back(std::move(diagnostic));
  if (listener_) listener_(list_.back());
}

size_t Diagnostics::warningCount() const {
  return static_cast<size_t>(
      std::count_if(list_.begin(), list_.end(), [](const Diagnostic& d) { return d.severity == Severity::Warning; }));
}

void throwInputError(const std::string& file, uint32_t line, const std::string& place, const std::string& message) {
  throw Error(ErrorKind::BadInput, Diagnostic{Severity::Error, file, line, place, message});
}

uint32_t Map::internMaterial(const std::string& name) {
  auto [it, added] = materialIndex.try_emplace(name, static_cast<uint32_t>(materials.size()));
  if (added) materials.push_back(name);
  return it->second;
}

const std::string* MapEntity::find(std::string_view key) const {
  for (const auto& [name, value] : keyValues) {
    if (name == key) return &value;
  }
  return nullptr;
}

void setKeyValue(std::vector<std::pair<std::string, std::string>>& keyValues, std::string_view key, std::string value) {
  for (auto& [name, old] : keyValues) {
    if (name != key) continue;
    old = std::move(value);
    return;
  }
  keyValues.emplace_back(std::string(key), std::move(value));
}

void MapEntity::set(std::string_view key, std::string value) { setKeyValue(keyValues, key, std::move(value)); }

std::optional<Vec3> parseOriginValue(const std::string& value) {
  double xyz[3];
  int consumed = 0;
  if (std::sscanf(value.c_str(), "%lf %lf %lf%n", &xyz[0], &xyz[1], &xyz[2], &consumed) != 3 ||
      static_cast<size_t>(consumed) != value.size() || !std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) ||
      !std::isfinite(xyz[2])) {
    return std::nullopt;
  }
  auto clean = [](double v) { return v == 0.0 ? 0.0 : v; };
  return Vec3{clean(xyz[0]), clean(xyz[1]), clean(xyz[2])};
}

size_t Map::faceCount() const {
  size_t count = 0;
  for (const Brush& brush : brushes) count += brush.faces.size();
  return count;
}

std::string printableExcerpt(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < text.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (text.size() > 40) out += "...";
  return out;
}

bool showsFloat32Rounding(float value) {
  // The lowest 8 of the 23 stored mantissa bits: zero for every integer below 2^16 and every
  // multiple of 1/256 below 2^7; set in most values rounded from real numbers.
  if ((std::bit_cast<uint32_t>(value) & 0xFFu) == 0) return false;
  // A multiple of 1/8 (an integer, a Quake grid position) at any magnitude is not taken for
  // rounding. value * 8 is exact in double.
  const double eighths = static_cast<double>(value) * 8.0;
  return eighths != std::floor(eighths);
}

bool hasFloat32RoundedCoordinates(const Map& map) {
  if (map.float32Rounded) return true;
  bool anyRounded = false;
  for (const Brush& brush : map.brushes) {
    for (const Face& face : brush.faces) {
      for (const Vertex& v : face.vertices) {
        for (const double x : {v.position.x, v.position.y, v.position.z}) {
          if (!std::isfinite(x)) continue;
          if (std::abs(x) > 3.4028234663852886e38) return false;
          // Through a volatile: GCC 12's SLP vectorizer at -O3 drops a double → float → double
          // round trip of neighbouring values (the comparison below would always hold).
          volatile float narrowed = static_cast<float>(x);
          const float single = narrowed;
          if (static_cast<double>(single) != x) return false;
          anyRounded = anyRounded || showsFloat32Rounding(single);
        }
      }
    }
  }
  return anyRounded;
}

Tolerance mapTolerance(const Map& map) {
  double maxAbs = 0.0;
  for (const Brush& brush : map.brushes) {
    for (const Face& face : brush.faces) {
      for (const Vertex& v : face.vertices) {
        if (!isFinite(v.position)) continue;
        maxAbs = std::max({maxAbs, std::abs(v.position.x), std::abs(v.position.y), std::abs(v.position.z)});
      }
    }
  }
  return Tolerance::forExtent(maxAbs, hasFloat32RoundedCoordinates(map));
}

}  // namespace gbsp
