#include "common/depfile.h"

#include <set>
#include <string>
#include <vector>

#include "gbsp/io/file_io.h"

namespace gbsp::tools {

namespace {

std::string escapeDepfilePath(const std::string& path) {
  std::string out;
  for (char c : path) {
    if (c == ' ' || c == '#' || c == '\\') out += '\\';
    if (c == '$') out += '$';
    out += c;
  }
  return out;
}

}  // namespace

std::string formatDepfile(const std::string& target, const std::vector<std::string>& inputs) {
  std::vector<std::string> unique;
  std::set<std::string> seen;
  for (const std::string& input : inputs) {
    if (seen.insert(input).second) unique.push_back(input);
  }
  std::string text = escapeDepfilePath(target) + ":";
  for (const std::string& input : unique) text += " \\\n  " + escapeDepfilePath(input);
  text += "\n";
  for (const std::string& input : unique) text += "\n" + escapeDepfilePath(input) + ":\n";
  return text;
}

std::string depfilePath(const std::string& target, const std::string& explicitPath) {
  return explicitPath.empty() ? target + ".d" : explicitPath;
}

void writeDepfile(const std::string& path, const std::string& target, const std::vector<std::string>& inputs) {
  writeFileAtomically(path, formatDepfile(target, inputs));
}

}  // namespace gbsp::tools
