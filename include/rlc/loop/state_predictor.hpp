// PredictingTransport: the feedback a controller needs on a slow PLC link is
// the leg's state when its command will act, not when the PLC sampled it.
//
// A PLC link delays a loop twice: the sample is older than the reply, and the
// command lands one job and a PLC cycle later; on an S7-1200 that is more
// than the default gains hold (measured in ARCHITECTURE.md). This decorator
// of a PlcTransport replaces the joint angles and velocities of every good
// feedback block by a prediction over that delay (a Smith predictor):
// - the leg model (eq. 3) integrated by RK4 from the sampled state with the
//   tensions the PLC holds meanwhile (each command from one horizon after the
//   sample it was computed from; the PLC's clamp at the preload applied),
//   minus the disturbance observer's estimate;
// - the disturbance observer: between two samples (their spacing from the
//   PLC's cycle counter), the torque of the commanded tensions the PLC held
//   over the interval, minus the inverse dynamics of the measured motion, low
//   passed (D(φ) of eq. 3 and the model's error; without it a constant model
//   error becomes a velocity bias and, through Λ, a position error);
// - the horizon: configured (max(write job, PLC cycle) + one cycle). The
//   block says which command the PLC holds but not since when, so the delay
//   cannot be measured from it;
// - or, with timed_commands, exact: every command names the PLC cycle its
//   tensions act from (apply_at_cycle, layout 3), one control period after
//   the previous one, so the torque's timing no longer follows the spread of
//   the write job, and the state is predicted from its sample's cycle to the
//   cycle the next command acts from. The grid keeps about horizon_s between
//   the samples and the commands: a slow average of that margin moves it by
//   one cycle when it drifts a cycle off (the PC's and the PLC's clocks differ
//   by parts per million), and a margin half a period off (a skipped period,
//   a PLC restart) anchors it anew.
// Rope lengths and forces pass unchanged (the supervisor's rope checks judge
// what the PLC measured); the supervisor's joint checks judge the predicted
// state, i.e. where the leg will be when the command acts.
// With horizon_s = 0 every block passes as read (bit for bit). noexcept and
// allocation-free after construction.
#pragma once

#include "rlc/cable/rope_geometry.hpp"
#include "rlc/cable/rope_kinematics.hpp"
#include "rlc/core/math.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/loop/supervisor_hook.hpp"
#include "rlc/model/leg_model.hpp"
#include "rlc/transport/data_blocks.hpp"
#include "rlc/transport/plc_transport.hpp"
#include "rlc/transport/status.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace rlc {

template <typename Scalar>
struct StatePredictorConfig {
  LegParameters<Scalar> leg{LegParameters<Scalar>::default_scenario()};
  RopeGeometry<Scalar, kRopesPerLeg> geometry{};
  Scalar preload_n{Scalar(10)};       ///< the PLC's lower clamp (N)
  Scalar plc_cycle_s{Scalar(0.001)};  ///< one step of the feedback's cycle counter (s)
  /// From a sample to the command computed from it acting (s): on a
  /// sequential loop the larger of the write job and the PLC cycle, plus one
  /// cycle (the sample's age; plc_probe measures the jobs). 0: no prediction.
  Scalar horizon_s{0};
  Scalar observer_time_s{Scalar(0.03)};  ///< disturbance observer time constant (s)
  Scalar step_s{Scalar(0.001)};          ///< RK4 step of the prediction (s)
  Scalar period_s{Scalar(0.001)};        ///< the loop's period: the spacing of timed commands (s)
  /// Commands name the PLC cycle they act from (file comment); needs horizon_s > 0.
  bool timed_commands{false};

  /// Throws ConfigError naming "predictor.<field>".
  void validate() const {
    leg.validate();
    geometry.validate();
    require_non_negative("predictor.preload_n", preload_n);
    require_positive("predictor.plc_cycle_s", plc_cycle_s);
    require_in_range("predictor.horizon_s", horizon_s, Scalar(0), Scalar(0.1));
    require_positive("predictor.observer_time_s", observer_time_s);
    require_positive("predictor.step_s", step_s);
    require_positive("predictor.period_s", period_s);
    if (timed_commands && !(horizon_s > 0))
      rlc::detail::throw_config_error("predictor.timed_commands", "true",
                                      "needs predictor.horizon_s > 0");
  }
};

template <typename Inner, typename Scalar = double>
class PredictingTransport {
 public:
  using Config = StatePredictorConfig<Scalar>;
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Ropes = Eigen::Matrix<Scalar, kRopesPerLeg, 1>;
  static constexpr std::size_t kHistory = 8;  ///< commands remembered (newest first)
  /// As the transport it wraps (a session on hardware needs its supervisor).
  static constexpr bool kDrivesHardware = rlc::kDrivesHardware<Inner>;

  /// Throws ConfigError naming the field.
  PredictingTransport(Inner& inner, const Config& config)
      : inner_(inner), cfg_(validated(config)), model_(cfg_.leg) {
    for (Command& c : history_) c.tension_n.setConstant(cfg_.preload_n);
  }

  [[nodiscard]] TransportStatus write_command(const BasicCommandBlock<Scalar>& command,
                                              Deadline deadline) noexcept {
    if (cfg_.horizon_s == Scalar(0)) return inner_.write_command(command, deadline);  // as given
    const bool timed = cfg_.timed_commands && grid_started_;
    BasicCommandBlock<Scalar> sent = command;
    if (timed) sent.apply_at_cycle = next_apply_;
    const TransportStatus s = inner_.write_command(sent, deadline);
    const bool torque = command.mode == PlcMode::kTorque && command.fault_bits == 0 &&
                        (command.leg_enable_mask & 1u) != 0;
    for (std::size_t m = kHistory - 1; m > 0; --m) history_[m] = history_[m - 1];
    Command& c = history_[0];
    for (int i = 0; i < kRopesPerLeg; ++i)
      c.tension_n[i] = torque ? std::max(cfg_.preload_n, command.tension_n[0][i]) : cfg_.preload_n;
    // It acts from its cycle (timed), else one horizon after its sample (PLC time).
    c.acts_from_s = timed          ? cycle_time_s(next_apply_)
                    : have_sample_ ? sample_time_s() + cfg_.horizon_s
                                   : -std::numeric_limits<Scalar>::infinity();
    return s;
  }

  [[nodiscard]] TransportStatus read_feedback(BasicFeedbackBlock<Scalar>& feedback,
                                              Deadline deadline) noexcept {
    const TransportStatus s = inner_.read_feedback(feedback, deadline);
    if (cfg_.horizon_s == Scalar(0)) return s;  // 0: as read
    auto& leg = feedback.leg[0];
    const Vector2 q = leg.joint_angle_rad, v = leg.joint_velocity_rad_s;
    const bool fresh = s == TransportStatus::kOk && q.allFinite() && v.allFinite();
    const std::int32_t before = sample_cycle_;
    if (fresh) observe(q, v, feedback.cycle_counter);
    if (cfg_.timed_commands && have_sample_)
      advance_grid(fresh && (!grid_started_ || sample_cycle_ != before));
    if (fresh) predict(q, v, leg.joint_angle_rad, leg.joint_velocity_rad_s);
    return s;
  }

  Scalar horizon_s() const noexcept { return cfg_.horizon_s; }
  const Vector2& disturbance_nm() const noexcept { return disturbance_; }
  Inner& inner() noexcept { return inner_; }
  const Config& config() const noexcept { return cfg_; }

 private:
  static const Config& validated(const Config& c) {
    c.validate();
    return c;
  }

  void observe(const Vector2& q, const Vector2& v, std::int32_t cycle) noexcept {
    if (have_sample_ && cycle > sample_cycle_) {
      const Scalar ds = Scalar(cycle - sample_cycle_) * cfg_.plc_cycle_s;
      const Vector2 qm = Scalar(0.5) * (q + q_), vm = Scalar(0.5) * (v + v_);
      const Scalar now = Scalar(cycle) * cfg_.plc_cycle_s;
      const Ropes fm = mean_tensions(now - ds, now);
      const Vector2 residual = structure_matrix(cfg_.geometry, qm) * fm -
                               model_.inverse_dynamics(qm, vm, Vector2((v - v_) / ds));
      const Scalar a = std::min(Scalar(1), ds / cfg_.observer_time_s);
      if (residual.allFinite()) disturbance_ += a * (residual - disturbance_);
    }
    if (!have_sample_ || cycle != sample_cycle_) {
      q_ = q;
      v_ = v;
      sample_cycle_ = cycle;
      have_sample_ = true;
    }
  }

  Scalar cycle_time_s(std::int32_t cycle) const noexcept {
    return Scalar(cycle) * cfg_.plc_cycle_s;
  }
  Scalar sample_time_s() const noexcept { return cycle_time_s(sample_cycle_); }

  /// The next timed command's cycle: one period after the last one, the margin
  /// to the newest sample (averaged over new samples) kept within a cycle of
  /// the horizon.
  void advance_grid(bool new_sample) noexcept {
    const Scalar horizon = cfg_.horizon_s / cfg_.plc_cycle_s;  // cycles
    const Scalar period = cfg_.period_s / cfg_.plc_cycle_s;
    const auto anchor = [&] {
      next_apply_ = cycles_plus(sample_cycle_, std::int32_t(std::lround(horizon)));
      grid_fraction_ = 0;
      margin_ = horizon;
      grid_started_ = true;
    };
    if (!grid_started_) return anchor();
    grid_fraction_ += period;
    const Scalar whole = std::floor(grid_fraction_);
    grid_fraction_ -= whole;
    next_apply_ = cycles_plus(next_apply_, std::int32_t(whole));
    if (!new_sample) return;
    const Scalar margin = Scalar(cycles_after(next_apply_, sample_cycle_));
    // Half a period off: the PC skipped a period or the PLC restarted.
    if (std::abs(margin - horizon) > Scalar(0.5) * period + 2) return anchor();
    margin_ += kMarginGain * (margin - margin_);
    if (margin_ < horizon - 1) {
      next_apply_ = cycles_plus(next_apply_, 1);
      margin_ += 1;
    } else if (margin_ > horizon + 1) {
      next_apply_ = cycles_plus(next_apply_, -1);
      margin_ -= 1;
    }
  }
  /// Weight of a new sample in the margin's average (about 50 samples).
  static constexpr Scalar kMarginGain = Scalar(0.02);

  // Times in PLC time (cycle counter × plc_cycle_s). The command acting at t:
  // the newest one that acts from t or earlier (the oldest if none).
  std::size_t acting_at(Scalar t) const noexcept {
    for (std::size_t m = 0; m < kHistory; ++m)
      if (history_[m].acts_from_s <= t) return m;
    return kHistory - 1;
  }
  // End of the stretch from t on that one command acts.
  Scalar acting_until(Scalar t) const noexcept {
    const std::size_t m = acting_at(t);
    return m == 0 ? std::numeric_limits<Scalar>::infinity() : history_[m - 1].acts_from_s;
  }

  Ropes mean_tensions(Scalar from, Scalar to) const noexcept {
    Ropes sum = Ropes::Zero();
    for (Scalar t = from; t < to;) {
      const Scalar end = std::min(to, acting_until(t));
      sum += (end - t) * history_[acting_at(t)].tension_n;
      t = end;
    }
    return sum / (to - from);
  }

  void predict(Vector2 q, Vector2 v, Vector2& q_out, Vector2& v_out) const noexcept {
    const Scalar to = cfg_.timed_commands && grid_started_ ? cycle_time_s(next_apply_)
                                                           : sample_time_s() + cfg_.horizon_s;
    for (Scalar t = sample_time_s(); t < to;) {
      const Scalar end = std::min(to, acting_until(t));
      const Ropes& tension = history_[acting_at(t)].tension_n;
      const int n = std::max(1, int(std::ceil((end - t) / cfg_.step_s)));
      const Scalar s = (end - t) / Scalar(n);
      for (int i = 0; i < n; ++i) {
        // The rope torque at the step's start posture, held over the step
        // (as SimulatedPlc does; a fourth of the structure evaluations).
        const Vector2 tau = structure_matrix(cfg_.geometry, q) * tension - disturbance_;
        const auto accel = [&](const Vector2& qq, const Vector2& vv) {
          return model_.forward_dynamics(qq, vv, tau);
        };
        const Vector2 a1 = accel(q, v);
        const Vector2 v2 = v + Scalar(0.5) * s * a1, a2 = accel(q + Scalar(0.5) * s * v, v2);
        const Vector2 v3 = v + Scalar(0.5) * s * a2, a3 = accel(q + Scalar(0.5) * s * v2, v3);
        const Vector2 v4 = v + s * a3, a4 = accel(q + s * v3, v4);
        q += s / Scalar(6) * (v + Scalar(2) * v2 + Scalar(2) * v3 + v4);
        v += s / Scalar(6) * (a1 + Scalar(2) * a2 + Scalar(2) * a3 + a4);
      }
      t = end;
    }
    if (q.allFinite() && v.allFinite()) {
      q_out = q;
      v_out = v;
    }
  }

  Inner& inner_;
  Config cfg_;
  LegModel<Scalar> model_;
  struct Command {
    Ropes tension_n{Ropes::Zero()};  ///< as the PLC applies it (preload clamp)
    Scalar acts_from_s{0};           ///< PLC time it acts from
  };
  std::array<Command, kHistory> history_{};
  Vector2 q_{Vector2::Zero()}, v_{Vector2::Zero()}, disturbance_{Vector2::Zero()};
  std::int32_t sample_cycle_{0}, next_apply_{0};
  Scalar grid_fraction_{0}, margin_{0};  ///< the grid's fraction of a cycle; the averaged margin
  bool have_sample_{false}, grid_started_{false};
};

}  // namespace rlc
