// Class 1: writing a result never destroys something that is not a result.
#include <csignal>
#include <thread>

#include <catch2/catch.hpp>
#include <fcntl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include "engine/io/atomic_file.hpp"
#include "engine/io/output_path.hpp"
#include "engine/io/temp_files.hpp"
#include "safety_helpers.hpp"

using namespace safety;

namespace {
std::size_t temporaries_in(const fs::path& dir) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().find(".tmp.") != std::string::npos;
  return n;
}
}  // namespace

TEST_CASE("writing to /dev/null writes through and keeps the device node", "[safety][outputs]") {
  engine::write_file_atomically("/dev/null", "hello\n");
  struct stat st {};
  REQUIRE(::stat("/dev/null", &st) == 0);
  CHECK(S_ISCHR(st.st_mode));
  CHECK(engine::classify_output("/dev/null").kind == engine::OutputKind::stream);
}

TEST_CASE("dash (-) and /dev/stdout mean standard output", "[safety][outputs]") {
  CHECK(engine::classify_output("-").kind == engine::OutputKind::standard_output);
  CHECK(engine::classify_output("/dev/stdout").kind == engine::OutputKind::standard_output);
  const Run r = macdec({"collect", "-K", "1", "--threads", "1", "--out", "-"});
  REQUIRE(r.code == 0);
  CHECK(r.out.rfind("{\"agents\"", 0) == 0);  // the dataset header on standard output
  CHECK_FALSE(fs::exists(fs::path(MACDEC_SOURCE_DIR) / "-"));
}

TEST_CASE("collect --out /dev/null succeeds and leaves /dev/null a device", "[safety][outputs][cli]") {
  const Run r = macdec({"collect", "-K", "1", "--threads", "1", "--out", "/dev/null"});
  CHECK(r.code == 0);
  struct stat st {};
  REQUIRE(::stat("/dev/null", &st) == 0);
  CHECK(S_ISCHR(st.st_mode));
}

TEST_CASE("a symlink to a regular file: the target is replaced, the link stays", "[safety][outputs]") {
  const fs::path dir = scratch("symlink");
  write(dir / "target.txt", "old");
  fs::create_symlink(dir / "target.txt", dir / "link.txt");
  engine::write_file_atomically(dir / "link.txt", "new");
  CHECK(fs::is_symlink(dir / "link.txt"));
  CHECK(slurp(dir / "target.txt") == "new");
  CHECK(temporaries_in(dir) == 0);
}

TEST_CASE("a directory, or a symlink to one, is refused and never replaced", "[safety][outputs]") {
  const fs::path dir = scratch("dir_target");
  fs::create_directories(dir / "d");
  write(dir / "d" / "keep.txt", "x");
  fs::create_directory_symlink(dir / "d", dir / "dlink");
  CHECK_THROWS_WITH(engine::write_file_atomically(dir / "d", "y"), Catch::Contains("is a directory"));
  CHECK_THROWS_AS(engine::write_file_atomically(dir / "dlink", "y"), engine::OutputError);
  CHECK(fs::is_directory(dir / "d"));
  CHECK(fs::is_symlink(dir / "dlink"));
  CHECK(slurp(dir / "d" / "keep.txt") == "x");
}

TEST_CASE("a socket is refused", "[safety][outputs]") {
  const fs::path dir = scratch("socket");
  const fs::path sock = dir / "s.sock";
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  REQUIRE(fd >= 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::snprintf(addr.sun_path, sizeof addr.sun_path, "%s", sock.c_str());
  REQUIRE(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0);
  CHECK_THROWS_WITH(engine::write_file_atomically(sock, "x"), Catch::Contains("socket"));
  CHECK(fs::is_socket(sock));
  ::close(fd);
}

TEST_CASE("a FIFO is refused and never opened, with or without a reader", "[safety][outputs]") {
  const fs::path dir = scratch("fifo");
  const fs::path fifo = dir / "pipe";
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  const std::string expected =
      fifo.string() + ": is a FIFO (named pipe); a result is a file, never written into a pipe (use - for standard output)";
  try {
    engine::write_file_atomically(fifo, "never");
    FAIL("a FIFO was accepted");
  } catch (const engine::OutputError& e) {
    CHECK(std::string(e.what()) == expected);
  }
  try {
    engine::check_output(fifo, "--out");
    FAIL("a FIFO was accepted");
  } catch (const engine::OutputError& e) {
    CHECK(std::string(e.what()) == "--out " + expected);
  }
  CHECK(fs::is_fifo(fifo));
}

TEST_CASE("learn --out equal to --train is refused and the data is untouched", "[safety][outputs][cli]") {
  const fs::path dir = scratch("learn_in_out");
  fs::copy_file(small_dataset(), dir / "d.jsonl");
  const std::string before = slurp(dir / "d.jsonl");
  const Run r = macdec({"learn", "--algo", "poem", "--train", (dir / "d.jsonl").string(), "--out", (dir / "d.jsonl").string()});
  CHECK(r.code != 0);
  CHECK_THAT(r.err, Catch::Contains("is also the input --train"));
  CHECK(slurp(dir / "d.jsonl") == before);
}

TEST_CASE("an input spelled differently (./, hard link) is still the same file", "[safety][outputs]") {
  const fs::path dir = scratch("same_file");
  write(dir / "a.txt", "a");
  fs::create_hard_link(dir / "a.txt", dir / "b.txt");
  CHECK(engine::same_file(dir / "a.txt", dir / "." / "a.txt"));
  CHECK(engine::same_file(dir / "a.txt", dir / "b.txt"));
  CHECK(engine::same_file(dir / "new.txt", dir / "x" / ".." / "new.txt"));
  CHECK_FALSE(engine::same_file(dir / "a.txt", dir / "new.txt"));
  CHECK_THROWS_WITH(engine::check_outputs({{"--out", dir / "b.txt"}}, {{"--train", dir / "a.txt"}}),
                    Catch::Contains("is also the input"));
}

TEST_CASE("learn --log equal to --out is refused before any work", "[safety][outputs][cli]") {
  const fs::path dir = scratch("learn_log_out");
  const Run r = macdec({"learn", "--algo", "poem", "--train", small_dataset().string(), "--out", (dir / "c.json").string(),
                        "--log", (dir / "./c.json").string()});
  CHECK(r.code != 0);
  CHECK_THAT(r.err, Catch::Contains("are the same file"));
  CHECK_FALSE(fs::exists(dir / "c.json"));
}

TEST_CASE("learn --out DIR fails before learning", "[safety][outputs][cli]") {
  const fs::path dir = scratch("learn_out_dir");
  const Run r = macdec({"learn", "--algo", "poem", "--train", small_dataset().string(), "--out", dir.string()});
  CHECK(r.code != 0);
  CHECK_THAT(r.err, Catch::Contains("is a directory"));
  CHECK(r.out.empty());  // nothing learned, nothing reported
  CHECK(fs::is_directory(dir));
}

TEST_CASE("evaluate --out equal to --controller is refused", "[safety][outputs][cli]") {
  const fs::path dir = scratch("evaluate_out");
  REQUIRE(macdec({"learn", "--algo", "poem", "--max-iter", "2", "--train", small_dataset().string(), "--out",
                  (dir / "c.json").string()}).code == 0);
  const std::string before = slurp(dir / "c.json");
  const Run r = macdec({"evaluate", "--controller", (dir / "c.json").string(), "--data", small_dataset().string(), "--out",
                        (dir / "c.json").string()});
  CHECK(r.code != 0);
  CHECK_THAT(r.err, Catch::Contains("is also the input --controller"));
  CHECK(slurp(dir / "c.json") == before);
}

TEST_CASE("render --svg equal to --trace is refused", "[safety][outputs][cli]") {
  const fs::path dir = scratch("render_out");
  REQUIRE(macdec({"simulate", "-n", "1", "--trace", (dir / "t.json").string()}).code == 0);
  const Run r = macdec({"render", "--trace", (dir / "t.json").string(), "--time", "1", "--svg", (dir / "t.json").string()});
  CHECK(r.code != 0);
  CHECK_THAT(r.err, Catch::Contains("is also the input --trace"));
}

TEST_CASE("every output is checked for writability before the work", "[safety][outputs]") {
  const fs::path dir = scratch("writable");
  write(dir / "file", "x");
  CHECK_THROWS_WITH(engine::check_output(dir / "file" / "child.json", "--out"), Catch::Contains("not a directory"));
  CHECK_THROWS_WITH(engine::check_output("/proc/macdec_no_such_file", "--log"), Catch::Contains("--log"));
  CHECK_NOTHROW(engine::check_output(dir / "new" / "deeper" / "x.json"));
  CHECK_FALSE(fs::exists(dir / "new"));  // checking creates nothing
  CHECK(temporaries_in(dir) == 0);
}

TEST_CASE("an output set writes all files or none", "[safety][outputs]") {
  const fs::path dir = scratch("output_set");
  fs::create_directories(dir / "blocker");
  {
    engine::OutputSet set;
    set.add(dir / "first.json", "1");
    set.add(dir / "blocker", "2");  // a directory: refused
    CHECK_THROWS(set.commit());
  }
  CHECK_FALSE(fs::exists(dir / "first.json"));
  CHECK(temporaries_in(dir) == 0);
  engine::OutputSet ok;
  ok.add(dir / "a.json", "a");
  ok.add(dir / "b.json", "b");
  ok.commit();
  CHECK(slurp(dir / "a.json") == "a");
  CHECK(slurp(dir / "b.json") == "b");
}

TEST_CASE("SIGTERM and SIGINT remove the registered temporaries, then end the process", "[safety][outputs]") {
  const fs::path dir = scratch("signals");
  for (int sig : {SIGTERM, SIGINT}) {
    const fs::path tmp = dir / ("r.json.tmp.1." + std::to_string(sig));
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      write(tmp, "partial");
      engine::install_temp_file_signal_handlers();  // over the test framework's own handlers
      engine::register_temp_file(tmp);
      ::raise(sig);
      ::_exit(0);  // not reached
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    CHECK(WIFSIGNALED(status));
    if (WIFSIGNALED(status)) CHECK(WTERMSIG(status) == sig);
    CHECK_FALSE(fs::exists(tmp));
  }
}

TEST_CASE("a failed write leaves no temporary", "[safety][outputs]") {
  const fs::path dir = scratch("failed_write");
  CHECK_THROWS(engine::write_file_atomically("/proc/macdec_no_such_dir/x.json", "x"));
  CHECK(engine::registered_temp_file_count() == 0);
  engine::write_file_atomically(dir / "ok.json", "ok");
  CHECK(temporaries_in(dir) == 0);
  CHECK(engine::registered_temp_file_count() == 0);
}

TEST_CASE("simulate --trace through a symlink replaces the target and keeps the link", "[safety][outputs][cli]") {
  const fs::path dir = scratch("trace_link");
  write(dir / "real.json", "old");
  fs::create_symlink(dir / "real.json", dir / "t.json");
  REQUIRE(macdec({"simulate", "-n", "1", "--trace", (dir / "t.json").string()}).code == 0);
  CHECK(fs::is_symlink(dir / "t.json"));
  CHECK(slurp(dir / "real.json").rfind("{", 0) == 0);
  const Run r = macdec({"simulate", "-n", "1", "--trace", dir.string()});
  CHECK(r.code == 1);
  CHECK_THAT(r.err, Catch::Contains("is a directory"));
}
