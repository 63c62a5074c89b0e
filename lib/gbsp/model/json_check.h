// A linear pre-scan of JSON text, run before any JSON library sees it (manifests, OBJ entity
// comments, glTF documents and their extras; docs/exit-codes.md "Limits"):
//   - nesting of arrays and objects deeper than a limit (nlohmann's serializer and
//     destructor recurse: 100,000 levels overflow the stack);
//   - numbers beyond the range of a double ("1e400"), which nlohmann reports as an
//     out_of_range exception without a position.
// Either is reported with its line and column (1-based; column in bytes). No recursion, no
// allocation beyond one number's text: safe for any input.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

namespace gbsp {

// The nesting limit for manifests and entity comments (glTF uses the same, gltf_security.h).
inline constexpr size_t kMaxJsonNesting = 64;

struct JsonTextProblem {
  uint32_t line = 1;
  uint32_t column = 1;
  std::string message;
  // "line L, column C: message"
  std::string format() const {
    return "line " + std::to_string(line) + ", column " + std::to_string(column) + ": " + message;
  }
};

inline std::optional<JsonTextProblem> checkJsonText(std::string_view text, size_t maxDepth = kMaxJsonNesting) {
  size_t depth = 0;
  uint32_t line = 1;
  size_t lineStart = 0;
  bool inString = false;
  auto at = [&](size_t i, std::string message) {
    return JsonTextProblem{line, static_cast<uint32_t>(i - lineStart + 1), std::move(message)};
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      lineStart = i + 1;
      continue;
    }
    if (inString) {
      if (c == '\\')
        ++i;  // the escaped character (never a newline in valid JSON)
      else if (c == '"')
        inString = false;
      continue;
    }
    if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      if (++depth > maxDepth) {
        return at(i, "JSON nesting is more than " + std::to_string(maxDepth) + " levels deep (the limit)");
      }
    } else if (c == ']' || c == '}') {
      if (depth > 0) --depth;
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      size_t end = i + 1;
      while (end < text.size()) {
        const char d = text[end];
        if ((d >= '0' && d <= '9') || d == '.' || d == 'e' || d == 'E' || d == '+' || d == '-')
          ++end;
        else
          break;
      }
      const std::string number(text.substr(i, end - i));
      // Only an exponent or a very long mantissa can leave the range of a double.
      if (number.find_first_of("eE") != std::string::npos || number.size() > 300) {
        errno = 0;
        char* stop = nullptr;
        const double value = std::strtod(number.c_str(), &stop);
        if (stop != number.c_str() && std::isinf(value)) {
          return at(i, "number " + number + " is beyond the range of a double (largest magnitude about 1.8e308)");
        }
      }
      i = end - 1;
    }
  }
  return std::nullopt;
}

}  // namespace gbsp
