#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "engine/io/atomic_file.hpp"
#include "tests/test_temp_dir.hpp"

namespace fs = std::filesystem;

TEST_CASE("files are written whole or not at all", "[atomic_file]") {
  const auto dir = test_support::fresh_temp_dir("atomic_file");
  const auto out = dir / "sub" / "a.txt";
  engine::write_file_atomically(out, "first");  // creates the missing folders
  engine::write_file_atomically(out, "second");
  std::ifstream in(out);
  std::stringstream s;
  s << in.rdbuf();
  CHECK(s.str() == "second");
  // A target that is a folder cannot be replaced: an error naming it, and no temporary left.
  CHECK_THROWS_WITH(engine::write_file_atomically(dir / "sub", "x"), Catch::Contains((dir / "sub").string()));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir / "sub")) ++files;
  CHECK(files == 1);
  fs::remove_all(dir);
}
