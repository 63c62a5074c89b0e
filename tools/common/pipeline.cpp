#include "common/pipeline.h"

#include <fmt/format.h>
#include <openssl/evp.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <stdexcept>

#include "common/process.h"
#include "gbsp/io/file_io.h"

namespace gbsp::tools {

// ---- command line ---------------------------------------------------------------------

std::vector<std::string> makeStyleArguments(int argc, const char* const* argv) {
  std::vector<std::string> args;
  bool afterSeparator = false;
  for (int i = 0; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i == 0 || afterSeparator) {
      args.push_back(arg);
      continue;
    }
    if (arg == "--") afterSeparator = true;
    if (arg == "-MD") {
      args.push_back("--MD");
    } else if (arg.rfind("-MF", 0) == 0 || arg.rfind("-MT", 0) == 0) {
      args.push_back("-" + arg.substr(0, 3));
      if (arg.size() > 3) args.push_back(arg.substr(3));
    } else {
      args.push_back(arg);
    }
  }
  return args;
}

// ---- depfiles -------------------------------------------------------------------------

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

// ---- terminal -------------------------------------------------------------------------

bool stderrIsTerminal() { return ::isatty(STDERR_FILENO) == 1; }

bool stderrColor() {
  const char* noColor = std::getenv("NO_COLOR");
  if (noColor != nullptr && noColor[0] != '\0') return false;
  return stderrIsTerminal();
}

// ---- progress -------------------------------------------------------------------------

Progress::Progress(const char* tool, bool enabled)
    : tool_(tool), stageStart_(std::chrono::steady_clock::now()), start_(stageStart_) {
  if (!enabled || !stderrIsTerminal()) return;
  if (const char* text = std::getenv("GBSP_PROGRESS_DELAY")) {
    char* end = nullptr;
    const double seconds = std::strtod(text, &end);
    if (end != text && seconds >= 0.0) delay_ = std::chrono::duration<double>(seconds);
  }
  thread_ = std::thread([this] { run(); });
}

Progress::~Progress() { finish(); }

void Progress::stage(const std::string& name) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stage_ = name;
    stageStart_ = std::chrono::steady_clock::now();
    total_.store(0, std::memory_order_relaxed);
    done_.store(0, std::memory_order_relaxed);
  }
  wake_.notify_all();  // the first stage's line is drawn at once, not at the next tick
}

void Progress::update(uint64_t done, uint64_t total) {
  done_.store(done, std::memory_order_relaxed);
  total_.store(total, std::memory_order_relaxed);
}

void Progress::finish() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
  eraseStatusLine();
}

std::string Progress::formatLine(const std::string& tool, const std::string& stage, uint64_t done, uint64_t total,
                                 double elapsed, double secondsLeft, unsigned spinner) {
  static constexpr const char* kSpinner = "|/-\\";
  // Times with one fixed decimal, not formatNumber's shortest round trip: a status line that
  // redraws in place must keep its width, and a tenth of a second is all it needs to say.
  if (total == 0) return fmt::format("{}: {} {} {:.1f} s", tool, kSpinner[spinner % 4], stage, elapsed);
  const double fraction = std::clamp(double(done) / double(total), 0.0, 1.0);
  constexpr int kWidth = 20;
  const int filled = int(fraction * kWidth);
  std::string line = fmt::format("{}: {} [{}{}] {:3d}%  {:.1f} s", tool, stage, std::string(filled, '#'),
                                 std::string(kWidth - filled, '-'), int(fraction * 100.0), elapsed);
  if (secondsLeft >= 0.0) line += fmt::format(", about {:.0f} s left", std::ceil(secondsLeft));
  return line;
}

void Progress::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  // A zero delay draws at least once, however short the work (GBSP_PROGRESS_DELAY=0).
  if (delay_.count() > 0 && wake_.wait_for(lock, delay_, [this] { return stop_; })) return;
  // Nothing is drawn before the first stage is named (a line without a stage says nothing);
  // once one is, the line is drawn at least once, even when the work stops at once.
  bool drawn = false;
  for (unsigned tick = 0;; ++tick) {
    if (!stage_.empty()) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - stageStart_).count();
      const uint64_t total = total_.load(std::memory_order_relaxed);
      const uint64_t done = std::min(done_.load(std::memory_order_relaxed), total);
      // The time left at the stage's rate so far, once there is enough of it to go by.
      double left = -1.0;
      if (total > 0 && done > 0 && elapsed >= 1.0) left = elapsed * double(total - done) / double(done);
      drawStatusLine(formatLine(tool_, stage_, done, total, elapsed, left, tick));
      drawn = true;
    }
    if (stop_) break;
    wake_.wait_for(lock, std::chrono::milliseconds(100), [&] { return stop_ || (!drawn && !stage_.empty()); });
    if (stop_ && (drawn || stage_.empty())) break;
  }
}

// ---- -v -------------------------------------------------------------------------------

namespace {

bool givenOnCommandLine(const CLI::Option& option, int argc, const char* const* argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") break;
    if (arg.rfind("--", 0) == 0) {
      const std::string name =
          arg.substr(2, arg.find('=') == std::string::npos ? std::string::npos : arg.find('=') - 2);
      for (const std::string& l : option.get_lnames()) {
        if (l == name) return true;
      }
    } else if (arg.size() > 1 && arg[0] == '-') {
      // "-o value", "-ovalue" or grouped flags "-qv": the first letter always names an
      // option; later letters are taken as grouped flags (a value spelled with the same
      // letter can mislead this report, never the parse itself).
      for (const std::string& s : option.get_snames()) {
        if (arg.find(s, 1) != std::string::npos &&
            (arg[1] == s[0] || arg.find_first_of("=./0123456789") == std::string::npos))
          return true;
      }
    }
  }
  return false;
}

std::string joined(const std::vector<std::string>& values) {
  std::string out;
  for (const std::string& v : values) out += (out.empty() ? "" : ",") + v;
  return out;
}

}  // namespace

int reportParseError(const char* tool, const CLI::App& app, const CLI::ParseError& error) {
  if (error.get_exit_code() == 0) return app.exit(error) == 0 ? 0 : 2;  // --help, --version
  printStderr("{}: error: {}\nRun with --help for more information.\n", tool, error.what());
  return 2;
}

void printEffectiveOptions(const char* tool, const CLI::App& app, int argc, const char* const* argv) {
  printStderr("{}: effective options\n", tool);
  for (const CLI::Option* option : app.get_options()) {
    const std::string name = option->get_name(false, true);
    if (name == "--help" || name == "-h,--help" || name == "--version") continue;
    const std::string label = option->get_positional()       ? option->get_name()
                              : option->get_lnames().empty() ? "-" + option->get_snames().front()
                                                             : "--" + option->get_lnames().front();
    // Flags show as on/off (a flag takes no value, and a negated one stores the opposite).
    const bool flag = option->get_expected_max() == 0;
    std::string value;
    std::string source;
    if (option->count() > 0) {
      value = flag ? "on" : joined(option->results());
      const std::string env = option->get_envname();
      const char* envValue = env.empty() ? nullptr : std::getenv(env.c_str());
      if (option->get_positional() || givenOnCommandLine(*option, argc, argv) || envValue == nullptr) {
        source = "command line";
      } else {
        source = "environment (" + env + ")";
      }
    } else {
      value = flag ? "off" : option->get_default_str();
      if (value.empty()) value = "(none)";
      source = "default";
    }
    printStderr("  {:<24} {:<24} {}\n", label, value, source);
  }
}

// ---- provenance and canonical bytes ---------------------------------------------------

std::vector<uint8_t> canonicalBytes(const GbspFile& file) {
  std::vector<ExtraLump> kept;
  for (const ExtraLump& lump : file.extra) {
    if (lump.type != uint32_t(LumpType::Provenance)) kept.push_back(lump);
  }
  return encodeGbsp(file.tree, kept);
}

std::string sha256Hex(std::span<const uint8_t> bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr) != 1) {
    throw std::runtime_error("SHA-256: libcrypto's EVP_Digest failed");
  }
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) hex += fmt::format("{:02x}", digest[i]);
  return hex;
}

}  // namespace gbsp::tools
