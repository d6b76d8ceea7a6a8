// SpscRing: a bounded single-producer / single-consumer queue, lock-free and
// wait-free on both sides. The session uses it twice: the operator mailbox
// (operator thread → real-time thread) and the log ring (real-time thread →
// log writer thread). The storage is allocated once, by the constructor
// (configuration); try_push and try_pop never allocate, lock or block: a full
// ring refuses the element and the producer decides (the log counts a drop).
#pragma once

#include "rlc/core/validation.hpp"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>

namespace rlc {

template <typename T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing holds trivially copyable records");

 public:
  /// `capacity` ≥ 2 and a power of two (ConfigError otherwise; `field` names it).
  explicit SpscRing(std::size_t capacity, const char* field = "ring.capacity")
      : capacity_(capacity), mask_(capacity - 1) {
    if (capacity < 2 || (capacity & (capacity - 1)) != 0)
      detail::throw_config_error(field, capacity, "must be a power of two >= 2");
    slots_ = std::make_unique<T[]>(capacity);
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  /// Producer side. False (nothing queued) when the ring is full.
  [[nodiscard]] bool try_push(const T& value) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= capacity_) return false;
    slots_[head & mask_] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer side. False (out untouched) when the ring is empty.
  [[nodiscard]] bool try_pop(T& out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Elements queued now (exact only on a quiet ring; for statistics).
  std::size_t size() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  std::size_t capacity() const noexcept { return capacity_; }

 private:
  // Producer and consumer indices on their own cache lines (no false sharing).
  static constexpr std::size_t kLine = 64;
  std::size_t capacity_;
  std::size_t mask_;
  std::unique_ptr<T[]> slots_;
  alignas(kLine) std::atomic<std::size_t> head_{0};
  alignas(kLine) std::atomic<std::size_t> tail_{0};
};

}  // namespace rlc
