// The newest value of a plain type, handed from non-real-time writers to one real-time reader
// through a triple buffer: the reader never waits, never locks and never sees a torn value.
// Writers are serialised by a mutex on their own (non-real-time) side.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <type_traits>

namespace tactile_grasp_controller::core {

template <typename T>
class LatestValue {
  static_assert(std::is_trivially_copyable_v<T>, "LatestValue holds plain values only");

 public:
  explicit LatestValue(const T& initial = T{}) : slots_{initial, initial, initial} {}

  // Non-real-time.
  void write(const T& value) {
    std::lock_guard<std::mutex> guard(writer_mutex_);
    writeFromTheOnlyWriter(value);
  }

  // Real-time. For a value that exactly one thread ever writes (e.g. the control loop handing
  // its state to a non-real-time reader): no lock at all.
  void writeFromTheOnlyWriter(const T& value) {
    slots_[back_] = value;
    // Publish the back slot as the middle one; take the old middle back, marked fresh.
    const std::uint8_t old =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = old & kIndex;
  }

  // Real-time (or the one reader of a real-time writer). True and `out` set when a value newer
  // than the last read is available.
  bool read(T& out) {
    if (!(middle_.load(std::memory_order_acquire) & kFresh)) return false;
    const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & kIndex;
    out = slots_[front_];
    return true;
  }

 private:
  static constexpr std::uint8_t kFresh = 0x4;
  static constexpr std::uint8_t kIndex = 0x3;

  std::array<T, 3> slots_;
  std::uint8_t back_ = 0;   // writer's
  std::uint8_t front_ = 1;  // reader's
  std::atomic<std::uint8_t> middle_{2};
  std::mutex writer_mutex_;

  static_assert(std::atomic<std::uint8_t>::is_always_lock_free, "needs lock-free atomics");
};

}  // namespace tactile_grasp_controller::core
