// VirtualCpu: the CPU of the virtual S7-1200 — the PLC's program and the legs
// it drives (one, or both: `Legs`), one scan at a time, on the bytes of the
// command and feedback DBs.
//
// - PlcProgram (plc_program.hpp, the C++ twin of plc/) runs once per scan on
//   the command DB's bytes and builds the feedback DB's bytes.
// - The leg and the drives are SimulatedPlc's plant, stepped one scan with the
//   program's drive setpoints (torque mode: the setpoint; STO, hold and idle:
//   the plant's pretension, as SimulatedPlc documents: the stand-in has no
//   position-controlled drives). While none of a leg's drives is in torque
//   that leg rests where it is. Its measured joint angles, rope lengths and rope forces are
//   the program's inputs.
// The clock is the caller's: VirtualS71200 scans in simulated time,
// examples/virtual_s7_1200.cpp in real time behind a Snap7 server.
#pragma once

#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/s7/data_block_codec.hpp"
#include "rlc/virtual_plc/plc_program.hpp"
#include "rlc/virtual_plc/simulated_plc.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>

namespace rlc::virtual_plc {

/// Stand-in commissioning values: a 12.5 mm drum (N m per N of rope), a drive
/// whose +10 V is 3.8 N m, a rope speed limit of 1.5 m/s (the default gait at
/// speed 2 pulls its knee ropes at about 1.2 m/s) and no homing or enable time
/// (the leg is already referenced). Not the robot's: see docs/plc-commissioning.md.
inline PlcParameters stand_in_parameters(double pretension_n, double max_tension_n) {
  PlcParameters p;
  p.pretension_n = pretension_n;
  p.max_tension_n = max_tension_n;
  p.force_limit_n = max_tension_n * 1.125;
  p.tension_to_torque_nm_per_n = 0.0125;
  p.torque_scale_nominal_nm = 3.8;
  p.max_rope_speed_m_s = 1.5;
  p.homing_time_ms = 0;
  p.enable_time_ms = 0;
  return p;
}

template <typename Disturbance = PeriodicStepDisturbance<double>, int Legs = 1>
class VirtualCpu {
 public:
  using Plant = SimulatedPlc<double, Disturbance, Legs>;
  static_assert(Legs >= 1 && Legs <= kLegs, "the blocks carry 1 or 2 legs");

  /// `legs[k]` is leg k of the plant (its period_s is set to scan_s, its
  /// preload and tension bound to the program's); `program` the PLC
  /// parameters. Throws ConfigError naming the field.
  VirtualCpu(const std::array<SimulatedPlcConfig<double>, Legs>& legs, const PlcParameters& program,
             double scan_s, const std::array<Disturbance, Legs>& disturbance)
      : program_(validated(program)), plant_(plant_configs(legs, program, scan_s), disturbance) {
    (void)plant_.read_feedback(plant_feedback_, Deadline{});  // the leg at rest, no time passes
    // The DB's start values (plc/ RLC_Command): the current layout, mode idle.
    CommandBuffer start{};
    (void)encode(BasicCommandBlock<double>{}, start);
    std::copy(start.begin(), start.end(), command_db_.begin());
  }
  /// One leg (leg 0 of the blocks).
  VirtualCpu(const SimulatedPlcConfig<double>& leg, const PlcParameters& program, double scan_s,
             const Disturbance& disturbance = Disturbance{}) requires(Legs == 1)
      : VirtualCpu(std::array<SimulatedPlcConfig<double>, 1>{leg}, program, scan_s,
                   std::array<Disturbance, 1>{disturbance}) {}

  /// One scan ending at `at_s` (s, the PLC's clock): the program on the
  /// command DB, then the drives act on its outputs for one scan.
  void scan(double at_s) noexcept {
    PlcInputs in;
    in.drives_powered = true;
    in.estop_closed = !estop_open_;
    in.treadmill_ok = treadmill_ok_;
    for (std::size_t k = 0; k < std::size_t(Legs); ++k) {
      PlcLegInputs& leg = in.leg[k];
      const auto& fb = plant_feedback_.leg[k];
      for (int j = 0; j < kJoints; ++j) {
        leg.joint_angle_rad[std::size_t(j)] = fb.joint_angle_rad[j];
        leg.joint_velocity_rad_s[std::size_t(j)] = fb.joint_velocity_rad_s[j];
      }
      for (int i = 0; i < kRopes; ++i) {
        leg.rope_length_m[std::size_t(i)] = fb.rope_length_m[i];
        leg.rope_force_n[std::size_t(i)] = fb.rope_force_n[i];
      }
      leg.encoders_valid = true;
    }
    program_.scan(at_s, command_db_, in, outputs_, feedback_db_);
    BasicCommandBlock<double> drive;
    drive.mode = PlcMode::kTorque;
    drive.leg_enable_mask = (1u << Legs) - 1u;
    drive.sequence = static_cast<std::int32_t>(++scans_);
    for (std::size_t k = 0; k < std::size_t(Legs); ++k) {
      // No drive of the leg in torque: the patient's leg rests (it does not
      // swing between sessions, as it would on pretension alone).
      bool torque = false;
      for (int i = 0; i < kRopes; ++i) {
        const PlcDriveOutput& d = outputs_.drive[k][std::size_t(i)];
        torque = torque || d.mode == DriveMode::kTorque;
        drive.tension_n[k][i] = d.mode == DriveMode::kTorque ? double(d.tension_setpoint_n) : 0.0;
      }
      plant_.set_leg_at_rest(!torque, int(k));
    }
    (void)plant_.write_command(drive, Deadline{});
    (void)plant_.read_feedback(plant_feedback_, Deadline{});
  }

  std::span<std::uint8_t, kCommandDbSize> command_db() noexcept { return command_db_; }
  std::span<const std::uint8_t, kFeedbackDbSize> feedback_db() const noexcept {
    return feedback_db_;
  }

  /// Opens (true) or closes the e-stop chain.
  void set_emergency_stop(bool open) noexcept { estop_open_ = open; }
  void set_treadmill_ok(bool ok) noexcept { treadmill_ok_ = ok; }
  /// A slack (or broken) rope of leg `leg`: it carries no force.
  void set_rope_slack(int rope, bool slack, int leg = 0) noexcept {
    plant_.set_rope_slack(rope, slack, leg);
  }
  /// × D(φ) on leg `leg` (a bilateral patient's affected leg).
  void set_disturbance_scale(double scale, int leg) noexcept {
    plant_.leg(leg).set_disturbance_scale(scale);
  }

  std::uint64_t scans() const noexcept { return scans_; }
  const PlcProgram& program() const noexcept { return program_; }
  const PlcOutputs& outputs() const noexcept { return outputs_; }
  const Plant& plant() const noexcept { return plant_; }

 private:
  static const PlcParameters& validated(const PlcParameters& p) {
    p.validate();
    return p;
  }
  static std::array<SimulatedPlcConfig<double>, Legs> plant_configs(
      const std::array<SimulatedPlcConfig<double>, Legs>& legs, const PlcParameters& program,
      double scan_s) {
    require_positive("link.scan_s", scan_s);
    std::array<SimulatedPlcConfig<double>, Legs> p = legs;
    for (auto& leg : p) {
      leg.period_s = scan_s;
      leg.preload_n = program.pretension_n;
      leg.max_tension_n = program.max_tension_n;
    }
    return p;
  }

  PlcProgram program_;
  Plant plant_;
  BasicFeedbackBlock<double> plant_feedback_{};
  std::array<std::uint8_t, kCommandDbSize> command_db_{};
  std::array<std::uint8_t, kFeedbackDbSize> feedback_db_{};
  PlcOutputs outputs_{};
  bool estop_open_{false}, treadmill_ok_{true};
  std::uint64_t scans_{0};
};

}  // namespace rlc::virtual_plc
