#pragma once
// Progress line for long runs on stderr: step, simulated time, rate and ETA, at most every
// `interval_s` seconds of wall time.
#include <chrono>
#include <cstdio>

namespace sfrcdem::observe {

class Progress {
 public:
  explicit Progress(bool enabled = true, double interval_s = 2.0) : enabled_(enabled), interval_(interval_s) {}

  // `already_done`: steps done before this start (a resumed run), left out of the rate and ETA.
  void start(std::size_t total_steps, std::size_t already_done = 0) {
    total_ = total_steps;
    first_ = already_done;
    begin_ = last_ = std::chrono::steady_clock::now();
  }
  void update(std::size_t done, double sim_time) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_).count() < interval_ && done != total_) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - begin_).count();
    const double rate = elapsed > 0 && done > first_ ? static_cast<double>(done - first_) / elapsed : 0.0;
    const double eta = rate > 0 && total_ > done ? static_cast<double>(total_ - done) / rate : 0.0;
    std::fprintf(stderr, "step %zu/%zu  t = %.6g s  %.3g steps/s  ETA %.0f s\n", done, total_, sim_time, rate, eta);
  }

 private:
  bool enabled_;
  double interval_;
  std::size_t total_ = 0;
  std::size_t first_ = 0;
  std::chrono::steady_clock::time_point begin_, last_;
};

}  // namespace sfrcdem::observe
