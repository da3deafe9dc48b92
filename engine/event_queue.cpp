#include "engine/event_queue.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace engine {

EventId EventQueue::schedule(SimTime time, EventPriority priority, Action action) {
  if (!std::isfinite(time)) throw std::invalid_argument("EventQueue::schedule: time is not finite");
  if (time < now_)
    throw std::invalid_argument("EventQueue::schedule: time " + std::to_string(time) +
                                " is before now " + std::to_string(now_));
  const EventId id = next_sequence_++;
  std::uint32_t slot;
  if (!free_slots_.empty()) {
    slot = free_slots_.back();
    free_slots_.pop_back();
    actions_[slot] = std::move(action);
  } else {
    slot = static_cast<std::uint32_t>(actions_.size());
    actions_.push_back(std::move(action));
  }
  state_.push_back(0);
  heap_.push_back(Entry{{time, priority, id}, slot});
  std::push_heap(heap_.begin(), heap_.end(), heap_less);
  ++live_count_;
  return id;
}

bool EventQueue::is_pending(EventId id) const { return id < state_.size() && state_[id] == 0; }

bool EventQueue::cancel(EventId id) {
  if (!is_pending(id)) return false;
  state_[id] = 1;  // lazily removed from the heap when it reaches the top
  --live_count_;
  return true;
}

void EventQueue::drop_cancelled_top() {
  while (!heap_.empty() && state_[heap_.front().key.sequence] != 0) {
    std::pop_heap(heap_.begin(), heap_.end(), heap_less);
    const std::uint32_t slot = heap_.back().slot;
    actions_[slot] = nullptr;
    free_slots_.push_back(slot);
    heap_.pop_back();
  }
}

SimTime EventQueue::next_time() {
  drop_cancelled_top();
  return heap_.empty() ? std::numeric_limits<SimTime>::infinity() : heap_.front().key.time;
}

bool EventQueue::pop(ScheduledEvent& event, Action& action) {
  drop_cancelled_top();
  if (heap_.empty()) return false;
  std::pop_heap(heap_.begin(), heap_.end(), heap_less);
  const Entry entry = heap_.back();
  heap_.pop_back();
  event = entry.key;
  action = std::move(actions_[entry.slot]);
  actions_[entry.slot] = nullptr;
  free_slots_.push_back(entry.slot);
  state_[entry.key.sequence] = 1;
  --live_count_;
  now_ = entry.key.time;
  return true;
}

bool EventQueue::step() {
  ScheduledEvent event;
  Action action;
  if (!pop(event, action)) return false;
  if (action) action();
  return true;
}

void EventQueue::run_until(SimTime t_end) {
  while (next_time() <= t_end) step();
  if (t_end > now_) now_ = t_end;
}

void EventQueue::run_until_empty() {
  while (step()) {
  }
}

void EventQueue::run_while(const std::function<bool()>& keep_going) {
  while (!empty() && keep_going()) step();
}

void EventQueue::advance_to(SimTime t) {
  if (t < now_) throw std::invalid_argument("EventQueue::advance_to: time goes backwards");
  if (t > next_time()) throw std::invalid_argument("EventQueue::advance_to: would skip a pending event");
  now_ = t;
}

void EventQueue::clear() {
  heap_.clear();
  actions_.clear();
  free_slots_.clear();
  state_.clear();
  next_sequence_ = 0;
  live_count_ = 0;
  now_ = 0.0;
}

}  // namespace engine
