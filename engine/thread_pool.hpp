#pragma once
// A fixed-size thread pool with a blocking, nestable parallel_for. Results must be written
// by index, so the outcome never depends on the number of threads. A caller of parallel_for
// (a worker included) runs unclaimed items itself, so nested loops cannot deadlock.
// docs/learning.md (the E-step's reduction in chunk order, iSEM's "Determinism") and
// docs/experiments.md (help_until) rely on these guarantees.
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace engine {

class ThreadPool {
 public:
  // The most threads a pool accepts (commands check their --threads against it).
  static constexpr unsigned kMaxThreads = 1024;

  // `threads` is the total parallelism including the calling thread; 1 runs everything inline.
  // More than kMaxThreads is std::invalid_argument. When a thread cannot be started, the
  // threads already started are stopped and joined and std::runtime_error says so.
  explicit ThreadPool(unsigned threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  unsigned size() const { return static_cast<unsigned>(workers_.size()) + 1; }

  // Calls body(i) for i in [0, n) and returns when all are done. If any call throws, the
  // exception of the lowest index is rethrown (after all items have finished).
  void parallel_for(std::size_t n, const std::function<void(std::size_t)>& body);

  // For a thread that would otherwise wait idle for a result another thread is computing:
  // runs unclaimed items of the running loops, the newest loop first (most likely the
  // computation waited for), until ready() is true, sleeping briefly when there is none. The
  // items it may run must not themselves need that result. An item run this way that calls
  // help_until again only waits, so helping never nests more than one item deep.
  void help_until(const std::function<bool()>& ready);

  // The number of hardware threads, at least 1.
  static unsigned hardware_threads();

  // Tests: make every thread start after the first `limit` fail (-1: no limit).
  static void set_start_limit_for_testing(int limit);

 private:
  struct Batch;
  void worker_loop();
  void stop_workers();
  static bool run_one(Batch& batch);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::shared_ptr<Batch>> batches_;
  bool stopping_ = false;
};

}  // namespace engine
