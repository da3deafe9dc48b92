#include "engine/thread_pool.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <system_error>

namespace engine {

struct ThreadPool::Batch {
  const std::function<void(std::size_t)>* body = nullptr;
  std::size_t n = 0;
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> finished{0};
  std::mutex mutex;
  std::condition_variable all_done;
  std::size_t error_index = std::numeric_limits<std::size_t>::max();
  std::exception_ptr error;
};

namespace {
std::atomic<int> start_limit{-1};
thread_local int help_depth = 0;  // items this thread is running inside help_until
}

void ThreadPool::set_start_limit_for_testing(int limit) { start_limit = limit; }

ThreadPool::ThreadPool(unsigned threads) {
  if (threads > kMaxThreads)
    throw std::invalid_argument("thread pool: " + std::to_string(threads) + " threads requested, at most " +
                                std::to_string(kMaxThreads));
  const unsigned extra = threads > 1 ? threads - 1 : 0;
  try {
    workers_.reserve(extra);
    for (unsigned i = 0; i < extra; ++i) {
      const int limit = start_limit.load();
      if (limit >= 0 && static_cast<int>(i) >= limit)
        throw std::system_error(std::make_error_code(std::errc::resource_unavailable_try_again));
      workers_.emplace_back([this] { worker_loop(); });
    }
  } catch (const std::system_error& e) {
    // Stop and join the threads that did start, so nothing waits on a pool that never was.
    stop_workers();
    throw std::runtime_error("cannot start thread " + std::to_string(workers_.size() + 1) + " of " +
                             std::to_string(threads) + " (" + e.what() + "); try fewer --threads");
  }
}

void ThreadPool::stop_workers() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_)
    if (t.joinable()) t.join();
}

ThreadPool::~ThreadPool() { stop_workers(); }

unsigned ThreadPool::hardware_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : n;
}

// Claims and runs one item of the batch; false when none was left to claim.
bool ThreadPool::run_one(Batch& batch) {
  const std::size_t i = batch.next.fetch_add(1);
  if (i >= batch.n) return false;
  try {
    (*batch.body)(i);
  } catch (...) {
    std::lock_guard lock(batch.mutex);
    if (i < batch.error_index) {
      batch.error_index = i;
      batch.error = std::current_exception();
    }
  }
  if (batch.finished.fetch_add(1) + 1 == batch.n) {
    std::lock_guard lock(batch.mutex);
    batch.all_done.notify_all();
  }
  return true;
}

void ThreadPool::help_until(const std::function<bool()>& ready) {
  constexpr auto shortest = std::chrono::microseconds(20), longest = std::chrono::microseconds(1000);
  auto pause = shortest;
  while (!ready()) {
    std::shared_ptr<Batch> batch;
    if (help_depth == 0) {
      std::lock_guard lock(mutex_);
      for (auto it = batches_.rbegin(); it != batches_.rend(); ++it)
        if ((*it)->next.load() < (*it)->n) {
          batch = *it;
          break;
        }
    }
    if (batch) {
      ++help_depth;
      const bool ran = run_one(*batch);
      --help_depth;
      if (ran) {
        pause = shortest;
        continue;
      }
    }
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, longest);
  }
}

void ThreadPool::worker_loop() {
  for (;;) {
    std::shared_ptr<Batch> batch;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !batches_.empty(); });
      if (stopping_ && batches_.empty()) return;
      batch = batches_.front();
      if (batch->next.load() >= batch->n) {
        batches_.pop_front();
        continue;
      }
    }
    if (!run_one(*batch)) {
      std::lock_guard lock(mutex_);
      if (!batches_.empty() && batches_.front() == batch) batches_.pop_front();
    }
  }
}

void ThreadPool::parallel_for(std::size_t n, const std::function<void(std::size_t)>& body) {
  if (n == 0) return;
  if (workers_.empty() || n == 1) {
    for (std::size_t i = 0; i < n; ++i) body(i);
    return;
  }
  auto batch = std::make_shared<Batch>();
  batch->body = &body;
  batch->n = n;
  {
    std::lock_guard lock(mutex_);
    batches_.push_back(batch);
  }
  wake_.notify_all();
  while (run_one(*batch)) {
  }
  {
    std::unique_lock lock(batch->mutex);
    batch->all_done.wait(lock, [&] { return batch->finished.load() == batch->n; });
  }
  {
    std::lock_guard lock(mutex_);
    for (auto it = batches_.begin(); it != batches_.end(); ++it)
      if (*it == batch) {
        batches_.erase(it);
        break;
      }
  }
  if (batch->error) std::rethrow_exception(batch->error);
}

}  // namespace engine
