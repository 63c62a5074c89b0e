#include "common/command_line.h"

#include <cstdlib>
#include <string>
#include <vector>

#include "common/process.h"

namespace gbsp::tools {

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

}  // namespace gbsp::tools
