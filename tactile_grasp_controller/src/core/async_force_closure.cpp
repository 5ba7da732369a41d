#include "tactile_grasp_controller/core/async_force_closure.h"

#include <chrono>
#include <vector>

namespace tactile_grasp_controller::core {

// The hand-over must never fall back to a lock inside std::atomic.
static_assert(std::atomic<int>::is_always_lock_free,
              "the force-closure hand-over needs lock-free atomics");

bool AsyncForceClosure::submit(const Contact* contacts, std::size_t count, std::uint64_t id) {
  if (state_.load(std::memory_order_acquire) != kIdle || count > kMaxContacts) return false;
  for (std::size_t i = 0; i < count; ++i) contacts_[i] = contacts[i];
  count_ = count;
  id_ = id;
  state_.store(kRequested, std::memory_order_release);
  return true;
}

bool AsyncForceClosure::poll(ForceClosureResult& result, std::uint64_t& id) {
  if (state_.load(std::memory_order_acquire) != kAnswered) return false;
  result = result_;
  id = id_;
  state_.store(kIdle, std::memory_order_release);
  return true;
}

bool AsyncForceClosure::processPending() {
  int expected = kRequested;
  if (!state_.compare_exchange_strong(expected, kSolving, std::memory_order_acq_rel)) {
    return false;
  }
  const std::vector<Contact> contacts(contacts_.begin(), contacts_.begin() + count_);
  result_ = evaluateForceClosure(contacts, friction_);
  state_.store(kAnswered, std::memory_order_release);
  return true;
}

void AsyncForceClosure::startWorker(int period_us, int idle_period_us) {
  if (running_.exchange(true)) return;
  worker_ = std::thread([this, period_us, idle_period_us] {
    // Polls fast while contacts come and go, and slowly once nothing was asked for a while:
    // an idle controller's worker wakes idle_period_us apart instead of period_us, which keeps
    // it off the control loop's core (measured in benchmark/plugin_benchmark.cpp).
    int idle_polls = 0;
    while (running_.load(std::memory_order_acquire)) {
      if (processPending()) {
        idle_polls = 0;
        continue;
      }
      const bool idle = ++idle_polls * period_us > kFastPollingUs;
      std::this_thread::sleep_for(std::chrono::microseconds(idle ? idle_period_us : period_us));
    }
  });
}

void AsyncForceClosure::stopWorker() {
  running_.store(false, std::memory_order_release);
  if (worker_.joinable()) worker_.join();
}

}  // namespace tactile_grasp_controller::core
