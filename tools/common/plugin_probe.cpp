#include "common/plugin_probe.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <cstring>

#include "gbsp/model/diagnostics.h"

namespace gbsp::tools {

namespace {

constexpr size_t kMaxProbeOutput = 64u << 20;  // descriptors are small; a flood is refused

bool writeAll(int fd, const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += size_t(n);
  }
  return true;
}

double timeLimitSeconds() {
  if (const char* text = std::getenv("GBSP_PLUGIN_TIMEOUT")) {
    char* end = nullptr;
    const double seconds = std::strtod(text, &end);
    if (end != text && seconds > 0.0 && seconds < 86400.0) return seconds;
  }
  return 10.0;
}

std::string signalName(int signal) {
  const char* name = ::strsignal(signal);
  return "signal " + std::to_string(signal) + (name ? std::string(" (") + name + ")" : std::string());
}

}  // namespace

int runPluginProbe(const std::string& path) {
  // The descriptors alone go to stdout; whatever the plugin prints on stdout would corrupt
  // them, so stdout is moved aside before the library is loaded.
  const int out = ::dup(STDOUT_FILENO);
  if (out < 0) return 1;
  ::dup2(STDERR_FILENO, STDOUT_FILENO);
  std::string reply;
  int status = 0;
  try {
    reply = entity::encodePluginInfoData(entity::readPluginInfoData(path));
  } catch (const Error& error) {
    reply =
        std::string("error ") + (error.kind() == ErrorKind::Io ? "io" : "input") + "\n" + error.diagnostic().message;
    status = 3;
  } catch (const std::exception& error) {
    reply = std::string("error input\n") + error.what();
    status = 3;
  }
  writeAll(out, reply);
  ::close(out);
  // No destructors of the plugin's (already unloaded) or anybody's statics: just leave.
  std::fflush(nullptr);
  ::_exit(status);
}

entity::PluginDescriptor probePluginLibrary(const std::string& path) {
  entity::requirePluginFile(path);
  auto fail = [&](const std::string& message) -> entity::PluginDescriptor { throwInputError(path, 0, "", message); };
  char self[PATH_MAX + 1] = {};
  const ssize_t selfLength = ::readlink("/proc/self/exe", self, PATH_MAX);
  if (selfLength <= 0)
    throw Error(ErrorKind::Io,
                Diagnostic{Severity::Error, path, 0, "", "cannot find this program to probe the plugin"});
  self[selfLength] = '\0';

  int pipeFds[2];
  if (::pipe2(pipeFds, O_CLOEXEC) != 0) {
    throw Error(ErrorKind::Io,
                Diagnostic{Severity::Error, path, 0, "", std::string("cannot probe: ") + std::strerror(errno)});
  }
  const pid_t child = ::fork();
  if (child < 0) {
    const int saved = errno;
    ::close(pipeFds[0]);
    ::close(pipeFds[1]);
    throw Error(ErrorKind::Io,
                Diagnostic{Severity::Error, path, 0, "", std::string("cannot probe: ") + std::strerror(saved)});
  }
  if (child == 0) {
    // The child: stdout is the pipe; everything else as the parent's (stderr for the plugin).
    ::dup2(pipeFds[1], STDOUT_FILENO);
    const int devNull = ::open("/dev/null", O_RDONLY);
    if (devNull >= 0) ::dup2(devNull, STDIN_FILENO);
    // The interrupt keys reach the whole process group; the child ends with them too.
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    const char* argv[] = {self, kProbePluginArgument, path.c_str(), nullptr};
    ::execv(self, const_cast<char* const*>(argv));
    ::_exit(127);
  }
  ::close(pipeFds[1]);

  std::string reply;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeLimitSeconds());
  bool timedOut = false, flooded = false;
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timedOut = true;
      break;
    }
    pollfd wait{pipeFds[0], POLLIN, 0};
    const int ready = ::poll(&wait, 1, int(std::min<long long>(left.count(), INT_MAX)));
    if (ready < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (ready == 0) continue;
    char buffer[65536];
    const ssize_t got = ::read(pipeFds[0], buffer, sizeof buffer);
    if (got < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (got == 0) break;
    reply.append(buffer, size_t(got));
    if (reply.size() > kMaxProbeOutput) {
      flooded = true;
      break;
    }
  }
  ::close(pipeFds[0]);
  if (timedOut || flooded) ::kill(child, SIGKILL);
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  const std::string seconds = formatNumber(timeLimitSeconds());
  if (timedOut)
    return fail("the plugin did not answer within " + seconds +
                " s while its descriptors were read (it hangs?); it was stopped");
  if (flooded) return fail("the plugin's probe wrote more than 64 MiB; it was stopped");
  if (WIFSIGNALED(status)) {
    return fail("the plugin crashed while its descriptors were read (" + signalName(WTERMSIG(status)) + ")");
  }
  if (reply.rfind("error ", 0) == 0) {
    const size_t newline = reply.find('\n');
    const std::string kind = reply.substr(6, newline == std::string::npos ? std::string::npos : newline - 6);
    const std::string message = newline == std::string::npos ? std::string() : reply.substr(newline + 1);
    if (kind == "io") throw Error(ErrorKind::Io, Diagnostic{Severity::Error, path, 0, "", message});
    return fail(message);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return fail("the plugin's probe ended with exit status " +
                std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + " before it reported its descriptors");
  }
  entity::PluginInfoData data;
  std::string problem;
  if (!entity::decodePluginInfoData(reply, data, problem)) return fail("the plugin's probe gave " + problem);
  return entity::describePlugin(data, path);
}

}  // namespace gbsp::tools
