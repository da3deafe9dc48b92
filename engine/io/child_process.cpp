#include "engine/io/child_process.hpp"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <thread>
#include <cstring>
#include <stdexcept>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace engine {

ChildResult run_child(const ChildProcess& child) {
  if (child.argv.empty() || child.argv[0].empty()) throw std::invalid_argument("run_child: empty argument vector");
  // Everything the child needs is prepared before fork: after it only async-signal-safe calls.
  std::vector<char*> argv;
  for (const auto& a : child.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const std::string cwd = child.working_directory.string();
  const std::string out = child.stdout_file ? child.stdout_file->string() : std::string();
  const std::string err = child.stderr_file ? child.stderr_file->string() : std::string();
  // The child reports a failed chdir/open/exec through this pipe (closed on a successful exec).
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) return {false, -1, 0, std::string("pipe: ") + std::strerror(errno)};
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(report[0]);
    ::close(report[1]);
    return {false, -1, 0, std::string("fork: ") + std::strerror(e)};
  }
  if (pid == 0) {
    auto fail = [&](int step) {
      const int e[2] = {step, errno};
      [[maybe_unused]] const ssize_t n = ::write(report[1], e, sizeof e);
      ::_exit(127);
    };
    if (child.null_stdin) {
      const int fd = ::open("/dev/null", O_RDONLY);
      if (fd < 0 || ::dup2(fd, 0) < 0) fail(0);
      ::close(fd);
    }
    if (!out.empty()) {
      const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd < 0 || ::dup2(fd, 1) < 0) fail(1);
      ::close(fd);
    }
    if (!err.empty()) {
      const int fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd < 0 || ::dup2(fd, 2) < 0) fail(2);
      ::close(fd);
    }
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) fail(3);
    ::execvp(argv[0], argv.data());
    fail(4);
  }
  ::close(report[1]);
  int failure[2] = {0, 0};
  ssize_t got;
  do got = ::read(report[0], failure, sizeof failure);
  while (got < 0 && errno == EINTR);
  ::close(report[0]);
  int status = 0;
  bool timed_out = false;
  if (child.timeout_seconds > 0) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(child.timeout_seconds);
    for (;;) {
      const pid_t done = ::waitpid(pid, &status, WNOHANG);
      if (done == pid || (done < 0 && errno != EINTR)) break;
      if (std::chrono::steady_clock::now() >= deadline) {
        ::kill(pid, SIGKILL);
        timed_out = true;
        while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
        }
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  } else {
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  ChildResult r;
  r.timed_out = timed_out;
  if (got == static_cast<ssize_t>(sizeof failure)) {
    static const char* steps[] = {"cannot open /dev/null", "cannot open the output file", "cannot open the error file",
                                  "cannot change to the working directory", "cannot run the program"};
    r.error = child.argv[0] + ": " + steps[failure[0] >= 0 && failure[0] < 5 ? failure[0] : 4] + " (" +
              std::strerror(failure[1]) + ")";
    return r;
  }
  r.started = true;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}

}  // namespace engine
