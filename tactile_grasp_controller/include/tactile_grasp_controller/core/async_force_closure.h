// Hands force-closure evaluation from the real-time loop to a worker thread and back, without
// locks or allocation on the real-time side. One request is in flight at a time; the chains
// stay in phase II until its answer arrives.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

#include "tactile_grasp_controller/core/force_closure.h"

namespace tactile_grasp_controller::core {

class AsyncForceClosure {
 public:
  static constexpr std::size_t kMaxContacts = 32;

  explicit AsyncForceClosure(const FrictionModel& friction) : friction_(friction) {}
  ~AsyncForceClosure() { stopWorker(); }
  AsyncForceClosure(const AsyncForceClosure&) = delete;
  AsyncForceClosure& operator=(const AsyncForceClosure&) = delete;

  // Real-time. Posts the contacts under `id`. False while an earlier request is still being
  // solved or its answer has not been collected with poll(): try again on a later cycle.
  bool submit(const Contact* contacts, std::size_t count, std::uint64_t id);

  // Real-time. True when an answer is ready; it is handed over with the id it was posted
  // under, and the slot is free again.
  bool poll(ForceClosureResult& result, std::uint64_t& id);

  // Non-real-time. Solves the pending request, if any; true when it solved one. The worker
  // thread calls this in a loop; tests call it directly for a deterministic schedule.
  bool processPending();

  // Non-real-time. A worker thread that polls for requests every `period_us` microseconds for
  // kFastPollingUs after the last request, then every `idle_period_us`: an answer takes at most
  // idle_period_us plus the solve after a quiet spell (the sensors' own period is 5-10 ms).
  static constexpr int kFastPollingUs = 200000;
  void startWorker(int period_us = 200, int idle_period_us = 2000);
  void stopWorker();

 private:
  enum State : int { kIdle = 0, kRequested = 1, kSolving = 2, kAnswered = 3 };

  FrictionModel friction_;
  std::atomic<int> state_{kIdle};
  // Written only by the side that owns the slot in the current state.
  std::array<Contact, kMaxContacts> contacts_{};
  std::size_t count_ = 0;
  std::uint64_t id_ = 0;
  ForceClosureResult result_;

  std::atomic<bool> running_{false};
  std::thread worker_;
};

}  // namespace tactile_grasp_controller::core
