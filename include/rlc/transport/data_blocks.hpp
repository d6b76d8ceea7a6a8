// Command and feedback data blocks exchanged with the PLC, layout version 1:
// the transport-neutral contents (modes, status and fault bits, decoded
// blocks). The S7 byte layout and its big-endian codec live in
// rlc/transport/s7/data_block_codec.hpp.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>

namespace rlc {

/// Version of the block layout; first INT of both blocks. Bump on any change.
inline constexpr std::int16_t kBlockLayoutVersion = 1;
inline constexpr int kMaxLegs = 2;       ///< legs per block (leg 0, leg 1)
inline constexpr int kRopesPerLeg = 6;   ///< ropes (drive units) per leg
inline constexpr int kJointsPerLeg = 2;  ///< [hip, knee]

/// Operating mode requested by the controller (command) / executed by the PLC (feedback).
enum class PlcMode : std::int16_t {
  kIdle = 0,        ///< drives without torque (ropes slack at the PLC's pretension)
  kTorque = 1,      ///< drives in torque mode, following the tension setpoints
  kHold = 2,        ///< drives hold their current rope lengths (position mode)
  kFaultReset = 3,  ///< acknowledge PLC faults, then behave as idle
};
inline constexpr std::int16_t kPlcModeCount = 4;

/// Bits of the feedback status word (bit k = value bit k of the WORD, i.e. the
/// TIA slice `status_word.%Xk`; bits 0..7 live in byte offset+1).
namespace plc_status {
inline constexpr std::uint16_t kReady = 1u << 0;            ///< PLC program running, drives powered
inline constexpr std::uint16_t kDrivesEnabled = 1u << 1;    ///< all enabled legs' drives enabled
inline constexpr std::uint16_t kTorqueActive = 1u << 2;     ///< torque mode active
inline constexpr std::uint16_t kEmergencyStop = 1u << 3;    ///< emergency-stop chain open
inline constexpr std::uint16_t kFault = 1u << 4;            ///< any fault bit set
inline constexpr std::uint16_t kWatchdogExpired = 1u << 5;  ///< command sequence stopped changing
inline constexpr std::uint16_t kSetpointClamped = 1u << 6;  ///< PLC limited a tension setpoint
inline constexpr std::uint16_t kReferenced = 1u << 7;       ///< rope lengths referenced (homed)
}  // namespace plc_status

/// Bits of the command fault word (controller → PLC). Any non-zero value asks
/// the PLC to stop applying new setpoints (hold).
namespace controller_fault {
inline constexpr std::uint32_t kGeneric = 1u << 0;            ///< controller fault, unspecified
inline constexpr std::uint32_t kTensionInfeasible = 1u << 1;  ///< tension solver had no solution
inline constexpr std::uint32_t kTrackingLimit = 1u << 2;      ///< tracking error beyond limit
inline constexpr std::uint32_t kFeedbackStale = 1u << 3;      ///< feedback sequence not echoed
inline constexpr std::uint32_t kJointLimit = 1u << 4;         ///< joint range of motion exceeded
}  // namespace controller_fault

/// Bits of the feedback fault word (PLC → controller).
namespace plc_fault {
inline constexpr std::uint32_t kDriveLeg0Mask = 0x3Fu;  ///< bit i: drive unit of rope i, leg 0
inline constexpr std::uint32_t kDriveLeg1Mask = 0x3Fu
                                                << 8;  ///< bit 8+i: drive unit of rope i, leg 1
inline constexpr std::uint32_t kEmergencyStop = 1u << 16;
inline constexpr std::uint32_t kWatchdog = 1u << 17;     ///< command heartbeat lost
inline constexpr std::uint32_t kOverTension = 1u << 18;  ///< measured force above the limit
inline constexpr std::uint32_t kRopeLengthLimit = 1u << 19;
inline constexpr std::uint32_t kBadCommand = 1u << 20;  ///< PLC rejected the command block
}  // namespace plc_fault

// ---------------------------------------------------------------------------
// Decoded blocks.

/// Command block contents (layout_version and reserved are implicit).
template <typename Scalar>
struct BasicCommandBlock {
  using Tensions = Eigen::Matrix<Scalar, kRopesPerLeg, 1>;
  PlcMode mode{PlcMode::kIdle};
  std::int32_t sequence{0};          ///< heartbeat: +1 every control period (wraps)
  std::uint16_t leg_enable_mask{0};  ///< bit k: leg k is driven
  std::uint32_t fault_bits{0};       ///< controller_fault bits
  std::array<Tensions, kMaxLegs> tension_n{Tensions::Zero(), Tensions::Zero()};  ///< [leg](rope), N
};

/// Per-leg part of the feedback block. Joint order [hip, knee].
template <typename Scalar>
struct BasicLegFeedback {
  using Joints = Eigen::Matrix<Scalar, kJointsPerLeg, 1>;
  using Ropes = Eigen::Matrix<Scalar, kRopesPerLeg, 1>;
  Joints joint_angle_rad{Joints::Zero()};
  Joints joint_velocity_rad_s{Joints::Zero()};
  Ropes rope_length_m{Ropes::Zero()};
  Ropes rope_force_n{Ropes::Zero()};
};

/// Feedback block contents (layout_version implicit).
template <typename Scalar>
struct BasicFeedbackBlock {
  PlcMode mode{PlcMode::kIdle};     ///< mode the PLC executes
  std::int32_t sequence_echo{0};    ///< last command sequence the PLC received
  std::int32_t cycle_counter{0};    ///< PLC cycle counter (wraps)
  std::uint16_t status_word{0};     ///< plc_status bits
  std::uint16_t leg_valid_mask{0};  ///< bit k: leg k data valid
  std::uint32_t fault_bits{0};      ///< plc_fault bits
  std::array<BasicLegFeedback<Scalar>, kMaxLegs> leg{};
};

using CommandBlock = BasicCommandBlock<double>;
using FeedbackBlock = BasicFeedbackBlock<double>;

}  // namespace rlc
