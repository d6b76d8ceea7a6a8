// BilateralSimulatedPlc: the stand-in S7 PLC for both legs — two SimulatedPlc
// legs (each its own leg model, rope geometry, disturbance and true gait phase)
// behind one command block and one feedback block, both through their bytes.
// Leg 0 of the blocks is the left leg, leg 1 the right (loop/control_loop.hpp).
//
// write_command encodes the two-leg block, decodes it as the PLC and hands
// each leg its part (tensions of its leg, its enable bit, the common mode,
// sequence and fault bits). read_feedback runs one PLC period on both legs and
// merges their feedback into one block: leg k's data and valid bit from leg k;
// ready bits only when both legs are ready, fault bits of either.
#pragma once

#include "rlc/model/disturbance.hpp"
#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/s7/data_block_codec.hpp"
#include "rlc/virtual_plc/simulated_plc.hpp"
#include "rlc/transport/status.hpp"

#include <cstdint>

namespace rlc {

template <typename Scalar = double, typename Disturbance = PeriodicStepDisturbance<Scalar>>
class BilateralSimulatedPlc {
 public:
  using Leg = SimulatedPlc<Scalar, Disturbance>;
  using Config = SimulatedPlcConfig<Scalar>;

  /// Each leg validates its config (ConfigError naming the field).
  BilateralSimulatedPlc(const Config& left, const Disturbance& left_disturbance,
                        const Config& right, const Disturbance& right_disturbance)
      : left_(left, left_disturbance), right_(right, right_disturbance) {
    // The block a PLC shows before the first command: both legs' initial state.
    BasicFeedbackBlock<Scalar> l, r, both;
    (void)decode(left_.feedback_bytes(), l);
    (void)decode(right_.feedback_bytes(), r);
    (void)merge(l, r, both);
  }

  [[nodiscard]] TransportStatus write_command(const BasicCommandBlock<Scalar>& command,
                                              Deadline deadline) noexcept {
    if (encode(command, command_bytes_) != CodecStatus::kOk) return TransportStatus::kBadBlock;
    BasicCommandBlock<Scalar> plc;
    if (decode(command_bytes_, plc) != CodecStatus::kOk) return TransportStatus::kBadBlock;
    const TransportStatus l = left_.write_command(leg_part(plc, 0), deadline);
    const TransportStatus r = right_.write_command(leg_part(plc, 1), deadline);
    return l != TransportStatus::kOk ? l : r;
  }

  [[nodiscard]] TransportStatus read_feedback(BasicFeedbackBlock<Scalar>& feedback,
                                              Deadline deadline) noexcept {
    BasicFeedbackBlock<Scalar> l, r;
    const TransportStatus sl = left_.read_feedback(l, deadline);
    const TransportStatus sr = right_.read_feedback(r, deadline);
    if (sl != TransportStatus::kOk) return sl;
    if (sr != TransportStatus::kOk) return sr;
    return merge(l, r, feedback);
  }

  /// The legs (fault injection, observation): left() is leg 0, right() leg 1.
  Leg& left() noexcept { return left_; }
  Leg& right() noexcept { return right_; }
  const Leg& left() const noexcept { return left_; }
  const Leg& right() const noexcept { return right_; }
  Leg& leg(int k) noexcept { return k == 0 ? left_ : right_; }
  /// The two-leg blocks as they went over the (simulated) wire.
  const CommandBuffer& command_bytes() const noexcept { return command_bytes_; }
  const FeedbackBuffer& feedback_bytes() const noexcept { return feedback_bytes_; }

 private:
  /// One block from the legs' blocks, through its bytes (feedback_bytes()).
  TransportStatus merge(const BasicFeedbackBlock<Scalar>& l, const BasicFeedbackBlock<Scalar>& r,
                        BasicFeedbackBlock<Scalar>& feedback) noexcept {
    BasicFeedbackBlock<Scalar> fb = l;
    constexpr std::uint16_t kEither = plc_status::kFault | plc_status::kEmergencyStop |
                                      plc_status::kWatchdogExpired | plc_status::kSetpointClamped;
    fb.status_word = static_cast<std::uint16_t>((l.status_word & r.status_word) |
                                                ((l.status_word | r.status_word) & kEither));
    fb.fault_bits = l.fault_bits | r.fault_bits;
    fb.leg_valid_mask =
        static_cast<std::uint16_t>((l.leg_valid_mask & 1u) | ((r.leg_valid_mask & 1u) << 1));
    fb.leg[1] = r.leg[0];
    if (encode(fb, feedback_bytes_) != CodecStatus::kOk) return TransportStatus::kBadBlock;
    return decode(feedback_bytes_, feedback) == CodecStatus::kOk ? TransportStatus::kOk
                                                                 : TransportStatus::kBadBlock;
  }

  /// Leg k's part of a two-leg command, as leg 0 of a one-leg block.
  static BasicCommandBlock<Scalar> leg_part(const BasicCommandBlock<Scalar>& c, int k) noexcept {
    BasicCommandBlock<Scalar> part = c;
    part.leg_enable_mask = static_cast<std::uint16_t>((c.leg_enable_mask >> k) & 1u);
    part.tension_n[0] = c.tension_n[static_cast<std::size_t>(k)];
    part.tension_n[1].setZero();
    return part;
  }

  Leg left_;
  Leg right_;
  CommandBuffer command_bytes_{};
  FeedbackBuffer feedback_bytes_{};
};

static_assert(PlcTransport<BilateralSimulatedPlc<double>, double>);

}  // namespace rlc
