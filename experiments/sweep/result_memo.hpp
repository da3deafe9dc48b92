#pragma once
// Results a sweep run has already computed, by exact key, for cells that need the same
// computation: one caller computes, a concurrent caller with an equal key waits for it, later
// ones take the kept value. At most `max_entries` entries and `max_bytes` bytes (as the
// callers estimate them) are kept, the oldest dropped first, though always the newest; a miss
// only computes the same value again, so whatever the bounds, the outputs are the same.
// The computation runs on the caller's thread and, through the pool, on loops of its own. A
// waiting caller helps the pool meanwhile (ThreadPool::help_until) instead of holding its
// thread idle; compute() must therefore run only loops whose items never wait for an entry of
// the same memo (here: E-step chunks and simulated episodes).
//
// Key: equality comparable; `Key::digest` (a hash) is compared first, so an entry that cannot
// match costs one integer comparison.
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <deque>
#include <exception>
#include <future>
#include <memory>
#include <mutex>

#include "engine/thread_pool.hpp"

namespace experiments {

template <class Key, class Value>
class ResultMemo {
 public:
  // max_entries 0 keeps nothing. `pool`: the one the callers run on (waiting callers help it),
  // or nullptr (they only wait).
  ResultMemo(std::size_t max_entries, std::size_t max_bytes, engine::ThreadPool* pool)
      : max_entries_(max_entries), max_bytes_(max_bytes), pool_(pool) {}

  // compute()'s value for `key`, or the kept one. `bytes`: what the entry (key and value) holds.
  // An exception of compute() reaches every caller waiting for it and is not kept.
  template <class Compute>
  Value get(const Key& key, std::size_t bytes, Compute&& compute) {
    if (max_entries_ == 0) {
      count(computed_);
      return compute();
    }
    std::promise<Value> promise;
    std::shared_ptr<const Entry> mine;
    {
      std::unique_lock lock(mutex_);
      for (const auto& e : entries_)
        if (e->key.digest == key.digest && e->key == key) {
          ++reused_;
          const std::shared_future<Value> kept = e->value;
          lock.unlock();
          if (pool_ != nullptr)  // while the first caller still computes
            pool_->help_until([&] { return kept.wait_for(std::chrono::seconds(0)) == std::future_status::ready; });
          return kept.get();
        }
      auto entry = std::make_shared<Entry>(Entry{key, bytes, promise.get_future().share()});
      mine = entry;
      entries_.push_back(std::move(entry));
      bytes_ += bytes;
      while (entries_.size() > 1 && (entries_.size() > max_entries_ || bytes_ > max_bytes_)) {
        bytes_ -= entries_.front()->bytes;
        entries_.pop_front();  // a waiter holds its own future
      }
      ++computed_;
    }
    try {
      Value v = compute();
      promise.set_value(v);
      return v;
    } catch (...) {
      promise.set_exception(std::current_exception());
      std::lock_guard lock(mutex_);
      const auto it = std::find(entries_.begin(), entries_.end(), mine);
      if (it != entries_.end()) {
        bytes_ -= (*it)->bytes;
        entries_.erase(it);
      }
      throw;
    }
  }

  std::size_t computed() const { return read(computed_); }  // calls that ran compute()
  std::size_t reused() const { return read(reused_); }      // calls answered from an entry
  std::size_t kept_bytes() const { return read(bytes_); }   // of the entries kept now

 private:
  struct Entry {
    Key key;
    std::size_t bytes = 0;
    std::shared_future<Value> value;
  };
  void count(std::size_t& n) {
    std::lock_guard lock(mutex_);
    ++n;
  }
  std::size_t read(const std::size_t& n) const {
    std::lock_guard lock(mutex_);
    return n;
  }

  std::size_t max_entries_, max_bytes_;
  engine::ThreadPool* pool_;
  mutable std::mutex mutex_;
  std::deque<std::shared_ptr<const Entry>> entries_;  // oldest first
  std::size_t bytes_ = 0;                             // sum of the entries' bytes
  std::size_t computed_ = 0, reused_ = 0;
};

}  // namespace experiments
