// Command and feedback data blocks exchanged with the PLC, layout version 3,
// and their big-endian codec. docs/s7-data-blocks.md mirrors the field tables
// below for the PLC programmer (a test checks that the two agree).
//
// Both blocks live in standard (non-optimised) global DBs: 16-bit and wider
// values start on even byte offsets, all values are big-endian, REAL is
// IEEE-754 binary32. One control period = one write of the command block and
// one read of the feedback block.
#pragma once

#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/s7/big_endian.hpp"
#include "rlc/transport/status.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string_view>

namespace rlc {

// ---------------------------------------------------------------------------
// Field tables (the documented layout).

enum class S7Type : std::uint8_t { kInt, kDInt, kWord, kDWord, kReal };

constexpr std::size_t s7_type_size(S7Type t) noexcept {
  return (t == S7Type::kInt || t == S7Type::kWord) ? 2u : 4u;
}
constexpr std::string_view s7_type_name(S7Type t) noexcept {
  switch (t) {
    case S7Type::kInt:
      return "INT";
    case S7Type::kDInt:
      return "DINT";
    case S7Type::kWord:
      return "WORD";
    case S7Type::kDWord:
      return "DWORD";
    case S7Type::kReal:
      return "REAL";
  }
  return "?";
}

/// One documented field: `count` consecutive values of `type` from `offset`.
struct BlockField {
  std::string_view name;
  std::size_t offset;
  S7Type type;
  std::size_t count;
  std::string_view unit;  ///< "-" when dimensionless
  constexpr std::size_t size_bytes() const noexcept { return s7_type_size(type) * count; }
};

/// Byte offsets of the command block (DB written by the controller).
namespace command_layout {
inline constexpr std::size_t kLayoutVersion = 0;  // INT
inline constexpr std::size_t kMode = 2;           // INT, PlcMode
inline constexpr std::size_t kSequence = 4;       // DINT, heartbeat
inline constexpr std::size_t kLegEnableMask = 8;  // WORD, bit k = leg k
inline constexpr std::size_t kWatchdogMs = 10;    // WORD, ms the command may be trusted
inline constexpr std::size_t kFaultBits = 12;     // DWORD, controller_fault
inline constexpr std::size_t kLeg0 = 16;          // leg[0].tension_n: Array[0..5] of REAL
inline constexpr std::size_t kLegStride = 4 * kRopesPerLeg;
inline constexpr std::size_t kApplyAtCycle = kLeg0 + kMaxLegs * kLegStride;  // DINT, 64
inline constexpr std::size_t kSize = kApplyAtCycle + 4;                      // 68

inline constexpr std::array<BlockField, 9> kFields{{
    {"layout_version", kLayoutVersion, S7Type::kInt, 1, "-"},
    {"mode", kMode, S7Type::kInt, 1, "-"},
    {"sequence", kSequence, S7Type::kDInt, 1, "-"},
    {"leg_enable_mask", kLegEnableMask, S7Type::kWord, 1, "-"},
    {"watchdog_ms", kWatchdogMs, S7Type::kWord, 1, "ms"},
    {"fault_bits", kFaultBits, S7Type::kDWord, 1, "-"},
    {"leg[0].tension_n", kLeg0, S7Type::kReal, kRopesPerLeg, "N"},
    {"leg[1].tension_n", kLeg0 + kLegStride, S7Type::kReal, kRopesPerLeg, "N"},
    {"apply_at_cycle", kApplyAtCycle, S7Type::kDInt, 1, "-"},
}};
}  // namespace command_layout

/// Byte offsets of the feedback block (DB written by the PLC).
namespace feedback_layout {
inline constexpr std::size_t kLayoutVersion = 0;  // INT
inline constexpr std::size_t kMode = 2;           // INT, PlcMode executed
inline constexpr std::size_t kSequenceEcho = 4;   // DINT, last command sequence received
inline constexpr std::size_t kCycleCounter = 8;   // DINT, PLC cycles
inline constexpr std::size_t kStatusWord = 12;    // WORD, plc_status
inline constexpr std::size_t kLegValidMask = 14;  // WORD, bit k = leg k data valid
inline constexpr std::size_t kFaultBits = 16;     // DWORD, plc_fault
inline constexpr std::size_t kLeg0 = 20;          // first leg record
// Offsets inside one leg record:
inline constexpr std::size_t kJointAngle = 0;                                   // 2 REAL, rad
inline constexpr std::size_t kJointVelocity = kJointAngle + 4 * kJointsPerLeg;  // 2 REAL, rad/s
inline constexpr std::size_t kRopeLength = kJointVelocity + 4 * kJointsPerLeg;  // 6 REAL, m
inline constexpr std::size_t kRopeForce = kRopeLength + 4 * kRopesPerLeg;       // 6 REAL, N
inline constexpr std::size_t kLegStride = kRopeForce + 4 * kRopesPerLeg;        // 64
inline constexpr std::size_t kCycleCounterEnd = kLeg0 + kMaxLegs * kLegStride;  // DINT, 148
inline constexpr std::size_t kSize = kCycleCounterEnd + 4;                      // 152

inline constexpr std::array<BlockField, 16> kFields{{
    {"layout_version", kLayoutVersion, S7Type::kInt, 1, "-"},
    {"mode", kMode, S7Type::kInt, 1, "-"},
    {"sequence_echo", kSequenceEcho, S7Type::kDInt, 1, "-"},
    {"cycle_counter", kCycleCounter, S7Type::kDInt, 1, "-"},
    {"status_word", kStatusWord, S7Type::kWord, 1, "-"},
    {"leg_valid_mask", kLegValidMask, S7Type::kWord, 1, "-"},
    {"fault_bits", kFaultBits, S7Type::kDWord, 1, "-"},
    {"leg[0].joint_angle_rad", kLeg0 + kJointAngle, S7Type::kReal, kJointsPerLeg, "rad"},
    {"leg[0].joint_velocity_rad_s", kLeg0 + kJointVelocity, S7Type::kReal, kJointsPerLeg, "rad/s"},
    {"leg[0].rope_length_m", kLeg0 + kRopeLength, S7Type::kReal, kRopesPerLeg, "m"},
    {"leg[0].rope_force_n", kLeg0 + kRopeForce, S7Type::kReal, kRopesPerLeg, "N"},
    {"leg[1].joint_angle_rad", kLeg0 + kLegStride + kJointAngle, S7Type::kReal, kJointsPerLeg,
     "rad"},
    {"leg[1].joint_velocity_rad_s", kLeg0 + kLegStride + kJointVelocity, S7Type::kReal,
     kJointsPerLeg, "rad/s"},
    {"leg[1].rope_length_m", kLeg0 + kLegStride + kRopeLength, S7Type::kReal, kRopesPerLeg, "m"},
    {"leg[1].rope_force_n", kLeg0 + kLegStride + kRopeForce, S7Type::kReal, kRopesPerLeg, "N"},
    {"cycle_counter_end", kCycleCounterEnd, S7Type::kDInt, 1, "-"},
}};
}  // namespace feedback_layout

/// True when the fields follow each other without gap or overlap, every
/// 16-bit-or-wider value sits on an even offset (standard DB rule) and the
/// last field ends at `size`.
template <std::size_t N>
constexpr bool is_standard_db_layout(const std::array<BlockField, N>& fields,
                                     std::size_t size) noexcept {
  std::size_t end = 0;
  for (const auto& f : fields) {
    if (f.offset % 2 != 0 || f.offset != end || f.count == 0) return false;
    end = f.offset + f.size_bytes();
  }
  return end == size;
}
static_assert(is_standard_db_layout(command_layout::kFields, command_layout::kSize));
static_assert(is_standard_db_layout(feedback_layout::kFields, feedback_layout::kSize));
static_assert(command_layout::kSize == 68 && feedback_layout::kSize == 152);

using CommandBuffer = std::array<std::uint8_t, command_layout::kSize>;
using FeedbackBuffer = std::array<std::uint8_t, feedback_layout::kSize>;

// ---------------------------------------------------------------------------
// Codec. On failure the output is left untouched.

namespace detail {

inline constexpr std::uint16_t kLegMaskAll = (1u << kMaxLegs) - 1u;
inline constexpr std::uint16_t kMinWatchdogMs = 1;  ///< command watchdog_ms range (ms)
inline constexpr std::uint16_t kMaxWatchdogMs = 1000;

constexpr bool valid_mode(std::int16_t m) noexcept {
  return m >= 0 && m < kPlcModeCount;
}

/// Writes `v` as REAL; fails on NaN/Inf or a magnitude beyond float range.
template <typename Scalar>
inline CodecStatus put_real(std::uint8_t* p, Scalar v) noexcept {
  if (!std::isfinite(v)) return CodecStatus::kNonFinite;
  const float f = static_cast<float>(v);
  if (!std::isfinite(f)) return CodecStatus::kOutOfRange;
  be::put_f32(p, f);
  return CodecStatus::kOk;
}

/// Reads a REAL; fails on NaN/Inf.
template <typename Scalar>
inline CodecStatus get_real(const std::uint8_t* p, Scalar& v) noexcept {
  const float f = be::get_f32(p);
  if (!std::isfinite(f)) return CodecStatus::kNonFinite;
  v = static_cast<Scalar>(f);
  return CodecStatus::kOk;
}

template <typename Scalar, int N>
inline CodecStatus put_reals(std::uint8_t* p, const Eigen::Matrix<Scalar, N, 1>& v) noexcept {
  for (int i = 0; i < N; ++i)
    if (const auto s = put_real(p + 4 * i, v[i]); s != CodecStatus::kOk) return s;
  return CodecStatus::kOk;
}

template <typename Scalar, int N>
inline CodecStatus get_reals(const std::uint8_t* p, Eigen::Matrix<Scalar, N, 1>& v) noexcept {
  for (int i = 0; i < N; ++i)
    if (const auto s = get_real(p + 4 * i, v[i]); s != CodecStatus::kOk) return s;
  return CodecStatus::kOk;
}

}  // namespace detail

/// Encodes a command block (writes the layout version). kOutOfRange for a
/// watchdog_ms outside 1..1000.
template <typename Scalar>
CodecStatus encode(const BasicCommandBlock<Scalar>& in, CommandBuffer& out) noexcept {
  namespace L = command_layout;
  const auto mode = static_cast<std::int16_t>(in.mode);
  if (!detail::valid_mode(mode)) return CodecStatus::kBadMode;
  if ((in.leg_enable_mask & ~detail::kLegMaskAll) != 0) return CodecStatus::kBadLegMask;
  if (in.watchdog_ms < detail::kMinWatchdogMs || in.watchdog_ms > detail::kMaxWatchdogMs)
    return CodecStatus::kOutOfRange;
  CommandBuffer b{};
  be::put_i16(&b[L::kLayoutVersion], kBlockLayoutVersion);
  be::put_i16(&b[L::kMode], mode);
  be::put_i32(&b[L::kSequence], in.sequence);
  be::put_u16(&b[L::kLegEnableMask], in.leg_enable_mask);
  be::put_u16(&b[L::kWatchdogMs], in.watchdog_ms);
  be::put_u32(&b[L::kFaultBits], in.fault_bits);
  for (int k = 0; k < kMaxLegs; ++k)
    if (const auto s = detail::put_reals(&b[L::kLeg0 + k * L::kLegStride], in.tension_n[k]);
        s != CodecStatus::kOk)
      return s;
  be::put_i32(&b[L::kApplyAtCycle], in.apply_at_cycle);
  out = b;
  return CodecStatus::kOk;
}

/// Decodes a command block (the PLC side; used by stand-in PLCs and tests).
template <typename Scalar>
CodecStatus decode(const CommandBuffer& in, BasicCommandBlock<Scalar>& out) noexcept {
  namespace L = command_layout;
  if (be::get_i16(&in[L::kLayoutVersion]) != kBlockLayoutVersion)
    return CodecStatus::kBadLayoutVersion;
  const std::int16_t mode = be::get_i16(&in[L::kMode]);
  if (!detail::valid_mode(mode)) return CodecStatus::kBadMode;
  BasicCommandBlock<Scalar> c;
  c.mode = static_cast<PlcMode>(mode);
  c.sequence = be::get_i32(&in[L::kSequence]);
  c.leg_enable_mask = be::get_u16(&in[L::kLegEnableMask]);
  if ((c.leg_enable_mask & ~detail::kLegMaskAll) != 0) return CodecStatus::kBadLegMask;
  c.watchdog_ms = be::get_u16(&in[L::kWatchdogMs]);
  if (c.watchdog_ms < detail::kMinWatchdogMs || c.watchdog_ms > detail::kMaxWatchdogMs)
    return CodecStatus::kOutOfRange;
  c.fault_bits = be::get_u32(&in[L::kFaultBits]);
  for (int k = 0; k < kMaxLegs; ++k)
    if (const auto s = detail::get_reals(&in[L::kLeg0 + k * L::kLegStride], c.tension_n[k]);
        s != CodecStatus::kOk)
      return s;
  c.apply_at_cycle = be::get_i32(&in[L::kApplyAtCycle]);
  out = c;
  return CodecStatus::kOk;
}

/// Encodes a feedback block (the PLC side; used by stand-in PLCs and tests).
template <typename Scalar>
CodecStatus encode(const BasicFeedbackBlock<Scalar>& in, FeedbackBuffer& out) noexcept {
  namespace L = feedback_layout;
  const auto mode = static_cast<std::int16_t>(in.mode);
  if (!detail::valid_mode(mode)) return CodecStatus::kBadMode;
  if ((in.leg_valid_mask & ~detail::kLegMaskAll) != 0) return CodecStatus::kBadLegMask;
  FeedbackBuffer b{};
  be::put_i16(&b[L::kLayoutVersion], kBlockLayoutVersion);
  be::put_i16(&b[L::kMode], mode);
  be::put_i32(&b[L::kSequenceEcho], in.sequence_echo);
  be::put_i32(&b[L::kCycleCounter], in.cycle_counter);
  be::put_u16(&b[L::kStatusWord], in.status_word);
  be::put_u16(&b[L::kLegValidMask], in.leg_valid_mask);
  be::put_u32(&b[L::kFaultBits], in.fault_bits);
  for (int k = 0; k < kMaxLegs; ++k) {
    std::uint8_t* leg = &b[L::kLeg0 + k * L::kLegStride];
    const auto& f = in.leg[k];
    CodecStatus s = detail::put_reals(leg + L::kJointAngle, f.joint_angle_rad);
    if (s == CodecStatus::kOk)
      s = detail::put_reals(leg + L::kJointVelocity, f.joint_velocity_rad_s);
    if (s == CodecStatus::kOk) s = detail::put_reals(leg + L::kRopeLength, f.rope_length_m);
    if (s == CodecStatus::kOk) s = detail::put_reals(leg + L::kRopeForce, f.rope_force_n);
    if (s != CodecStatus::kOk) return s;
  }
  be::put_i32(&b[L::kCycleCounterEnd], in.cycle_counter);  // written last by the PLC
  out = b;
  return CodecStatus::kOk;
}

/// Decodes a feedback block: checks the layout version, that the block is not
/// torn (cycle_counter at both ends equal: the PLC writes the first one first
/// and the last one last in the same scan, so a read that spans a scan's update
/// sees them differ — kTornBlock), the mode, the leg mask and that every REAL
/// is finite.
template <typename Scalar>
CodecStatus decode(const FeedbackBuffer& in, BasicFeedbackBlock<Scalar>& out) noexcept {
  namespace L = feedback_layout;
  if (be::get_i16(&in[L::kLayoutVersion]) != kBlockLayoutVersion)
    return CodecStatus::kBadLayoutVersion;
  if (be::get_i32(&in[L::kCycleCounter]) != be::get_i32(&in[L::kCycleCounterEnd]))
    return CodecStatus::kTornBlock;
  const std::int16_t mode = be::get_i16(&in[L::kMode]);
  if (!detail::valid_mode(mode)) return CodecStatus::kBadMode;
  BasicFeedbackBlock<Scalar> f;
  f.mode = static_cast<PlcMode>(mode);
  f.sequence_echo = be::get_i32(&in[L::kSequenceEcho]);
  f.cycle_counter = be::get_i32(&in[L::kCycleCounter]);
  f.status_word = be::get_u16(&in[L::kStatusWord]);
  f.leg_valid_mask = be::get_u16(&in[L::kLegValidMask]);
  if ((f.leg_valid_mask & ~detail::kLegMaskAll) != 0) return CodecStatus::kBadLegMask;
  f.fault_bits = be::get_u32(&in[L::kFaultBits]);
  for (int k = 0; k < kMaxLegs; ++k) {
    const std::uint8_t* leg = &in[L::kLeg0 + k * L::kLegStride];
    auto& g = f.leg[k];
    CodecStatus s = detail::get_reals(leg + L::kJointAngle, g.joint_angle_rad);
    if (s == CodecStatus::kOk)
      s = detail::get_reals(leg + L::kJointVelocity, g.joint_velocity_rad_s);
    if (s == CodecStatus::kOk) s = detail::get_reals(leg + L::kRopeLength, g.rope_length_m);
    if (s == CodecStatus::kOk) s = detail::get_reals(leg + L::kRopeForce, g.rope_force_n);
    if (s != CodecStatus::kOk) return s;
  }
  out = f;
  return CodecStatus::kOk;
}

/// What a transport reports for a feedback block that decoded with `s`: a torn
/// block is no fresh feedback (kTornBlock), any other failure a bad block.
constexpr TransportStatus transport_status(CodecStatus s) noexcept {
  if (s == CodecStatus::kOk) return TransportStatus::kOk;
  return s == CodecStatus::kTornBlock ? TransportStatus::kTornBlock : TransportStatus::kBadBlock;
}

}  // namespace rlc
