// VirtualS71200: an S7-1200 as slow as the real one, in simulated time, as a
// PlcTransport for in-process tests of the whole session.
//
// - The PLC's program is PlcProgram (plc_program.hpp, the C++ twin of plc/),
//   run once per scan of LinkTiming::scan_s on the command DB's bytes; it
//   builds the feedback DB's bytes.
// - The leg and the drives are SimulatedPlc's plant, stepped one scan at a
//   time with the program's drive setpoints (torque mode: the setpoint;
//   STO, hold and idle: the plant's pretension, as SimulatedPlc documents: the
//   stand-in has no position-controlled drives). Its measured joint angles,
//   rope lengths and rope forces are the program's inputs.
// - Each PUT (write_command) or GET (read_feedback) job takes a time drawn
//   from JobTimeModel. Its data are copied at the communication point (the end
//   of a scan): the last one before the reply, or the first after the request
//   if none lies between. A block longer than consistency_bytes is copied one
//   chunk per scan, so the feedback of a read can tear (kTornBlock).
// - The client's period: every read starts a period; it waits for the
//   period's start (FixedRateRunner's job on the robot) or, when the previous
//   period overran, starts late (counted).
// Time is simulated: nothing sleeps; deadlines passed by the loop are
// ignored, a job longer than job_timeout_s returns kTimeout (a write still
// lands, a read delivers nothing).
#pragma once

#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/plc_transport.hpp"
#include "rlc/transport/s7/data_block_codec.hpp"
#include "rlc/virtual_plc/simulated_plc.hpp"
#include "rlc/transport/status.hpp"
#include "rlc/virtual_plc/link_timing.hpp"
#include "rlc/virtual_plc/plc_program.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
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

template <typename Disturbance = PeriodicStepDisturbance<double>>
class VirtualS71200 {
 public:
  using Plant = SimulatedPlc<double, Disturbance>;

  struct Config {
    SimulatedPlcConfig<double> leg{};  ///< the plant; its period_s is set to the scan
    PlcParameters program{stand_in_parameters(10, 400)};
    LinkTiming link{};
    double control_period_s{0.001};  ///< the client's period (s)
    double job_timeout_s{std::numeric_limits<double>::infinity()};

    /// Throws ConfigError naming the field.
    void validate() const {
      program.validate();
      link.validate();
      require_positive("virtual_plc.control_period_s", control_period_s);
      if (!(job_timeout_s > 0))  // +inf: no timeout
        rlc::detail::throw_config_error("virtual_plc.job_timeout_s", job_timeout_s, "must be > 0");
    }
  };

  /// Throws ConfigError naming the field.
  explicit VirtualS71200(const Config& config, const Disturbance& disturbance = Disturbance{})
      : cfg_(validated(config)),
        program_(cfg_.program),
        jobs_(cfg_.link),
        plant_(plant_config(cfg_), disturbance) {
    (void)plant_.read_feedback(plant_feedback_, Deadline{});  // the leg at rest, no time passes
    // The DB's start values (plc/ RLC_Command): layout 2, mode idle.
    CommandBuffer start{};
    (void)encode(BasicCommandBlock<double>{}, start);
    std::copy(start.begin(), start.end(), command_db_.begin());
  }

  // --- PlcTransport -------------------------------------------------------

  [[nodiscard]] TransportStatus write_command(const BasicCommandBlock<double>& command,
                                              Deadline /*deadline*/) noexcept {
    CommandBuffer bytes{};
    if (encode(command, bytes) != CodecStatus::kOk) return TransportStatus::kBadBlock;
    const double t = now_s_;
    const double reply = run_job(t, bytes.size(), [&](std::size_t from, std::size_t n) {
      std::copy_n(bytes.begin() + std::ptrdiff_t(from), n,
                  command_db_.begin() + std::ptrdiff_t(from));
    });
    return reply - t > cfg_.job_timeout_s ? TransportStatus::kTimeout : TransportStatus::kOk;
  }

  [[nodiscard]] TransportStatus read_feedback(BasicFeedbackBlock<double>& feedback,
                                              Deadline /*deadline*/) noexcept {
    begin_period();
    FeedbackBuffer wire{};
    const double t = now_s_;
    const double reply = run_job(t, wire.size(), [&](std::size_t from, std::size_t n) {
      std::copy_n(feedback_db_.begin() + std::ptrdiff_t(from), n,
                  wire.begin() + std::ptrdiff_t(from));
    });
    if (reply - t > cfg_.job_timeout_s) return TransportStatus::kTimeout;
    const TransportStatus s = transport_status(decode(wire, feedback));
    if (s == TransportStatus::kTornBlock) ++torn_reads_;
    return s;
  }

  // --- The PLC's world (tests; not for the real-time path) -----------------

  /// Opens (true) or closes the e-stop chain.
  void set_emergency_stop(bool open) noexcept { estop_open_ = open; }
  void set_treadmill_ok(bool ok) noexcept { treadmill_ok_ = ok; }
  /// A slack (or broken) rope of leg 0: it carries no force.
  void set_rope_slack(int rope, bool slack) noexcept { plant_.set_rope_slack(rope, slack); }
  /// The client is gone for `seconds`: the PLC scans on, no job arrives.
  void idle_for(double seconds) noexcept { advance_to(now_s_ + seconds); }

  double now_s() const noexcept { return now_s_; }
  std::uint64_t scans() const noexcept { return scans_; }
  std::uint64_t torn_reads() const noexcept { return torn_reads_; }
  std::uint64_t late_periods() const noexcept { return late_periods_; }
  std::uint64_t jobs() const noexcept { return jobs_served_; }
  double last_job_s() const noexcept { return last_job_s_; }
  const PlcProgram& program() const noexcept { return program_; }
  const PlcOutputs& outputs() const noexcept { return outputs_; }
  const Plant& plant() const noexcept { return plant_; }
  const Config& config() const noexcept { return cfg_; }

 private:
  static const Config& validated(const Config& c) {
    c.validate();
    return c;
  }
  static SimulatedPlcConfig<double> plant_config(const Config& c) {
    SimulatedPlcConfig<double> p = c.leg;
    p.period_s = c.link.scan_s;
    p.preload_n = c.program.pretension_n;
    p.max_tension_n = c.program.max_tension_n;
    return p;
  }

  void begin_period() noexcept {
    if (!started_) {
      started_ = true;
      period_start_s_ = now_s_;
      return;
    }
    const double next = period_start_s_ + cfg_.control_period_s;
    if (now_s_ <= next) {
      advance_to(next);
      period_start_s_ = next;
    } else {
      ++late_periods_;
      period_start_s_ = now_s_;
    }
  }

  /// One job requested at t over `size` bytes: copy(from, n) for each chunk at
  /// its communication point. Returns the reply time (now_s_ afterwards).
  template <typename Copy>
  double run_job(double t, std::size_t size, Copy copy) noexcept {
    const double scan = cfg_.link.scan_s;
    const double job = jobs_.draw_s();
    // Last scan end at or before t + job, else the first after t.
    double serve = std::floor((t + job) / scan) * scan;
    if (serve <= t) serve = (std::floor(t / scan) + 1) * scan;
    const std::size_t chunk = cfg_.link.consistency_bytes == 0 ? size : cfg_.link.consistency_bytes;
    for (std::size_t from = 0; from < size; from += chunk) {
      advance_to(serve);
      copy(from, std::min(chunk, size - from));
      serve += scan;
    }
    const double reply = std::max(t + job, serve - scan);
    advance_to(reply);
    ++jobs_served_;
    last_job_s_ = reply - t;
    return reply;
  }

  /// Runs every scan that ends at or before t; now_s_ = t.
  void advance_to(double t) noexcept {
    const double scan = cfg_.link.scan_s;
    while (double(scans_ + 1) * scan <= t + 1e-12) {
      ++scans_;
      run_scan(double(scans_) * scan);
    }
    now_s_ = std::max(now_s_, t);
  }

  void run_scan(double at_s) noexcept {
    PlcInputs in;
    in.drives_powered = true;
    in.estop_closed = !estop_open_;
    in.treadmill_ok = treadmill_ok_;
    PlcLegInputs& leg = in.leg[0];
    const auto& fb = plant_feedback_.leg[0];
    for (int j = 0; j < kJoints; ++j) {
      leg.joint_angle_rad[std::size_t(j)] = fb.joint_angle_rad[j];
      leg.joint_velocity_rad_s[std::size_t(j)] = fb.joint_velocity_rad_s[j];
    }
    for (int i = 0; i < kRopes; ++i) {
      leg.rope_length_m[std::size_t(i)] = fb.rope_length_m[i];
      leg.rope_force_n[std::size_t(i)] = fb.rope_force_n[i];
    }
    leg.encoders_valid = true;
    program_.scan(at_s, command_db_, in, outputs_, feedback_db_);
    // The drives act on this scan's outputs until the next one.
    BasicCommandBlock<double> drive;
    drive.mode = PlcMode::kTorque;
    drive.leg_enable_mask = 1u;
    drive.sequence = static_cast<std::int32_t>(scans_);
    for (int i = 0; i < kRopes; ++i) {
      const PlcDriveOutput& d = outputs_.drive[0][std::size_t(i)];
      drive.tension_n[0][i] = d.mode == DriveMode::kTorque ? double(d.tension_setpoint_n) : 0.0;
    }
    (void)plant_.write_command(drive, Deadline{});
    (void)plant_.read_feedback(plant_feedback_, Deadline{});
  }

  Config cfg_;
  PlcProgram program_;
  JobTimeModel jobs_;
  Plant plant_;
  BasicFeedbackBlock<double> plant_feedback_{};
  std::array<std::uint8_t, kCommandDbSize> command_db_{};
  std::array<std::uint8_t, kFeedbackDbSize> feedback_db_{};
  PlcOutputs outputs_{};
  double now_s_{0}, period_start_s_{0}, last_job_s_{0};
  bool started_{false}, estop_open_{false}, treadmill_ok_{true};
  std::uint64_t scans_{0}, torn_reads_{0}, late_periods_{0}, jobs_served_{0};
};

}  // namespace rlc::virtual_plc
