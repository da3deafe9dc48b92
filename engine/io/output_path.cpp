#include "engine/io/output_path.hpp"

#include "engine/io/temp_files.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace engine {

namespace fs = std::filesystem;

namespace {

std::string label(const fs::path& path, std::string_view what) {
  return what.empty() ? path.string() : std::string(what) + " " + path.string();
}

const char* describe_mode(mode_t m) {
  if (S_ISDIR(m)) return "is a directory";
  if (S_ISSOCK(m)) return "is a socket";
  if (S_ISFIFO(m)) return "is a FIFO (named pipe)";
  if (S_ISBLK(m)) return "is a block device";
  return "is not a regular file";
}

fs::path normalized(const fs::path& p) {
  std::error_code ec;
  fs::path abs = fs::absolute(p, ec);
  if (ec) abs = p;
  fs::path canon = fs::weakly_canonical(abs, ec);
  return (ec ? abs : canon).lexically_normal();
}

// The files the running command reads (protect_input): never a result's path or target.
struct Protected {
  std::string what;
  fs::path path;
  dev_t dev = 0;
  ino_t ino = 0;
  bool exists = false;
};
std::mutex protected_mutex;
std::vector<Protected>& protected_inputs() {
  static std::vector<Protected> inputs;
  return inputs;
}

void refuse_protected(const fs::path& path, const fs::path& resolved) {
  std::lock_guard lock(protected_mutex);
  if (protected_inputs().empty()) return;
  struct stat st {};
  const bool exists = ::stat(resolved.c_str(), &st) == 0;
  const fs::path norm = exists ? fs::path() : normalized(resolved);
  for (const auto& in : protected_inputs()) {
    // The input as it is now (an inode freed since is not the input any more).
    struct stat now {};
    const bool in_exists = ::stat(in.path.c_str(), &now) == 0;
    const bool same = exists ? in_exists && now.st_dev == st.st_dev && now.st_ino == st.st_ino
                             : !in_exists && normalized(in.path) == norm;
    if (same)
      throw OutputError(path.string() + (path == resolved ? "" : " (-> " + resolved.string() + ")") + " is the input " +
                        (in.what.empty() ? "" : in.what + " ") + in.path.string() + "; refusing to overwrite an input");
  }
}

}  // namespace

void protect_input(const fs::path& path, std::string_view what) {
  Protected p{std::string(what), path};
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    p.exists = true;
    p.dev = st.st_dev;
    p.ino = st.st_ino;
  }
  std::lock_guard lock(protected_mutex);
  protected_inputs().push_back(std::move(p));
}

std::string protected_input_of(const fs::path& path) {
  try {
    refuse_protected(path, path);
  } catch (const OutputError& e) {
    return e.what();
  }
  return {};
}

void clear_protected_inputs() {
  std::lock_guard lock(protected_mutex);
  protected_inputs().clear();
}

OutputTarget classify_output(const fs::path& path) {
  OutputTarget t{path, path, OutputKind::file};
  const std::string s = path.string();
  if (s.empty()) throw OutputError("an empty output path");
  if (s == "-" || s == "/dev/stdout" || s == "/proc/self/fd/1" || s == "/dev/fd/1") {
    t.kind = OutputKind::standard_output;
    return t;
  }
  struct stat st {};
  if (::stat(s.c_str(), &st) == 0) {
    if (S_ISREG(st.st_mode)) {
      std::error_code ec;
      if (fs::is_symlink(fs::symlink_status(path, ec))) t.resolved = fs::canonical(path, ec);
      if (ec) t.resolved = path;
      refuse_protected(path, t.resolved);
      return t;
    }
    if (S_ISCHR(st.st_mode)) {
      t.kind = OutputKind::stream;
      return t;
    }
    // A FIFO or socket: opening one for writing blocks until a reader comes (or forever), and a
    // reader would see a stream, not a file. Standard output is "-".
    if (S_ISFIFO(st.st_mode))
      throw OutputError(s + ": is a FIFO (named pipe); a result is a file, never written into a pipe (use - for standard output)");
    throw OutputError(s + ": " + describe_mode(st.st_mode) + "; refusing to replace it with a result file");
  }
  // Absent, or a dangling symlink: a dangling link is written through to its target path.
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(path, ec))) {
    fs::path target = fs::read_symlink(path, ec);
    if (!ec) t.resolved = target.is_absolute() ? target : path.parent_path() / target;
  }
  refuse_protected(path, t.resolved);
  return t;
}

void refuse_symlink(const fs::path& path, std::string_view what) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return;  // absent
  const std::string name = label(path, what);
  if (S_ISLNK(st.st_mode))
    throw OutputError(name + ": is a symbolic link; the files of an output folder are the program's own, it never writes through a link (remove it)");
  if (!S_ISREG(st.st_mode))
    throw OutputError(name + ": " + describe_mode(st.st_mode) + "; refusing to replace it with a result file");
}

OutputTarget check_output(const fs::path& path, std::string_view what) {
  OutputTarget t;
  try {
    t = classify_output(path);
  } catch (const OutputError& e) {
    throw OutputError(what.empty() ? std::string(e.what()) : std::string(what) + " " + e.what());
  }
  if (t.kind == OutputKind::standard_output) return t;
  if (t.kind == OutputKind::stream) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);  // never blocks
    if (fd < 0)
      throw OutputError(label(path, what) + ": cannot be written (" + std::strerror(errno) + ")");
    if (fd >= 0) ::close(fd);
    return t;
  }
  if (const std::string name = t.resolved.filename().string(); name.size() > kMaxFileName)
    throw OutputError(label(path, what) + ": the file name has " + std::to_string(name.size()) + " bytes, more than the " +
                      std::to_string(kMaxFileName) + " a file name may have");
  // The folder the file goes into, or its nearest existing ancestor.
  fs::path dir = t.resolved.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  fs::path probe_dir = dir;
  while (!fs::exists(probe_dir, ec) && probe_dir.has_parent_path() && probe_dir != probe_dir.parent_path())
    probe_dir = probe_dir.parent_path();
  if (!fs::is_directory(probe_dir, ec))
    throw OutputError(label(path, what) + ": cannot be created: " + probe_dir.string() + " is not a directory");
  if (::access(probe_dir.c_str(), W_OK | X_OK) != 0)
    throw OutputError(label(path, what) + ": cannot be created in " + probe_dir.string() + " (" + std::strerror(errno) +
                      ")");
  if (probe_dir == dir) {
    static std::atomic<unsigned long> counter{0};
    const fs::path probe = temporary_path(t.resolved, "probe" + std::to_string(counter++));
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0)
      throw OutputError(label(path, what) + ": cannot be created (" + std::strerror(errno) + ")");
    ::close(fd);
    ::unlink(probe.c_str());
  }
  return t;
}

bool same_file(const fs::path& a, const fs::path& b) {
  struct stat sa {}, sb {};
  const bool ea = ::stat(a.c_str(), &sa) == 0, eb = ::stat(b.c_str(), &sb) == 0;
  if (ea && eb) return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  if (ea != eb) return false;
  return normalized(a) == normalized(b);
}

void check_outputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
  std::vector<OutputTarget> targets;
  for (const auto& o : outputs) targets.push_back(check_output(o.path, o.what));
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (targets[i].kind != OutputKind::file) continue;
    for (const auto& in : inputs)
      if (same_file(outputs[i].path, in.path))
        throw OutputError(outputs[i].what + " " + outputs[i].path.string() + " is also the input " + in.what + " " +
                          in.path.string() + "; refusing to overwrite an input");
    for (std::size_t j = 0; j < i; ++j)
      if (targets[j].kind == OutputKind::file && same_file(outputs[i].path, outputs[j].path))
        throw OutputError(outputs[j].what + " " + outputs[j].path.string() + " and " + outputs[i].what + " " +
                          outputs[i].path.string() + " are the same file");
  }
  // The inputs stay protected while the command runs: a write that would replace one (through
  // a symlink created meanwhile) is refused at write time too.
  for (const auto& in : inputs) protect_input(in.path, in.what);
}

}  // namespace engine
