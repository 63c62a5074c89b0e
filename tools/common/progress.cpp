#include "common/progress.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "common/process.h"
#include "common/terminal.h"

namespace gbsp::tools {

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

}  // namespace gbsp::tools
