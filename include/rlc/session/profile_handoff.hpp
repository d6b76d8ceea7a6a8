// ProfileHandoff: the learned state (k̂, L̂) of every leg's controller, handed
// from the real-time thread to the operator thread, which saves it as the
// learned profile. The real-time side never blocks or allocates: it copies
// into buffers allocated at construction, unless the operator thread is
// copying them out right now; a newer state replaces one not yet taken.
#pragma once

#include <Eigen/Core>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace rlc {

/// One leg's learned state as the profile stores it: k̂ column-major, L̂.
struct LearnedLegState {
  std::vector<double> k_hat;
  std::array<double, 4> l_hat{};
};

template <int Legs>
class ProfileHandoff {
 public:
  using States = std::array<LearnedLegState, std::size_t(Legs)>;

  /// Buffers of `k_size` coefficients per leg (allocates: construction only).
  explicit ProfileHandoff(std::size_t k_size = 0) {
    for (auto& s : buffer_) s.k_hat.assign(k_size, 0.0);
  }

  // --- real-time thread ------------------------------------------------------

  /// A newer state is to be handed over (at done, at a fault, every training cycle).
  void request() noexcept { pending_ = true; }

  /// When a state is requested and the buffers are not being read: copies
  /// controller i's k̂ and L̂ into leg i's buffer and marks them ready.
  template <typename Controllers>
  void offer(const Controllers& controllers) noexcept {
    if (!pending_) return;
    int ready = kReady;
    (void)state_.compare_exchange_strong(ready, kFree, std::memory_order_acq_rel);
    if (state_.load(std::memory_order_acquire) != kFree) return;  // being read: next period
    for (std::size_t leg = 0; leg < std::size_t(Legs); ++leg) {
      LearnedLegState& s = buffer_[leg];
      const auto& k = controllers[leg].disturbance_learner().coefficients();
      for (Eigen::Index j = 0; j < k.cols(); ++j)
        for (Eigen::Index i = 0; i < k.rows(); ++i)
          s.k_hat[static_cast<std::size_t>(j * k.rows() + i)] = double(k(i, j));
      const auto& l = controllers[leg].impedance_law().estimate();
      for (int c = 0; c < 4; ++c) s.l_hat[std::size_t(c)] = double(l[c]);
    }
    pending_ = false;
    ++handed_over_;
    state_.store(kReady, std::memory_order_release);
  }
  /// Nothing to hand over (a controller that learns nothing).
  void discard() noexcept { pending_ = false; }

  /// States handed over so far.
  std::uint64_t handed_over() const noexcept { return handed_over_; }

  // --- operator thread -------------------------------------------------------

  /// The waiting states, once (nullopt when none is waiting).
  std::optional<States> take() {
    int ready = kReady;
    if (!state_.compare_exchange_strong(ready, kReading, std::memory_order_acq_rel))
      return std::nullopt;
    States copy = buffer_;
    state_.store(kFree, std::memory_order_release);  // the copy is ours now
    return copy;
  }

 private:
  // free (the real-time thread may write the buffers), ready (a state is
  // waiting; the real-time thread may take it back for a newer one), reading
  // (the operator thread copies it out).
  static constexpr int kFree = 0, kReady = 1, kReading = 2;
  States buffer_{};
  bool pending_{false};
  std::uint64_t handed_over_{0};
  std::atomic<int> state_{kFree};
};

}  // namespace rlc
