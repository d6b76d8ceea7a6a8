// Seqlock: one writer publishes a trivially copyable value, any number of
// readers copy it without locks. The writer never waits (real-time thread);
// a reader retries while a publish is in progress. The value is stored as
// relaxed atomic 64-bit words between two fences, so a torn read is detected
// by the sequence counter and no access is a data race.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace rlc {

template <typename T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>, "Seqlock publishes trivially copyable values");
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;

 public:
  Seqlock() noexcept { publish(T{}); }

  /// Writer (one thread only). Wait-free, no allocation.
  void publish(const T& value) noexcept {
    std::array<std::uint64_t, kWords> buf{};
    std::memcpy(buf.data(), static_cast<const void*>(&value), sizeof(T));
    const std::uint64_t s = sequence_.load(std::memory_order_relaxed);
    sequence_.store(s + 1, std::memory_order_relaxed);  // odd: publish in progress
    std::atomic_thread_fence(std::memory_order_release);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(buf[i], std::memory_order_relaxed);
    sequence_.store(s + 2, std::memory_order_release);
  }

  /// Reader: a consistent copy of the last value published. Retries while the
  /// writer is inside publish() (at most a few hundred ns at a time).
  T read() const noexcept {
    std::array<std::uint64_t, kWords> buf{};
    for (;;) {
      const std::uint64_t s1 = sequence_.load(std::memory_order_acquire);
      if (s1 & 1u) continue;
      for (std::size_t i = 0; i < kWords; ++i) buf[i] = words_[i].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (sequence_.load(std::memory_order_relaxed) == s1) break;
    }
    T value;
    std::memcpy(static_cast<void*>(&value), buf.data(), sizeof(T));
    return value;
  }

  /// Number of publishes so far (the constructor's default value counts as one).
  std::uint64_t version() const noexcept { return sequence_.load(std::memory_order_acquire) / 2; }

 private:
  std::atomic<std::uint64_t> sequence_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

}  // namespace rlc
