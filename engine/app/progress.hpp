#pragma once
// A progress bar on stderr for long commands (cohorts, training, replay):
// redrawn in place on a terminal, one plain line per update step otherwise so
// that logs stay readable.
//   epoch  12/100 [#####...............]  loss 0.0123  val 1.23 mm  eta 4m12s

#include <cstdio>
#include <string>
#include <unistd.h>

namespace bws::app {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label, int log_every = 10)
      : label_(std::move(label)), tty_(::isatty(STDERR_FILENO) != 0), log_every_(log_every) {}
  ~ProgressBar() { finish(); }

  void update(int done, int total, const std::string& detail = "", double remaining_s = -1) {
    if (total <= 0) return;
    const bool last = done >= total;
    if (!tty_ && !last && done % log_every_ != 0) return;
    const int width = 20, filled = static_cast<int>(static_cast<long>(width) * done / total);
    std::string bar(static_cast<size_t>(filled), '#');
    bar.resize(width, '.');
    std::string eta;
    if (remaining_s >= 0) {
      const long s = static_cast<long>(remaining_s + 0.5);
      eta = "  eta " + (s >= 60 ? std::to_string(s / 60) + "m" : std::string()) + std::to_string(s % 60) + "s";
    }
    std::fprintf(stderr, "%s%s %*d/%d [%s]  %s%s%s", tty_ ? "\r" : "", label_.c_str(),
                 static_cast<int>(std::to_string(total).size()), done, total, bar.c_str(), detail.c_str(),
                 eta.c_str(), tty_ ? "\033[K" : "\n");
    std::fflush(stderr);
    drawn_ = true;
  }

  void finish() {
    if (tty_ && drawn_) std::fputc('\n', stderr);
    drawn_ = false;
  }

 private:
  std::string label_;
  bool tty_;
  int log_every_;
  bool drawn_ = false;
};

}  // namespace bws::app
