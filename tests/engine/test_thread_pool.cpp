#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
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

TEST_CASE("help_until runs the items of a running loop until it is ready", "[thread_pool]") {
  // The loop's caller (another thread) and the pool's one worker each claim an item and then
  // block until this thread has run one: the loop can only finish if help_until helps.
  engine::ThreadPool pool(2);
  const auto me = std::this_thread::get_id();
  std::mutex m;
  std::condition_variable cv;
  int run_here = 0;
  std::vector<std::atomic<int>> hits(10);
  std::atomic<int> finished{0};
  std::thread caller([&] {
    pool.parallel_for(hits.size(), [&](std::size_t i) {
      std::unique_lock lock(m);
      if (std::this_thread::get_id() == me) {
        ++run_here;
        cv.notify_all();
      } else {
        cv.wait(lock, [&] { return run_here > 0; });
      }
      hits[i].fetch_add(1);
      finished.fetch_add(1);
    });
  });
  pool.help_until([&] { return finished.load() == static_cast<int>(hits.size()); });
  caller.join();
  CHECK(run_here >= 1);
  for (auto& h : hits) CHECK(h.load() == 1);
}

TEST_CASE("help_until with nothing to run waits for ready and returns", "[thread_pool]") {
  for (unsigned threads : {1u, 2u}) {
    engine::ThreadPool pool(threads);
    std::atomic<bool> ready{false};
    std::thread setter([&] { ready = true; });
    pool.help_until([&] { return ready.load(); });
    setter.join();
    CHECK(ready.load());
    pool.help_until([] { return true; });  // already ready: returns at once
  }
}
