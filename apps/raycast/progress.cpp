// The progress bar (progress.hpp).
#include "progress.hpp"

#include <fmt/format.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>

namespace raycast::cli {

bool ProgressBar::wanted(bool quiet) {
  if (quiet || isatty(STDERR_FILENO) == 0) return false;
  const char* term = std::getenv("TERM");
  return term == nullptr || std::strcmp(term, "dumb") != 0;
}

ProgressBar::ProgressBar(std::string label, bool enabled) : label_(std::move(label)), enabled_(enabled) {
  if (enabled_) drawer_ = std::thread([this] { draw_loop(); });
}

ProgressBar::~ProgressBar() {
  if (!enabled_) return;
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  drawer_.join();
}

std::function<void(double)> ProgressBar::callback() {
  if (!enabled_) return {};
  return [this](double f) { set(f); };
}

void ProgressBar::draw_loop() {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  std::unique_lock lock(mutex_);
  while (!wake_.wait_for(lock, std::chrono::milliseconds(100), [this] { return stop_; }))
    draw(std::chrono::duration<double>(Clock::now() - start).count());
  if (drawn_) {
    std::fputs("\r\033[K", stderr);  // the line cleared for what follows
    std::fflush(stderr);
  }
}

void ProgressBar::draw(double seconds) {
  const double f = done_.load(std::memory_order_relaxed) / kScale;
  winsize ws{};
  const int columns = ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 ? ws.ws_col : 80;
  // "label [#####.....]  42%  1:05 left": the bar takes what the rest leaves, 10 to 40 cells.
  std::string left;
  if (f > 0.01 && seconds > 0.3) {
    const long remaining = std::lround(seconds * (1 - f) / f);
    left = remaining >= 3600
               ? fmt::format("  {}:{:02}:{:02} left", remaining / 3600, remaining / 60 % 60, remaining % 60)
               : fmt::format("  {}:{:02} left", remaining / 60, remaining % 60);
  }
  // The bar's width stays put when the time left appears ("  12:34 left" or longer).
  const int fixed =
      static_cast<int>(label_.size()) + 3 + 6 + static_cast<int>(std::max<size_t>(left.size(), 14)) + 1;
  const int width = std::max(10, std::min(40, columns - fixed));
  const int filled = static_cast<int>(f * width);
  const std::string line = fmt::format("\r{} [{}{}] {:3.0f}%{}\033[K", label_, std::string(filled, '#'),
                                       std::string(width - filled, '.'), f * 100, left);
  std::fputs(line.c_str(), stderr);
  std::fflush(stderr);
  drawn_ = true;
}

}  // namespace raycast::cli
