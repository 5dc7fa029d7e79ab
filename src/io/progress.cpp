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
std::atomic<int> g_signal{0};
extern "C" void on_stop_signal(int sig) {
  if (g_stop.load()) {  // the second one: terminate now, as the signal's default does
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
  g_signal.store(sig);
  g_stop.store(true);
}
}  // namespace

const std::atomic<bool>* install_interrupt_handler() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  // A read or write under way (an HDF5 file being opened) goes on after the handler instead of
  // failing with EINTR: the stop is the flag's, polled where work can stop.
  sa.sa_flags = SA_RESTART;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM}) sigaction(sig, &sa, nullptr);
  return &g_stop;
}

int interrupt_signal() {
  return g_signal.load();
}

std::string indented(const std::string& report) {
  std::string out = "  ";
  for (char c : report) out += c == '\n' ? std::string("\n  ") : std::string(1, c);
  return out;
}

}  // namespace hjzones
