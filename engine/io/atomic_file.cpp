#include "engine/io/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "engine/io/output_path.hpp"
#include "engine/io/temp_files.hpp"

namespace engine {

namespace fs = std::filesystem;

namespace {

bool write_all(int fd, std::string_view content) {
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

void write_stream(const OutputTarget& t, std::string_view content) {
  if (t.kind == OutputKind::standard_output) {
    if (!write_all(STDOUT_FILENO, content))
      throw OutputError(t.path.string() + ": cannot write to standard output (" + std::strerror(errno) + ")");
    return;
  }
  // Never O_CREAT or O_TRUNC; O_NONBLOCK so that the open itself never waits (a terminal line),
  // then blocking writes. Only character devices get here (classify_output refuses FIFOs).
  const int fd = ::open(t.path.c_str(), O_WRONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw OutputError(t.path.string() + ": cannot open for writing (" + std::strerror(errno) + ")");
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISCHR(st.st_mode)) {
    ::close(fd);
    throw OutputError(t.path.string() + ": is no longer a character device; refusing to write into it");
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  const bool ok = write_all(fd, content);
  const int err = errno;
  ::close(fd);
  if (!ok) throw OutputError(t.path.string() + ": write failed (" + std::strerror(err) + ")");
}

// A temporary beside the target, registered for removal on signals while it exists.
class Temporary {
 public:
  explicit Temporary(const fs::path& target) {
    static std::atomic<unsigned long> counter{0};
    path_ = temporary_path(target, std::to_string(counter++));
    slot_ = register_temp_file(path_);
  }
  ~Temporary() {
    if (!renamed_) ::unlink(path_.c_str());
    unregister_temp_file(slot_);
  }
  Temporary(const Temporary&) = delete;
  Temporary& operator=(const Temporary&) = delete;
  const fs::path& path() const { return path_; }
  // Writes the content; false on failure (errno set).
  bool write(std::string_view content) {
    const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) return false;
    bool ok = write_all(fd, content);
    const int err = errno;
    if (::close(fd) != 0) ok = false;
    if (!ok) errno = err;
    return ok;
  }
  void rename_to(const fs::path& target) {
    if (::rename(path_.c_str(), target.c_str()) != 0)
      throw std::runtime_error(target.string() + ": cannot write the file (" + std::strerror(errno) + ")");
    renamed_ = true;
  }

 private:
  fs::path path_;
  int slot_ = -1;
  bool renamed_ = false;
};

void prepare_folder(const fs::path& target) {
  if (!target.has_parent_path()) return;
  std::error_code ec;
  fs::create_directories(target.parent_path(), ec);
  if (ec) throw std::runtime_error(target.string() + ": cannot create its folder (" + ec.message() + ")");
}

}  // namespace

void write_file_atomically(const fs::path& path, std::string_view content, bool through_symlink) {
  if (!through_symlink) refuse_symlink(path);
  const OutputTarget t = classify_output(path);
  if (t.kind != OutputKind::file) return write_stream(t, content);
  prepare_folder(t.resolved);
  Temporary tmp(t.resolved);
  if (!tmp.write(content))
    throw std::runtime_error(path.string() + ": cannot write the file (" + std::strerror(errno) + ")");
  tmp.rename_to(t.resolved);
}

OutputSet::~OutputSet() = default;

void OutputSet::add(const fs::path& path, std::string content) { pending_.push_back({path, std::move(content)}); }

void OutputSet::commit() {
  std::vector<OutputTarget> targets;
  for (const auto& p : pending_) targets.push_back(classify_output(p.path));
  std::vector<std::unique_ptr<Temporary>> temps(pending_.size());
  for (std::size_t i = 0; i < pending_.size(); ++i) {
    if (targets[i].kind != OutputKind::file) continue;
    prepare_folder(targets[i].resolved);
    temps[i] = std::make_unique<Temporary>(targets[i].resolved);
    if (!temps[i]->write(pending_[i].content))
      throw std::runtime_error(pending_[i].path.string() + ": cannot write the file (" + std::strerror(errno) + ")");
  }
  // Every file is complete: put them in place, then write the streams.
  for (std::size_t i = 0; i < pending_.size(); ++i)
    if (temps[i]) temps[i]->rename_to(targets[i].resolved);
  for (std::size_t i = 0; i < pending_.size(); ++i)
    if (!temps[i]) write_stream(targets[i], pending_[i].content);
  pending_.clear();
}

}  // namespace engine
