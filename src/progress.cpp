#include "hjzones/progress.hpp"

#include <csignal>
#include <cstdio>

#include <fmt/format.h>
#include <unistd.h>

namespace hjzones {

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)),
      active_(enabled && isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

ProgressBar::~ProgressBar() {
  finish();
}

void ProgressBar::update(const StepInfo& info) {
  if (!active_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_ < std::chrono::milliseconds(100) && info.time < info.horizon) return;
  last_ = now;
  drawn_ = true;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double frac = info.horizon > 0 ? info.time / info.horizon : 1.0;
  const double eta = frac > 0 ? elapsed * (1 - frac) / frac : 0.0;
  constexpr int width = 30;
  const int filled = static_cast<int>(frac * width + 0.5);
  fmt::print(stderr, "\r{} [{:<{}}] s = {:.3f}/{:.3f}  steps {}  {:.1f}s elapsed  ETA {:.1f}s ",
             label_, std::string(filled, '#'), width, info.time, info.horizon, info.steps, elapsed,
             eta);
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (active_ && drawn_) fmt::print(stderr, "\n");
  drawn_ = false;
}

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_sigint(int) {
  if (g_stop.load()) {
    std::signal(SIGINT, SIG_DFL);
    std::raise(SIGINT);
  }
  g_stop.store(true);
}
}  // namespace

const std::atomic<bool>* install_interrupt_handler() {
  std::signal(SIGINT, on_sigint);
  return &g_stop;
}

}  // namespace hjzones
