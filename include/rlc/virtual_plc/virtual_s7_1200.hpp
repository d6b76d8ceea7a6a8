// VirtualS71200: an S7-1200 as slow as the real one, in simulated time, as a
// PlcTransport for in-process tests of the whole session.
//
// - The CPU is VirtualCpu (virtual_cpu.hpp): the PLC's program and the leg,
//   one scan of LinkTiming::scan_s at a time.
// - Each PUT (write_command) or GET (read_feedback) job takes a time drawn
//   from JobTimeModel. Its data are copied at the communication point (the end
//   of a scan): the last one before the reply, or the first after the request
//   if none lies between. A block longer than consistency_bytes is copied one
//   chunk per scan, so the feedback of a read can tear (kTornBlock).
// - The client's period: every read starts a period; it waits for the
//   period's start or, when the previous period overran, starts late
//   (counted) without moving the grid, whole periods lost skipped, as
//   FixedRateRunner does on the robot.
// Time is simulated: nothing sleeps; deadlines passed by the loop are
// ignored, a job longer than job_timeout_s returns kTimeout (a write still
// lands, a read delivers nothing).
#pragma once

#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/plc_transport.hpp"
#include "rlc/transport/s7/data_block_codec.hpp"
#include "rlc/transport/status.hpp"
#include "rlc/virtual_plc/link_timing.hpp"
#include "rlc/virtual_plc/virtual_cpu.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace rlc::virtual_plc {

template <typename Disturbance = PeriodicStepDisturbance<double>>
class VirtualS71200 {
 public:
  using Cpu = VirtualCpu<Disturbance>;
  using Plant = typename Cpu::Plant;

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
        jobs_(cfg_.link),
        cpu_(cfg_.leg, cfg_.program, cfg_.link.scan_s, disturbance) {}

  // --- PlcTransport -------------------------------------------------------

  [[nodiscard]] TransportStatus write_command(const BasicCommandBlock<double>& command,
                                              Deadline /*deadline*/) noexcept {
    CommandBuffer bytes{};
    if (encode(command, bytes) != CodecStatus::kOk) return TransportStatus::kBadBlock;
    const double t = now_s_;
    const double reply = run_job(t, bytes.size(), [&](std::size_t from, std::size_t n) {
      std::copy_n(bytes.begin() + std::ptrdiff_t(from), n,
                  cpu_.command_db().begin() + std::ptrdiff_t(from));
    });
    return reply - t > cfg_.job_timeout_s ? TransportStatus::kTimeout : TransportStatus::kOk;
  }

  [[nodiscard]] TransportStatus read_feedback(BasicFeedbackBlock<double>& feedback,
                                              Deadline /*deadline*/) noexcept {
    begin_period();
    FeedbackBuffer wire{};
    const double t = now_s_;
    const double reply = run_job(t, wire.size(), [&](std::size_t from, std::size_t n) {
      std::copy_n(cpu_.feedback_db().begin() + std::ptrdiff_t(from), n,
                  wire.begin() + std::ptrdiff_t(from));
    });
    if (reply - t > cfg_.job_timeout_s) return TransportStatus::kTimeout;
    const TransportStatus s = transport_status(decode(wire, feedback));
    if (s == TransportStatus::kTornBlock) ++torn_reads_;
    return s;
  }

  // --- The PLC's world (tests; not for the real-time path) -----------------

  /// Opens (true) or closes the e-stop chain.
  void set_emergency_stop(bool open) noexcept { cpu_.set_emergency_stop(open); }
  void set_treadmill_ok(bool ok) noexcept { cpu_.set_treadmill_ok(ok); }
  /// A slack (or broken) rope of leg 0: it carries no force.
  void set_rope_slack(int rope, bool slack) noexcept { cpu_.set_rope_slack(rope, slack); }
  /// The client is gone for `seconds`: the PLC scans on, no job arrives.
  void idle_for(double seconds) noexcept { advance_to(now_s_ + seconds); }

  double now_s() const noexcept { return now_s_; }
  std::uint64_t scans() const noexcept { return cpu_.scans(); }
  std::uint64_t torn_reads() const noexcept { return torn_reads_; }
  std::uint64_t late_periods() const noexcept { return late_periods_; }
  std::uint64_t jobs() const noexcept { return jobs_served_; }
  double last_job_s() const noexcept { return last_job_s_; }
  const PlcProgram& program() const noexcept { return cpu_.program(); }
  const PlcOutputs& outputs() const noexcept { return cpu_.outputs(); }
  const Plant& plant() const noexcept { return cpu_.plant(); }
  const Config& config() const noexcept { return cfg_; }

 private:
  static const Config& validated(const Config& c) {
    c.validate();
    return c;
  }

  void begin_period() noexcept {
    if (!started_) {
      started_ = true;
      period_start_s_ = now_s_;
      return;
    }
    const double dt = cfg_.control_period_s;
    const double next = period_start_s_ + dt;
    if (now_s_ <= next) {
      advance_to(next);
      period_start_s_ = next;
    } else {  // starts late on the same grid; whole periods lost are skipped
      ++late_periods_;
      period_start_s_ = next + std::floor((now_s_ - next) / dt) * dt;
    }
  }

  /// One job requested at t over `size` bytes: copy(from, n) for each chunk at
  /// its communication point. Returns the reply time (now_s_ afterwards).
  template <typename Copy>
  double run_job(double t, std::size_t size, Copy copy) noexcept {
    const double scan = cfg_.link.scan_s;
    const double job = jobs_.draw_s();
    // Scans ended by time x (a scan end within 1e-9 scans counts as reached:
    // 8.1 / 0.001 is 8099.999…, and a job starting at 8.1 must not be served
    // at the scan end 8.1, before the scan that takes the last write).
    const auto scans_by = [&](double x) { return std::floor(x / scan + 1e-9); };
    // Last scan end at or before t + job, else the first after t.
    double serve = scans_by(t + job);
    if (serve <= scans_by(t)) serve = scans_by(t) + 1;
    const std::size_t chunk = cfg_.link.consistency_bytes == 0 ? size : cfg_.link.consistency_bytes;
    for (std::size_t from = 0; from < size; from += chunk) {
      advance_to(serve * scan);
      copy(from, std::min(chunk, size - from));
      serve += 1;
    }
    const double reply = std::max(t + job, (serve - 1) * scan);
    advance_to(reply);
    ++jobs_served_;
    last_job_s_ = reply - t;
    return reply;
  }

  /// Runs every scan that ends at or before t; now_s_ = t.
  void advance_to(double t) noexcept {
    const double scan = cfg_.link.scan_s;
    while (double(cpu_.scans() + 1) * scan <= t + 1e-12) cpu_.scan(double(cpu_.scans() + 1) * scan);
    now_s_ = std::max(now_s_, t);
  }

  Config cfg_;
  JobTimeModel jobs_;
  Cpu cpu_;
  double now_s_{0}, period_start_s_{0}, last_job_s_{0};
  bool started_{false};
  std::uint64_t torn_reads_{0}, late_periods_{0}, jobs_served_{0};
};

}  // namespace rlc::virtual_plc
