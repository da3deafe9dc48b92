#pragma once
// Progress of a long job: a bar with done/total, elapsed time and an estimate of the time
// left when the output is a terminal; plain periodic lines otherwise (logs, CI). Wall-clock
// time is used only for display, never for results.
#include <chrono>
#include <cstddef>
#include <mutex>
#include <ostream>
#include <string>

namespace experiments {

class Progress {
 public:
  // `out` is typically std::cerr; `terminal` forces the mode (default: isatty(stderr)).
  Progress(std::string label, std::size_t total, std::ostream& out, int terminal = -1);
  ~Progress();
  // Thread-safe; `done` is the new count of finished items.
  void update(std::size_t done);
  void add(std::size_t finished = 1);
  void finish();
  void set_total(std::size_t total);

 private:
  void draw(bool final);
  std::string label_;
  std::size_t total_, done_ = 0;
  std::ostream& out_;
  bool terminal_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mutex_;
};

std::string format_duration(double seconds);

}  // namespace experiments
