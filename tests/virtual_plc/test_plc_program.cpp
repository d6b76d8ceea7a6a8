// The C++ twin of the PLC program against the PLC spec (layout version 3):
// the mode table rows 1-12, the command watchdog, the command checks, clamping,
// interlocks, the speed limit, scaling and the feedback bytes. Expected values
// come from the spec (offsets, bit numbers, formulas worked by hand), written
// here as literals, not from the header's constants. Bytes are written and read
// with the test's own big-endian helpers.
#include "rlc/virtual_plc/plc_program.hpp"

#include "alloc_counter.hpp"
#include "config_error.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <ostream>
#include <string>

namespace {

namespace vp = rlc::virtual_plc;
using vp::DriveMode;
using vp::PlcState;

constexpr std::uint32_t bit(int k) {
  return 1u << k;
}

// --- independent big-endian helpers -------------------------------------
void w16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v / 256u);
  p[1] = static_cast<std::uint8_t>(v % 256u);
}
void w32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 3; i >= 0; --i, v /= 256u) p[i] = static_cast<std::uint8_t>(v % 256u);
}
void wreal(std::uint8_t* p, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  w32(p, u);
}
std::uint32_t r32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v = v * 256u + p[i];
  return v;
}
std::uint16_t r16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] * 256u + p[1]);
}
float rreal(const std::uint8_t* p) {
  const std::uint32_t u = r32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

/// DB100 contents as the PC writes them (spec command table, offsets 0..67).
struct Cmd {
  std::int16_t layout_version = 3;
  std::int16_t mode = 0;
  std::int32_t sequence = 0;
  std::uint16_t leg_enable_mask = 0b01;
  std::uint16_t watchdog_ms = 100;
  std::uint32_t fault_bits = 0;
  std::array<std::array<float, 6>, 2> tension_n{{{50, 50, 50, 50, 50, 50}, {0, 0, 0, 0, 0, 0}}};
  std::int32_t apply_at_cycle = 0;  // at or before the PLC's counter: at once

  std::array<std::uint8_t, 68> bytes() const {
    std::array<std::uint8_t, 68> b{};
    w16(&b[0], static_cast<std::uint16_t>(layout_version));
    w16(&b[2], static_cast<std::uint16_t>(mode));
    w32(&b[4], static_cast<std::uint32_t>(sequence));
    w16(&b[8], leg_enable_mask);
    w16(&b[10], watchdog_ms);
    w32(&b[12], fault_bits);
    for (int k = 0; k < 2; ++k)
      for (int i = 0; i < 6; ++i) wreal(&b[16 + 24 * k + 4 * i], tension_n[k][i]);
    w32(&b[64], static_cast<std::uint32_t>(apply_at_cycle));
    return b;
  }
};

// Commissioning values of the rig: T_pre 10 N, 400 N, 0.0125 N·m/N, 3.3 N·m at
// 10 V, 0.5 m/s for 20 ms, 450 N, enable 100 ms, homing 200 ms, lengths 0.2..3 m.
vp::PlcParameters rig_parameters() {
  vp::PlcParameters p;
  p.watchdog_max_ms = 100;
  p.pretension_n = 10;
  p.max_tension_n = 400;
  p.tension_to_torque_nm_per_n = 0.0125;
  p.torque_scale_nominal_nm = 3.3;
  p.max_rope_speed_m_s = 0.5;
  p.overspeed_time_ms = 20;
  p.force_limit_n = 450;
  p.enable_time_ms = 100;
  p.homing_time_ms = 200;
  for (auto& leg : p.rope_length_min_m) leg.fill(0.2);
  for (auto& leg : p.rope_length_max_m) leg.fill(3.0);
  return p;
}

vp::PlcInputs healthy_inputs() {
  vp::PlcInputs in;
  in.drives_powered = true;
  in.estop_closed = true;
  in.treadmill_ok = true;
  for (int k = 0; k < 2; ++k) {
    auto& leg = in.leg[k];
    leg.encoders_valid = true;
    leg.joint_angle_rad = {0.1 + k, -0.2};
    leg.joint_velocity_rad_s = {0.5, -0.25};
    for (int i = 0; i < 6; ++i) {
      leg.rope_length_m[i] = 1.0 + 0.125 * i;
      leg.rope_force_n[i] = 10.0 + i;
    }
  }
  return in;
}

/// A PLC scanned every 1 ms (scan n at t = n ms) by a PC that bumps the
/// sequence every scan while `alive`.
struct Rig {
  vp::PlcProgram plc{rig_parameters()};
  vp::PlcInputs in = healthy_inputs();
  Cmd cmd;
  bool alive = true;
  int n = 0;
  vp::PlcOutputs out;
  std::array<std::uint8_t, 152> fb{};

  double now() const { return n * 1e-3; }
  void step() {
    if (alive) ++cmd.sequence;
    const auto b = cmd.bytes();
    plc.scan(now(), b, in, out, fb);
    ++n;
  }
  void steps(int count) {
    for (int i = 0; i < count; ++i) step();
  }
  /// Power-on: drives enabled at 100 ms, referenced 200 ms later (t = 300 ms).
  void bring_up() {
    steps(301);
    ASSERT_TRUE(plc.referenced());
    ASSERT_TRUE(plc.drives_enabled());
  }
  void enter(PlcState s) {
    bring_up();
    cmd.mode = s == PlcState::kTorque ? 1 : s == PlcState::kHold ? 2 : 0;
    step();
    ASSERT_EQ(plc.mode(), s);
  }
  std::uint16_t status() const { return r16(&fb[12]); }
  std::uint32_t faults() const { return r32(&fb[16]); }
  std::int16_t mode_executed() const { return static_cast<std::int16_t>(r16(&fb[2])); }
  std::int32_t sequence_echo() const { return static_cast<std::int32_t>(r32(&fb[4])); }
  bool all_drives(DriveMode m) const {
    for (const auto& leg : out.drive)
      for (const auto& d : leg)
        if (d.mode != m) return false;
    return true;
  }
};

// --- mode table ---------------------------------------------------------

TEST(PlcModeTable, Row1EstopOpenGoesToFaultWithStoInTheSameScan) {
  for (PlcState from : {PlcState::kIdle, PlcState::kTorque, PlcState::kHold}) {
    Rig r;
    r.enter(from);
    r.in.estop_closed = false;
    r.step();
    EXPECT_EQ(r.plc.mode(), PlcState::kFault);
    EXPECT_EQ(r.plc.last_row(), 1);
    EXPECT_TRUE(r.all_drives(DriveMode::kSto));
    for (const auto& leg : r.out.drive)
      for (const auto& d : leg) EXPECT_EQ(d.analog_setpoint, 0);
    EXPECT_NE(r.faults() & bit(16), 0u);
    EXPECT_NE(r.status() & bit(3), 0u);
    EXPECT_EQ(r.mode_executed(), 0);  // FAULT with STO -> 0
    EXPECT_FALSE(r.out.treadmill_enable);
  }
}

TEST(PlcModeTable, Row1FirstMatchWinsOverEveryOtherRow) {
  vp::ModeInputs in;
  in.estop_closed = false;
  in.latched_faults = bit(2);
  in.command_mode = 3;
  for (PlcState from : {PlcState::kIdle, PlcState::kTorque, PlcState::kHold, PlcState::kFault}) {
    const auto t = vp::mode_transition(from, in);
    EXPECT_EQ(t.row, 1);
    EXPECT_EQ(t.to, PlcState::kFault);
    EXPECT_TRUE(t.sto);
  }
}

TEST(PlcModeTable, Row2LatchedFaultGoesToFaultAndHolds) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.in.leg[0].drive_fault[2] = true;  // drive of rope 2, leg 0 -> bit 2
  r.in.leg[1].drive_fault[0] = true;  // drive of rope 0, leg 1 -> bit 8
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kFault);
  EXPECT_EQ(r.plc.last_row(), 2);
  EXPECT_EQ(r.faults(), bit(2) | bit(8));
  EXPECT_TRUE(r.all_drives(DriveMode::kHold));
  EXPECT_DOUBLE_EQ(r.out.drive[0][3].hold_length_m, 1.0 + 0.125 * 3);  // present length
  EXPECT_EQ(r.mode_executed(), 2);                                     // FAULT, drives hold -> 2
  EXPECT_NE(r.status() & bit(8), 0u);
  EXPECT_NE(r.status() & bit(4), 0u);
  EXPECT_FALSE(r.out.treadmill_enable);
}

TEST(PlcModeTable, Row3FaultResetWithCauseGoneGoesToIdleAndClears) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.in.leg[0].drive_fault[2] = true;
  r.step();
  r.in.leg[0].drive_fault[2] = false;
  r.cmd.mode = 3;
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kIdle);
  EXPECT_EQ(r.plc.last_row(), 3);
  EXPECT_EQ(r.faults(), 0u);
  EXPECT_EQ(r.status() & bit(4), 0u);
  EXPECT_TRUE(r.out.treadmill_enable);
}

TEST(PlcModeTable, Row4FaultStaysWhileCausePresentOrWithoutReset) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.in.leg[0].drive_fault[2] = true;
  r.step();
  r.cmd.mode = 3;  // reset while the drive is still faulted
  r.steps(5);
  EXPECT_EQ(r.plc.mode(), PlcState::kFault);
  EXPECT_EQ(r.plc.last_row(), 4);
  EXPECT_NE(r.faults() & bit(2), 0u);
  r.in.leg[0].drive_fault[2] = false;
  r.cmd.mode = 1;  // cause gone, but no reset
  r.steps(5);
  EXPECT_EQ(r.plc.mode(), PlcState::kFault);
  EXPECT_EQ(r.plc.last_row(), 4);
  EXPECT_TRUE(r.all_drives(DriveMode::kHold));
}

TEST(PlcModeTable, Row5IdleToTorqueFollowsSetpoints) {
  Rig r;
  r.bring_up();
  r.cmd.mode = 1;
  r.cmd.tension_n[0] = {20, 30, 40, 50, 60, 70};
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kTorque);
  EXPECT_EQ(r.plc.last_row(), 5);
  EXPECT_TRUE(r.all_drives(DriveMode::kTorque));
  for (int i = 0; i < 6; ++i) EXPECT_FLOAT_EQ(r.out.drive[0][i].tension_setpoint_n, 20 + 10 * i);
  for (int i = 0; i < 6; ++i) EXPECT_FLOAT_EQ(r.out.drive[1][i].tension_setpoint_n, 10);  // T_pre
  EXPECT_NE(r.status() & bit(2), 0u);
  EXPECT_EQ(r.mode_executed(), 1);
}

TEST(PlcModeTable, Row6TorqueRequestWithoutPreconditionStaysIdleWithBit23) {
  Rig r;
  r.steps(50);  // not enabled, not referenced yet
  r.cmd.mode = 1;
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kIdle);
  EXPECT_EQ(r.plc.last_row(), 6);
  EXPECT_NE(r.faults() & bit(23), 0u);
  EXPECT_EQ(r.plc.latched_faults(), 0u);  // not latched
  // A missing precondition other than referenced/enabled: row 6 without bit 23.
  Rig q;
  q.bring_up();
  q.cmd.mode = 1;
  q.cmd.fault_bits = bit(1);
  q.step();
  EXPECT_EQ(q.plc.last_row(), 6);
  EXPECT_EQ(q.plc.mode(), PlcState::kIdle);
  EXPECT_EQ(q.faults(), 0u);
}

TEST(PlcModeTable, Row7IdleToHold) {
  Rig r;
  r.bring_up();
  r.cmd.mode = 2;
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kHold);
  EXPECT_EQ(r.plc.last_row(), 7);
  EXPECT_TRUE(r.all_drives(DriveMode::kHold));
  EXPECT_DOUBLE_EQ(r.out.drive[1][5].hold_length_m, 1.625);
  EXPECT_NE(r.status() & bit(8), 0u);
  EXPECT_EQ(r.mode_executed(), 2);
}

TEST(PlcModeTable, Row8TorqueToIdleGoesToPretension) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.cmd.mode = 0;
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kIdle);
  EXPECT_EQ(r.plc.last_row(), 8);
  for (const auto& leg : r.out.drive)
    for (const auto& d : leg) {
      EXPECT_EQ(d.mode, DriveMode::kTorque);
      EXPECT_FLOAT_EQ(d.tension_setpoint_n, 10);
    }
  EXPECT_EQ(r.mode_executed(), 0);
}

TEST(PlcModeTable, Row9TorqueToHoldOnModeTwoOrControllerFault) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.cmd.mode = 2;
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kHold);
  EXPECT_EQ(r.plc.last_row(), 9);
  Rig q;
  q.enter(PlcState::kTorque);
  q.cmd.fault_bits = bit(5);  // rope force mismatch seen by the PC
  q.step();
  EXPECT_EQ(q.plc.mode(), PlcState::kHold);
  EXPECT_EQ(q.plc.last_row(), 9);
  EXPECT_TRUE(q.all_drives(DriveMode::kHold));
}

TEST(PlcModeTable, Row10HoldToTorque) {
  Rig r;
  r.enter(PlcState::kHold);
  r.cmd.mode = 1;
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kTorque);
  EXPECT_EQ(r.plc.last_row(), 10);
}

TEST(PlcModeTable, Row11HoldToIdle) {
  Rig r;
  r.enter(PlcState::kHold);
  r.cmd.mode = 0;
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kIdle);
  EXPECT_EQ(r.plc.last_row(), 11);
}

TEST(PlcModeTable, Row12OtherwiseUnchanged) {
  for (PlcState s : {PlcState::kIdle, PlcState::kTorque, PlcState::kHold}) {
    Rig r;
    r.enter(s);
    r.steps(10);  // same command
    EXPECT_EQ(r.plc.mode(), s);
    EXPECT_EQ(r.plc.last_row(), 12);
  }
  Rig h;  // HOLD, torque requested with a controller fault: stays HOLD (row 10 needs fault_bits 0)
  h.enter(PlcState::kHold);
  h.cmd.mode = 1;
  h.cmd.fault_bits = bit(0);
  h.step();
  EXPECT_EQ(h.plc.mode(), PlcState::kHold);
  EXPECT_EQ(h.plc.last_row(), 12);
}

// Decided point: mode 3 outside FAULT acts as mode 0 (rows 8, 11), so TORQUE
// and HOLD never continue under a command whose watchdog is disarmed.
TEST(PlcModeTable, FaultResetOutsideFaultActsAsIdle) {
  for (PlcState s : {PlcState::kTorque, PlcState::kHold}) {
    Rig r;
    r.enter(s);
    r.cmd.mode = 3;
    r.step();
    EXPECT_EQ(r.plc.mode(), PlcState::kIdle);
    EXPECT_EQ(r.plc.last_row(), s == PlcState::kTorque ? 8 : 11);
  }
}

// --- command watchdog ---------------------------------------------------

TEST(PlcWatchdog, NeverArmedInIdle) {
  Rig r;
  r.bring_up();
  r.alive = false;
  r.steps(2000);
  EXPECT_EQ(r.plc.mode(), PlcState::kIdle);
  EXPECT_FALSE(r.plc.watchdog_expired());
  EXPECT_EQ(r.faults(), 0u);
  EXPECT_EQ(r.status() & bit(5), 0u);
}

TEST(PlcWatchdog, PcEndingWithModeZeroNeverTrips) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.cmd.mode = 0;
  r.step();
  r.alive = false;
  r.steps(2000);
  EXPECT_EQ(r.plc.mode(), PlcState::kIdle);
  EXPECT_EQ(r.faults(), 0u);
}

/// Stops the heartbeat after the scan at n0 (the last sequence change) and
/// checks expiry relative to n0: not at +limit-1 ms, not at +limit ms (not
/// "longer than"), yes at +limit+1 ms.
void expect_expiry_after(Rig& r, int limit_ms) {
  const int n0 = r.n - 1;  // scan of the last sequence change
  r.alive = false;
  while (r.n < n0 + limit_ms - 1) r.step();
  r.step();  // scan at n0 + limit - 1
  EXPECT_FALSE(r.plc.watchdog_expired()) << "one scan before";
  r.step();  // scan at n0 + limit
  EXPECT_FALSE(r.plc.watchdog_expired()) << "at exactly the limit";
  EXPECT_NE(r.plc.mode(), PlcState::kFault);
  r.step();  // scan at n0 + limit + 1
  EXPECT_TRUE(r.plc.watchdog_expired()) << "one scan after";
  EXPECT_NE(r.faults() & bit(17), 0u);
  EXPECT_NE(r.status() & bit(5), 0u);
  EXPECT_EQ(r.plc.mode(), PlcState::kFault);
  EXPECT_EQ(r.plc.last_row(), 2);
}

TEST(PlcWatchdog, ExpiresAfterTheCommandsWatchdogMs) {
  Rig r;
  r.cmd.watchdog_ms = 50;  // min(50, 100) = 50 ms
  r.enter(PlcState::kTorque);
  expect_expiry_after(r, 50);
}

TEST(PlcWatchdog, CappedByWatchdogMaxMs) {
  Rig r;
  r.cmd.watchdog_ms = 1000;  // min(1000, 100) = 100 ms
  r.enter(PlcState::kTorque);
  expect_expiry_after(r, 100);
}

TEST(PlcWatchdog, ArmedInHold) {
  Rig r;
  r.cmd.watchdog_ms = 30;
  r.enter(PlcState::kHold);
  expect_expiry_after(r, 30);
}

TEST(PlcWatchdog, StatusBitFiveClearedOnlyByFaultReset) {
  Rig r;
  r.cmd.watchdog_ms = 20;
  r.enter(PlcState::kTorque);
  r.alive = false;
  r.steps(25);
  ASSERT_TRUE(r.plc.watchdog_expired());
  r.alive = true;
  r.cmd.mode = 0;  // fresh commands, mode 0: still expired
  r.steps(500);
  EXPECT_NE(r.status() & bit(5), 0u);
  EXPECT_EQ(r.plc.mode(), PlcState::kFault);
  r.cmd.mode = 3;
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kIdle);
  EXPECT_EQ(r.status() & bit(5), 0u);
  EXPECT_EQ(r.faults(), 0u);
  r.alive = false;  // mode 3 disarms: no re-expiry
  r.steps(500);
  EXPECT_FALSE(r.plc.watchdog_expired());
  r.alive = true;  // re-armed by a new torque command
  r.cmd.mode = 1;
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kTorque);
}

// --- command checks -----------------------------------------------------

struct RejectCase {
  const char* name;
  std::function<void(Cmd&)> mutate;
  vp::CommandCheck expected;
};

void PrintTo(const RejectCase& c, std::ostream* os) {
  *os << c.name;
}

class PlcCommandCheck : public ::testing::TestWithParam<RejectCase> {};

TEST_P(PlcCommandCheck, RejectedBlockIsNotTakenOverAndLatchesBit20) {
  const RejectCase& c = GetParam();
  Rig r;
  r.enter(PlcState::kTorque);
  const std::int32_t taken = r.cmd.sequence;
  Cmd bad = r.cmd;
  bad.sequence = taken + 1;
  bad.tension_n[0][0] = 123;
  c.mutate(bad);
  vp::PlcCommand decoded;
  decoded.sequence = -7;
  const auto bytes = bad.bytes();
  EXPECT_EQ(vp::check_command(bytes, 1000, 50, decoded), c.expected);
  EXPECT_EQ(decoded.sequence, -7);  // untouched
  r.cmd = bad;
  r.alive = false;
  r.step();
  EXPECT_NE(r.faults() & bit(20), 0u);
  EXPECT_EQ(r.sequence_echo(), taken);
  EXPECT_FLOAT_EQ(r.plc.command().tension_n[0][0], 50);  // previous setpoints kept
  EXPECT_EQ(r.plc.mode(), PlcState::kFault);
}

INSTANTIATE_TEST_SUITE_P(
    Spec, PlcCommandCheck,
    ::testing::Values(
        RejectCase{"LayoutVersion1", [](Cmd& c) { c.layout_version = 1; },
                   vp::CommandCheck::kBadLayoutVersion},
        RejectCase{"Mode4", [](Cmd& c) { c.mode = 4; }, vp::CommandCheck::kBadMode},
        RejectCase{"ModeMinus1", [](Cmd& c) { c.mode = -1; }, vp::CommandCheck::kBadMode},
        RejectCase{"MaskBit2", [](Cmd& c) { c.leg_enable_mask = 0b101; },
                   vp::CommandCheck::kBadLegMask},
        RejectCase{"WatchdogMs0", [](Cmd& c) { c.watchdog_ms = 0; },
                   vp::CommandCheck::kBadWatchdogTime},
        RejectCase{"WatchdogMs1001", [](Cmd& c) { c.watchdog_ms = 1001; },
                   vp::CommandCheck::kBadWatchdogTime},
        RejectCase{"NaNTensionEnabledLeg",
                   [](Cmd& c) { c.tension_n[0][4] = std::numeric_limits<float>::quiet_NaN(); },
                   vp::CommandCheck::kBadTension},
        RejectCase{"InfTensionEnabledLeg1",
                   [](Cmd& c) {
                     c.leg_enable_mask = 0b11;
                     c.tension_n[1] = {50, 50, 50, 50, 50, 50};
                     c.tension_n[1][2] = std::numeric_limits<float>::infinity();
                   },
                   vp::CommandCheck::kBadTension},
        RejectCase{"NegativeTensionEnabledLeg", [](Cmd& c) { c.tension_n[0][1] = -1.0f; },
                   vp::CommandCheck::kBadTension},
        // The rig's counter reports 1000 at the check: 51 cycles ahead of it.
        RejectCase{"ApplyAtCycleJustBeyondTheLead",
                   [](Cmd& c) {
                     c.mode = 1;
                     c.apply_at_cycle = 1000 + 51;
                   },
                   vp::CommandCheck::kBadApplyCycle}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(PlcCommandCheckAccepts, NaNInDisabledLegAndWatchdogBounds) {
  const auto accepted = [](const Cmd& c) {
    vp::PlcCommand out;
    const auto b = c.bytes();
    return vp::check_command(b, 1000, 50, out) == vp::CommandCheck::kOk &&
           out.sequence == c.sequence;
  };
  Cmd c;
  c.sequence = 42;
  c.tension_n[1][3] = std::numeric_limits<float>::quiet_NaN();  // leg 1 not in the mask
  EXPECT_TRUE(accepted(c));
  c.watchdog_ms = 1;
  EXPECT_TRUE(accepted(c));
  c.watchdog_ms = 1000;
  EXPECT_TRUE(accepted(c));
  c.mode = 3;
  c.leg_enable_mask = 0b10;
  c.tension_n[0][0] = std::numeric_limits<float>::quiet_NaN();  // leg 0 now disabled
  c.tension_n[1] = {0, 0, 0, 0, 0, 0};
  EXPECT_TRUE(accepted(c));
  c.apply_at_cycle = 1000 + 51;  // beyond the lead, but only a torque command is timed
  EXPECT_TRUE(accepted(c));
  c = Cmd{};
  c.mode = 1;
  c.apply_at_cycle = 1000 + 50;  // exactly max_apply_lead_cycles ahead
  EXPECT_TRUE(accepted(c));
  c.apply_at_cycle = 1000 - 100000;  // long past: at once
  EXPECT_TRUE(accepted(c));

  Rig r;  // through the program: taken over, no fault
  r.enter(PlcState::kTorque);
  r.cmd.tension_n[1][3] = std::numeric_limits<float>::quiet_NaN();
  r.step();
  EXPECT_EQ(r.faults(), 0u);
  EXPECT_EQ(r.sequence_echo(), r.cmd.sequence);
  EXPECT_FLOAT_EQ(r.out.drive[1][3].tension_setpoint_n, 10);  // disabled leg: T_pre
}

// --- clamp, refusal, interlocks -----------------------------------------

TEST(PlcSetpoints, ClampToPretensionAndMaxTensionSetsStatusBit6) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.cmd.tension_n[0] = {399.9f, 400.0f, 50, 50, 50, 10.0f};
  r.step();
  EXPECT_FLOAT_EQ(r.out.drive[0][0].tension_setpoint_n, 399.9f);
  EXPECT_FLOAT_EQ(r.out.drive[0][1].tension_setpoint_n, 400.0f);
  EXPECT_FLOAT_EQ(r.out.drive[0][5].tension_setpoint_n, 10.0f);
  EXPECT_EQ(r.status() & bit(6), 0u) << "399.9, 400 and T_pre are not clamped";
  r.cmd.tension_n[0] = {50, 50, 400.1f, 50, 50, 50};
  r.step();
  EXPECT_FLOAT_EQ(r.out.drive[0][2].tension_setpoint_n, 400.0f);
  EXPECT_NE(r.status() & bit(6), 0u);
  r.cmd.tension_n[0] = {50, 50, 50, 9.5f, 50, 50};  // below T_pre = 10 N
  r.step();
  EXPECT_FLOAT_EQ(r.out.drive[0][3].tension_setpoint_n, 10.0f);
  EXPECT_NE(r.status() & bit(6), 0u);
  r.cmd.tension_n[0] = {50, 50, 50, 50, 50, 50};
  r.step();
  EXPECT_EQ(r.status() & bit(6), 0u) << "bit 6 is per scan";
}

TEST(PlcSetpoints, TorqueRefusedWhileNotReferenced) {
  Rig r;
  r.cmd.mode = 1;
  r.steps(299);  // referenced at t = 300 ms
  EXPECT_EQ(r.plc.mode(), PlcState::kIdle);
  EXPECT_NE(r.faults() & bit(23), 0u);
  EXPECT_EQ(r.status() & bit(7), 0u);
  EXPECT_EQ(r.status() & bit(2), 0u);
  EXPECT_EQ(r.plc.latched_faults(), 0u);
  for (const auto& d : r.out.drive[0]) EXPECT_FLOAT_EQ(d.tension_setpoint_n, 10);  // no 50 N
  r.cmd.mode = 0;  // the request ends: bit 23 goes
  r.step();
  EXPECT_EQ(r.faults() & bit(23), 0u);
}

TEST(PlcSetpoints, TorqueRefusedWhileDrivesNotEnabled) {
  Rig r;
  r.bring_up();
  r.in.estop_closed = false;  // STO: drives disabled, homing kept
  r.step();
  r.in.estop_closed = true;
  r.cmd.mode = 3;
  r.step();
  ASSERT_EQ(r.plc.mode(), PlcState::kIdle);
  r.cmd.mode = 1;
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kIdle);
  EXPECT_NE(r.status() & bit(7), 0u);  // referenced
  EXPECT_EQ(r.status() & bit(1), 0u);  // not enabled
  EXPECT_NE(r.faults() & bit(23), 0u);
  EXPECT_EQ(r.status() & bit(2), 0u);
  r.steps(120);  // enable_time_ms = 100 after the chain closed
  EXPECT_EQ(r.plc.mode(), PlcState::kTorque);
  EXPECT_EQ(r.faults(), 0u);
}

TEST(PlcInterlocks, EstopClosedAgainHoldsUntilReset) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.in.estop_closed = false;
  r.step();
  EXPECT_TRUE(r.all_drives(DriveMode::kSto));
  r.in.estop_closed = true;
  r.step();
  EXPECT_EQ(r.plc.last_row(), 4);
  EXPECT_TRUE(r.all_drives(DriveMode::kHold));
  EXPECT_EQ(r.mode_executed(), 2);
  EXPECT_EQ(r.status() & bit(3), 0u);
  EXPECT_NE(r.faults() & bit(16), 0u);  // latched
}

TEST(PlcInterlocks, TreadmillOpenedInTorqueLatchesBit21) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.in.treadmill_ok = false;
  r.step();
  EXPECT_NE(r.faults() & bit(21), 0u);
  EXPECT_EQ(r.plc.mode(), PlcState::kFault);
  EXPECT_EQ(r.status() & bit(9), 0u);
  EXPECT_FALSE(r.out.treadmill_enable);
  r.cmd.mode = 3;  // cause still present
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kFault);
  r.in.treadmill_ok = true;
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kIdle);
  EXPECT_NE(r.status() & bit(9), 0u);
  EXPECT_TRUE(r.out.treadmill_enable);
}

TEST(PlcInterlocks, TreadmillNotOkInIdleDoesNotLatch) {
  Rig r;
  r.bring_up();
  r.in.treadmill_ok = false;
  r.cmd.mode = 1;  // precondition missing: row 6
  r.steps(10);
  EXPECT_EQ(r.plc.mode(), PlcState::kIdle);
  EXPECT_EQ(r.plc.latched_faults() & bit(21), 0u);
}

TEST(PlcInterlocks, ForceAndRopeLengthLimitsLatch) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.in.leg[1].rope_force_n[4] = 450.5;  // above force_limit_n = 450
  r.step();
  EXPECT_NE(r.faults() & bit(18), 0u);
  Rig q;
  q.enter(PlcState::kIdle);
  q.in.leg[0].rope_length_m[0] = 0.19;  // below rope_length_min_m = 0.2
  q.step();
  EXPECT_NE(q.faults() & bit(19), 0u);
  EXPECT_EQ(q.plc.mode(), PlcState::kFault);
}

// Rope 3 of leg 0 runs away at 1 m/s (limit 0.5 m/s): the motion starts right
// after scan m; bit 22 when it has lasted longer than 20 ms, i.e. not at
// t_m + 20 ms, yes at t_m + 21 ms.
TEST(PlcSpeedLimit, OverspeedInTorqueLatchesBit22AfterOverspeedTime) {
  Rig r;
  r.enter(PlcState::kTorque);
  const int m = r.n - 1;
  const double start = r.in.leg[0].rope_length_m[3];
  while (r.n < m + 20) {
    r.in.leg[0].rope_length_m[3] = start + 1e-3 * (r.n - m);
    r.step();
  }
  r.in.leg[0].rope_length_m[3] = start + 1e-3 * (r.n - m);
  r.step();  // scan at t_m + 20 ms
  EXPECT_EQ(r.faults() & bit(22), 0u);
  EXPECT_EQ(r.plc.mode(), PlcState::kTorque);
  r.in.leg[0].rope_length_m[3] = start + 1e-3 * (r.n - m);
  r.step();  // t_m + 21 ms
  EXPECT_NE(r.faults() & bit(22), 0u);
  EXPECT_EQ(r.plc.mode(), PlcState::kFault);
  EXPECT_EQ(r.out.drive[0][3].mode, DriveMode::kHold);
}

TEST(PlcSpeedLimit, BelowLimitOrOutsideTorqueDoesNotLatch) {
  Rig r;
  r.enter(PlcState::kTorque);
  for (int i = 0; i < 100; ++i) {  // 0.4 m/s
    r.in.leg[0].rope_length_m[1] += 0.4e-3;
    r.step();
  }
  EXPECT_EQ(r.faults(), 0u);
  Rig q;
  q.enter(PlcState::kIdle);
  for (int i = 0; i < 100; ++i) {  // 1 m/s in IDLE
    q.in.leg[0].rope_length_m[1] += 1e-3;
    q.step();
  }
  EXPECT_EQ(q.faults(), 0u);
}

TEST(PlcModeTable, FaultResetNeverResumesTorqueByItself) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.in.leg[0].drive_fault[0] = true;
  r.step();
  ASSERT_EQ(r.plc.mode(), PlcState::kFault);
  r.steps(10);  // PC still asks for torque while the cause goes away
  r.in.leg[0].drive_fault[0] = false;
  r.steps(100);
  EXPECT_EQ(r.plc.mode(), PlcState::kFault);
  r.cmd.mode = 3;
  r.steps(100);
  EXPECT_EQ(r.plc.mode(), PlcState::kIdle);
  EXPECT_EQ(r.status() & bit(2), 0u);
  r.cmd.mode = 1;  // only an explicit new torque command
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kTorque);
  EXPECT_EQ(r.plc.last_row(), 5);
}

// --- scaling ------------------------------------------------------------

// 100 N * 0.0125 N·m/N = 1.25 N·m; 1.25 / 3.3 * 27648 = 10472.73 -> 10473.
// T_pre: 0.125 / 3.3 * 27648 = 1047.27 -> 1047. 300 N: 31418 -> 27648.
TEST(PlcScaling, TensionToAnalogSetpointByHand) {
  const auto p = rig_parameters();
  EXPECT_EQ(vp::tension_to_torque_setpoint(100.0f, p), 10473);
  EXPECT_EQ(vp::tension_to_torque_setpoint(10.0f, p), 1047);
  EXPECT_EQ(vp::tension_to_torque_setpoint(300.0f, p), 27648);
  EXPECT_EQ(vp::tension_to_torque_setpoint(0.0f, p), 0);
  EXPECT_EQ(vp::tension_to_torque_setpoint(-5.0f, p), 0);  // a rope only pulls

  Rig r;
  r.enter(PlcState::kTorque);
  r.cmd.tension_n[0][2] = 100;
  r.step();
  EXPECT_EQ(r.out.drive[0][2].analog_setpoint, 10473);
  EXPECT_EQ(r.out.drive[1][0].analog_setpoint, 1047);  // disabled leg at T_pre
}

// S7-1200 ROUND: halfway values go to the even integer (10.5 -> 10, 11.5 -> 12).
TEST(PlcScaling, RoundsHalfwayToEvenLikeS7Round) {
  auto p = rig_parameters();
  p.tension_to_torque_nm_per_n = 1.0;
  p.torque_scale_nominal_nm = 27648.0;  // analog = tension
  ASSERT_EQ(10.5f / 27648.0f * 27648.0f, 10.5f);
  ASSERT_EQ(11.5f / 27648.0f * 27648.0f, 11.5f);
  EXPECT_EQ(vp::tension_to_torque_setpoint(10.5f, p), 10);
  EXPECT_EQ(vp::tension_to_torque_setpoint(11.5f, p), 12);
}

// --- timed setpoints (apply_at_cycle) ------------------------------------

std::int32_t cycle_of(const Rig& r) {
  return static_cast<std::int32_t>(r32(&r.fb[8]));
}

// A torque command's tensions act from the scan whose counter reaches its
// apply_at_cycle; the scans before keep the previous tensions.
TEST(PlcTimedSetpoints, TensionsActFromTheirCycleOn) {
  Rig r;
  r.enter(PlcState::kTorque);  // 50 N on leg 0, at once
  const std::int32_t now = cycle_of(r);
  r.cmd.tension_n[0] = {80, 80, 80, 80, 80, 80};
  r.cmd.apply_at_cycle = now + 4;
  for (int scan = 1; scan <= 6; ++scan) {
    r.step();
    ASSERT_EQ(cycle_of(r), now + scan);
    EXPECT_FLOAT_EQ(r.out.drive[0][2].tension_setpoint_n, now + scan >= now + 4 ? 80 : 50)
        << "scan " << scan;
    EXPECT_EQ(r.sequence_echo(), r.cmd.sequence);  // the heartbeat is taken at once
  }
  EXPECT_EQ(r.faults(), 0u);
}

// Late (its cycle passed) or untimed (the last counter read): at once.
TEST(PlcTimedSetpoints, ALateCommandActsAtOnce) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.cmd.tension_n[0] = {70, 70, 70, 70, 70, 70};
  r.cmd.apply_at_cycle = cycle_of(r) - 3;
  r.step();
  EXPECT_FLOAT_EQ(r.out.drive[0][0].tension_setpoint_n, 70);
  r.cmd.tension_n[0] = {60, 60, 60, 60, 60, 60};
  r.cmd.apply_at_cycle = cycle_of(r) + 1;  // the cycle this scan reports: due now
  r.step();
  EXPECT_FLOAT_EQ(r.out.drive[0][0].tension_setpoint_n, 60);
}

// Only the tensions wait: a hold or a controller fault bit acts in the scan it
// arrives, and a newer command replaces one that is still waiting.
TEST(PlcTimedSetpoints, ModeAndFaultBitsDoNotWait) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.cmd.tension_n[0] = {90, 90, 90, 90, 90, 90};
  r.cmd.apply_at_cycle = cycle_of(r) + 10;
  r.step();
  r.cmd.tension_n[0] = {30, 30, 30, 30, 30, 30};
  r.cmd.apply_at_cycle = cycle_of(r) + 2;  // replaces the 90 N one
  r.steps(2);
  EXPECT_FLOAT_EQ(r.out.drive[0][0].tension_setpoint_n, 30);
  r.steps(10);
  EXPECT_FLOAT_EQ(r.out.drive[0][0].tension_setpoint_n, 30);  // the 90 N never act
  r.cmd.apply_at_cycle = cycle_of(r) + 20;
  r.cmd.fault_bits = 1u << 2;  // tracking limit
  r.step();
  EXPECT_EQ(r.plc.mode(), PlcState::kHold);
  EXPECT_TRUE(r.all_drives(DriveMode::kHold));
}

// A torque command further ahead than max_apply_lead_cycles is rejected (bit
// 20): a far cycle would keep old tensions acting under a live heartbeat.
TEST(PlcTimedSetpoints, TooFarAheadIsRejectedJustInsideIsNot) {
  Rig r;
  r.enter(PlcState::kTorque);
  r.cmd.apply_at_cycle = cycle_of(r) + 1 + 50;  // this scan reports cycle_of + 1
  r.step();
  EXPECT_EQ(r.faults(), 0u);
  Rig far;
  far.enter(PlcState::kTorque);
  far.cmd.apply_at_cycle = cycle_of(far) + 1 + 51;
  far.step();
  EXPECT_NE(far.faults() & bit(20), 0u);
  EXPECT_EQ(far.plc.last_check(), vp::CommandCheck::kBadApplyCycle);
}

TEST(PlcTimedSetpoints, CycleDifferenceWrapsAround) {
  constexpr std::int32_t kMax = std::numeric_limits<std::int32_t>::max();
  constexpr std::int32_t kMin = std::numeric_limits<std::int32_t>::min();
  EXPECT_EQ(rlc::cycles_after(kMin + 1, kMax - 1), 3);
  EXPECT_EQ(rlc::cycles_after(kMax - 1, kMin + 1), -3);
  EXPECT_EQ(rlc::cycles_after(5, 5), 0);
}

// --- feedback bytes -----------------------------------------------------

TEST(PlcFeedback, CycleCounterAt8EqualsAt148AndCountsScans) {
  Rig r;
  r.step();
  std::int32_t previous = static_cast<std::int32_t>(r32(&r.fb[8]));
  EXPECT_EQ(previous, 1);
  for (int i = 0; i < 50; ++i) {
    r.step();
    const auto c = static_cast<std::int32_t>(r32(&r.fb[8]));
    EXPECT_EQ(c, static_cast<std::int32_t>(r32(&r.fb[148])));
    EXPECT_EQ(c, previous + 1);
    previous = c;
  }
  EXPECT_EQ(static_cast<std::int16_t>(r16(&r.fb[0])), 3);
}

TEST(PlcFeedback, SequenceEchoIsTheTakenOverSequence) {
  Rig r;
  r.bring_up();
  r.cmd.sequence = 1000;
  r.alive = false;
  r.step();
  EXPECT_EQ(r.sequence_echo(), 1000);
  r.cmd.sequence = -5;  // wraps, any value
  r.step();
  EXPECT_EQ(r.sequence_echo(), -5);
  r.cmd.sequence = 77;
  r.cmd.layout_version = 1;  // rejected: not taken over
  r.step();
  EXPECT_EQ(r.sequence_echo(), -5);
}

TEST(PlcFeedback, LegRecordsAndValidMask) {
  Rig r;
  r.in.leg[1].encoders_valid = false;
  r.in.leg[1].rope_force_n[2] = std::numeric_limits<double>::quiet_NaN();
  r.step();
  EXPECT_EQ(r16(&r.fb[14]), 0b01);
  EXPECT_FLOAT_EQ(rreal(&r.fb[20]), 0.1f);                 // leg 0 hip angle
  EXPECT_FLOAT_EQ(rreal(&r.fb[20 + 12]), -0.25f);          // leg 0 knee velocity
  EXPECT_FLOAT_EQ(rreal(&r.fb[20 + 16 + 4 * 5]), 1.625f);  // leg 0 rope 5 length
  EXPECT_FLOAT_EQ(rreal(&r.fb[20 + 40 + 4 * 3]), 13.0f);   // leg 0 rope 3 force
  for (int off = 84; off < 148; off += 4) EXPECT_EQ(rreal(&r.fb[off]), 0.0f) << off;
  r.in.leg[1].encoders_valid = true;
  r.in.leg[1].rope_force_n[2] = 12.0;
  r.step();
  EXPECT_EQ(r16(&r.fb[14]), 0b11);
  EXPECT_FLOAT_EQ(rreal(&r.fb[84]), 1.1f);  // leg 1 hip angle
  EXPECT_FLOAT_EQ(rreal(&r.fb[84 + 40 + 8]), 12.0f);
}

// --- real-time path and configuration -----------------------------------

TEST(PlcProgramRealTime, ScanDoesNotAllocate) {
  Rig r;
  std::size_t allocations = 0;
  {
    rlc::test::AllocationCounter counter;
    r.steps(301);  // power-on, referencing
    r.cmd.mode = 1;
    r.steps(1000);
    r.cmd.mode = 2;
    r.steps(100);
    r.in.leg[0].drive_fault[1] = true;
    r.steps(10);
    r.in.leg[0].drive_fault[1] = false;
    r.cmd.mode = 3;
    r.steps(10);
    r.cmd.layout_version = 7;
    r.steps(10);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(r.plc.mode(), PlcState::kFault);
}

TEST(PlcParameters, ValidateNamesTheField) {
  using rlc::test::expect_config_error;
  expect_config_error([] { vp::PlcProgram plc{vp::PlcParameters{}}; },
                      "plc.tension_to_torque_nm_per_n", "0");
  expect_config_error(
      [] {
        auto p = rig_parameters();
        p.pretension_n = 0;
        vp::PlcProgram plc{p};
      },
      "plc.pretension_n", "0");
  expect_config_error(
      [] {
        auto p = rig_parameters();
        p.watchdog_max_ms = 1001;
        p.validate();
      },
      "plc.watchdog_max_ms", "1001");
  expect_config_error(
      [] {
        auto p = rig_parameters();
        p.max_tension_n = 5;
        p.validate();
      },
      "plc.max_tension_n", "5");
  expect_config_error(
      [] {
        auto p = rig_parameters();
        p.rope_length_max_m[1][3] = 0.1;
        p.validate();
      },
      "plc.rope_length_max_m[1][3]", "0.1");
  EXPECT_NO_THROW(rig_parameters().validate());
}

}  // namespace
