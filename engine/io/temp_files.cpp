#include "engine/io/temp_files.hpp"

#include <array>
#include <atomic>
#include <csignal>
#include <cstring>
#include <mutex>

#include <unistd.h>

namespace engine {

namespace {

// A fixed table that an async-signal handler can walk: a slot's path is written before its
// state becomes 1 (in use) and is left alone until it is released.
constexpr int kSlots = 256;
constexpr std::size_t kPathMax = 4096;
struct Slot {
  std::atomic<int> state{0};  // 0 free, 2 being filled, 1 in use
  char path[kPathMax];
};
std::array<Slot, kSlots> slots;

void handle_signal(int sig) {
  for (auto& s : slots)
    if (s.state.load() == 1) ::unlink(s.path);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void install_handlers() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    ::sigaction(sig, nullptr, &old);
    if (old.sa_handler == SIG_IGN) continue;  // e.g. nohup: keep ignoring
    struct sigaction sa {};
    sa.sa_handler = handle_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    ::sigaction(sig, &sa, nullptr);
  }
}

}  // namespace

void install_temp_file_signal_handlers() { install_handlers(); }

int register_temp_file(const std::filesystem::path& path) {
  static std::once_flag once;
  std::call_once(once, install_handlers);
  const std::string p = path.string();
  if (p.size() + 1 > kPathMax) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (slots[static_cast<std::size_t>(i)].state.compare_exchange_strong(expected, 2)) {
      std::memcpy(slots[static_cast<std::size_t>(i)].path, p.c_str(), p.size() + 1);
      slots[static_cast<std::size_t>(i)].state.store(1);
      return i;
    }
  }
  return -1;
}

void unregister_temp_file(int slot) {
  if (slot >= 0 && slot < kSlots) slots[static_cast<std::size_t>(slot)].state.store(0);
}

void remove_registered_temp_files() {
  for (auto& s : slots)
    if (s.state.load() == 1) ::unlink(s.path);
}

int registered_temp_file_count() {
  int n = 0;
  for (auto& s : slots) n += s.state.load() == 1;
  return n;
}

std::filesystem::path temporary_path(const std::filesystem::path& target, const std::string& tag) {
  const std::string suffix = ".tmp." + std::to_string(::getpid()) + "." + tag;
  std::string name = target.filename().string();
  if (name.size() + suffix.size() > kMaxFileName) {
    name.resize(kMaxFileName > suffix.size() ? kMaxFileName - suffix.size() : 0);
    // Not in the middle of a UTF-8 sequence.
    while (!name.empty() && (static_cast<unsigned char>(name.back()) & 0xC0) == 0x80) name.pop_back();
    if (!name.empty() && static_cast<unsigned char>(name.back()) >= 0xC0) name.pop_back();
  }
  return target.parent_path() / (name + suffix);
}

}  // namespace engine
