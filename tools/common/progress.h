// The progress line on stderr for work longer than about a second (docs/cli.md).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

namespace gbsp::tools {

// A one-line status on stderr, redrawn in place: the stage, and once the stage reports how
// far it is, a bar with the percentage and an estimate of the time left
// ("bspc: building tree [#########-----------]  45%  12.3 s, about 15 s left"). It appears
// only when `enabled` and stderr is a terminal, and only once the work has lasted longer
// than the delay (1 s; GBSP_PROGRESS_DELAY overrides it, in seconds). Any message printed
// meanwhile erases it first (process.h); the line is erased when the work ends.
class Progress {
 public:
  Progress(const char* tool, bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // The stage shown from now on ("reading", "building tree", ...); its fraction is unknown
  // until the first update.
  void stage(const std::string& name);
  // `done` of `total` of the stage's work. Thread-safe and cheap: call it as often as needed.
  void update(uint64_t done, uint64_t total);
  // Stops and erases the line (also done by the destructor).
  void finish();
  bool active() const { return thread_.joinable(); }

  // The line drawn for `stage` at `elapsed` seconds into the stage with `done` of `total`
  // (total 0: unknown), `spinner` the tick; `secondsLeft` < 0 when there is no estimate yet.
  static std::string formatLine(const std::string& tool, const std::string& stage, uint64_t done, uint64_t total,
                                double elapsed, double secondsLeft, unsigned spinner);

 private:
  void run();

  std::string tool_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::string stage_;
  std::chrono::steady_clock::time_point stageStart_;
  std::atomic<uint64_t> done_{0};
  std::atomic<uint64_t> total_{0};
  bool stop_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::duration<double> delay_{1.0};
  std::thread thread_;
};

}  // namespace gbsp::tools
