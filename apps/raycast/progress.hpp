// A progress bar with the time left, on stderr when it is a terminal.
//
// Workers report the fraction done through set() (one relaxed atomic store:
// no lock, no allocation); one thread of the bar's own draws it at most ten
// times a second, and the destructor clears the line. Nothing is drawn when
// stderr is not a terminal or --quiet (or --json) was given, and nothing
// for a job that ends within the first tenth of a second.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace raycast::cli {

class ProgressBar {
 public:
  /// `label` starts the line ("render"). `enabled`: see wanted().
  ProgressBar(std::string label, bool enabled);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// True when a bar should be drawn: stderr is a terminal and not `quiet`.
  static bool wanted(bool quiet);

  /// The fraction done (0 to 1), from any thread.
  void set(double fraction) noexcept {
    const double f = fraction < 0 ? 0 : fraction > 1 ? 1 : fraction;
    done_.store(static_cast<uint32_t>(f * kScale), std::memory_order_relaxed);
  }
  /// For the library's progress callbacks (RenderOptions::progress, ...):
  /// calls set(); empty when the bar is disabled, so the library skips it.
  std::function<void(double)> callback();

  bool enabled() const { return enabled_; }

 private:
  static constexpr double kScale = 1e6;
  void draw_loop();
  void draw(double seconds);

  std::string label_;
  bool enabled_;
  std::atomic<uint32_t> done_{0};
  bool drawn_ = false;  // drawer thread only
  std::mutex mutex_;    // for the drawer's sleep, never taken by workers
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread drawer_;
};

}  // namespace raycast::cli
