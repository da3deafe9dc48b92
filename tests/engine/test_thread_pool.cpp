#include <atomic>
#include <stdexcept>
#include <vector>

#include <catch2/catch.hpp>

#include "engine/thread_pool.hpp"

TEST_CASE("parallel_for runs every index exactly once", "[thread_pool]") {
  for (unsigned threads : {1u, 2u, 4u}) {
    engine::ThreadPool pool(threads);
    std::vector<std::atomic<int>> hits(1000);
    pool.parallel_for(hits.size(), [&](std::size_t i) { hits[i].fetch_add(1); });
    for (auto& h : hits) REQUIRE(h.load() == 1);
  }
}

TEST_CASE("nested parallel_for does not deadlock and covers everything", "[thread_pool]") {
  engine::ThreadPool pool(2);
  std::vector<std::vector<int>> out(8, std::vector<int>(50, 0));
  pool.parallel_for(out.size(), [&](std::size_t i) {
    pool.parallel_for(out[i].size(), [&](std::size_t j) { out[i][j] = static_cast<int>(i * 100 + j); });
  });
  for (std::size_t i = 0; i < out.size(); ++i)
    for (std::size_t j = 0; j < out[i].size(); ++j) REQUIRE(out[i][j] == static_cast<int>(i * 100 + j));
}

TEST_CASE("the exception of the lowest failing index is rethrown", "[thread_pool]") {
  engine::ThreadPool pool(2);
  std::atomic<int> done{0};
  try {
    pool.parallel_for(100, [&](std::size_t i) {
      done.fetch_add(1);
      if (i == 17 || i == 60) throw std::runtime_error("item " + std::to_string(i));
    });
    FAIL("no exception");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()) == "item 17");
  }
  CHECK(done.load() == 100);
}
