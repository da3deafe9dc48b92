#include "experiments/progress.hpp"

#include <cstdio>
#include <iomanip>
#include <sstream>

#include <unistd.h>

namespace experiments {

std::string format_duration(double seconds) {
  if (!(seconds >= 0.0) || seconds > 1e8) return "?";
  const long s = static_cast<long>(seconds + 0.5);
  std::ostringstream out;
  if (s >= 3600) out << s / 3600 << "h" << std::setw(2) << std::setfill('0') << (s / 60) % 60 << "m";
  else if (s >= 60) out << s / 60 << "m" << std::setw(2) << std::setfill('0') << s % 60 << "s";
  else out << s << "s";
  return out.str();
}

Progress::Progress(std::string label, std::size_t total, std::ostream& out, int terminal)
    : label_(std::move(label)), total_(total), out_(out),
      terminal_(terminal < 0 ? ::isatty(STDERR_FILENO) == 1 : terminal == 1),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {}

Progress::~Progress() { finish(); }

void Progress::set_total(std::size_t total) {
  std::lock_guard lock(mutex_);
  total_ = total;
}

void Progress::update(std::size_t done) {
  std::lock_guard lock(mutex_);
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_draw_).count();
  // A terminal bar redraws at most 10 times a second; plain lines every 10 s.
  if (since >= (terminal_ ? 0.1 : 10.0)) {
    last_draw_ = now;
    draw(false);
  }
}

void Progress::add(std::size_t finished) {
  std::size_t done;
  {
    std::lock_guard lock(mutex_);
    done = done_ + finished;
  }
  update(done);
}

void Progress::finish() {
  std::lock_guard lock(mutex_);
  if (finished_) return;
  finished_ = true;
  draw(true);
}

void Progress::draw(bool final) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fraction = total_ ? static_cast<double>(done_) / static_cast<double>(total_) : 1.0;
  const double eta = done_ ? elapsed * (1.0 - fraction) / fraction : -1.0;
  std::ostringstream line;
  line << label_ << " ";
  if (terminal_) {
    constexpr int width = 30;
    const int filled = static_cast<int>(fraction * width);
    line << "[" << std::string(static_cast<std::size_t>(filled), '#') << std::string(static_cast<std::size_t>(width - filled), '.')
         << "] ";
  }
  line << done_ << "/" << total_ << "  elapsed " << format_duration(elapsed);
  if (!final) line << "  left ~" << (eta < 0 ? std::string("?") : format_duration(eta));
  if (terminal_) {
    out_ << "\r" << line.str() << "\033[K" << (final ? "\n" : "") << std::flush;
  } else {
    out_ << line.str() << "\n" << std::flush;
  }
}

}  // namespace experiments
