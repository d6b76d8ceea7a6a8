// Closed-loop tests on the 2-DOF leg (LegBench, 1 kHz, RK4): the soak (1000
// gait cycles with measurement noise), speed changes at run time, soft start
// and stop. Built with -O2 (3 M periods in the soak).
#include <gtest/gtest.h>

#include <rlc/control/control.hpp>
#include <rlc/learning/learned_profile.hpp>
#include <rlc/safety/safety.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include "leg_bench.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <vector>

namespace {

using Traj = rlc::JointTrajectory<double, 2, 8>;
using Rlc = rlc::RepetitiveLearningController<double, 2, Traj>;
using Pd = rlc::PdController<double, 2, Traj>;
using rlc::test::EncoderSensor;
using rlc::test::LegBench;

constexpr double kDeg = std::numbers::pi / 180.0;
// Sensing of the soak and the speed-change tests (see EncoderSensor): θ noise
// σ = 0.1°, θ̇ noise of the differentiated encoder filtered at 5 Hz — the
// lowest cut-off that still passes the paper gait's 8th harmonic (2.67 Hz)
// with margin; σ_θ̇ = 0.054 rad/s (3.1°/s).
constexpr double kSigmaRad = 0.1 * kDeg;
constexpr double kVelocityCutoffHz = 5.0;

// Per-cycle RMS of ‖θ − θ_d‖ (true state, reference at the clock's speed).
struct CycleRms {
  std::vector<double> rms;
  double sq = 0;
  int n = 0;
  std::int64_t cycle = 0;
  void add(const rlc::test::BenchSample& s, const Eigen::Vector2d& desired) {
    if (s.cycle != cycle) {
      rms.push_back(std::sqrt(sq / n));
      sq = 0;
      n = 0;
      cycle = s.cycle;
    }
    sq += (s.q - desired).squaredNorm();
    ++n;
  }
};

TEST(EncoderSensor, VelocityNoiseHasTheStatedDeviation) {
  // Closed form σ_θ̇ = σ_θ (1−α)/dt · √(2/(1+α)) ≈ 2π f_c σ_θ, checked on 400 k samples.
  const double dt = 1e-3;
  const double expected = EncoderSensor::velocity_sigma(kSigmaRad, kVelocityCutoffHz, dt);
  EXPECT_NEAR(expected, 2 * std::numbers::pi * kVelocityCutoffHz * kSigmaRad, 0.03 * expected);
  EncoderSensor s(kSigmaRad, kVelocityCutoffHz, dt, 3);
  double sq_q = 0, sq_v = 0;
  const int n = 400000;
  Eigen::Vector2d q, dq;
  for (int k = 0; k < n; ++k) {
    s.measure(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), q, dq);
    sq_q += q.squaredNorm() / 2;
    sq_v += dq.squaredNorm() / 2;
  }
  EXPECT_NEAR(std::sqrt(sq_q / n), kSigmaRad, 0.01 * kSigmaRad);
  EXPECT_NEAR(std::sqrt(sq_v / n), expected, 0.03 * expected);
}

// 1000 gait cycles (3 M periods) of the tuned RLC with measurement noise and
// the supervisor watching every sample.
//
// Bounds on what is learned, and why they hold: every k̂ update is followed by
// the box projection |k̂_j^i| ≤ k_max[i] (50 / 30 N·m, tuned_default), and the
// Q-filter step is a convex combination of projected values; the hats are a
// partition of unity, so |D̂_i(φ)| ≤ k_max[i] at every phase. L̂ is clamped to
// [0, L̄] = [0, (2, 2, 1, 0.5)] after every step of eq. (12), so the robust
// term is bounded by L̄ᵀΦ. Those are hard bounds. What keeps the learned
// state from wandering towards them under noise are the tuned default's Q-filter
// (β = 0.05: the node-to-node modes of k̂, which eq. (18) alone lets
// random-walk) and dead zone (δ = 0.1 rad/s on ‖e_s‖: L̂ stops integrating
// noise once h(t) → 0). Without them this run drifts: k̂ moves 3.8 N·m RMS
// (hip) between cycles 20 and 1000, L̂ reaches L̄, and single cycles reach 2×
// the cycle-20 error.
TEST(Soak, ThousandCyclesWithNoiseStayBoundedAndEveryCycleTracksWithinTwiceTheTwentyCycleError) {
  const auto traj = rlc::presets::paper_gait<double>();
  const auto gains = rlc::presets::tuned_default<double>();
  Rlc rlc_ctrl(traj, gains);
  LegBench bench(traj.omega_rad_s());
  bench.start_on(traj);
  EncoderSensor sensor(kSigmaRad, kVelocityCutoffHz, bench.dt(), 2024);
  bench.set_sensor(&sensor);
  rlc::SafetySupervisor<double, 2> sup(rlc::presets::leg_supervisor<double>());
  sup.check_trajectory(traj);

  CycleRms rms;
  std::int64_t faults = 0, controller_faults = 0;
  double k_abs_max[2] = {0, 0}, d_hat_max[2] = {0, 0};
  Eigen::Vector4d l_hat_max = Eigen::Vector4d::Zero();
  Eigen::MatrixXd k_at_20;
  bool finite = true;
  const int cycles = 1000;
  while (bench.clock().cycle() < cycles) {
    const double phase = bench.clock().phase();
    const auto s = bench.step<double>(rlc_ctrl);
    if (rlc::is_fault(s.status)) ++controller_faults;
    // The supervisor sees what the controller saw (a PLC echoing in lock-step).
    rlc::SupervisedFeedback<double, 2> fb;
    fb.position_rad = s.q_meas;
    fb.velocity_rad_s = s.dq_meas;
    fb.desired_position_rad = traj.at_phase(phase).position;
    fb.sequence_echo = sup.last_sequence();
    sup.next_sequence();
    if (sup.check_feedback(fb) != rlc::SafetyVerdict::kOk) {
      if (faults++ < 3) ADD_FAILURE() << "false alarm: " << sup.fault().message();
      sup.reset();
    }
    rms.add(s, traj.at_phase(s.phase).position);
    if (bench.clock().cycle() != s.cycle) {  // end of a cycle: the learned state
      const auto& k = rlc_ctrl.disturbance_learner().coefficients();
      finite = finite && k.allFinite() && rlc_ctrl.impedance_law().estimate().allFinite();
      for (int i = 0; i < 2; ++i)
        k_abs_max[i] = std::max(k_abs_max[i], k.row(i).cwiseAbs().maxCoeff());
      for (int m = 0; m < 16; ++m) {
        const auto d = rlc_ctrl.disturbance_learner().estimate((m + 0.37) / 16.0);
        for (int i = 0; i < 2; ++i) d_hat_max[i] = std::max(d_hat_max[i], std::abs(d[i]));
      }
      l_hat_max = l_hat_max.cwiseMax(rlc_ctrl.impedance_law().estimate());
      if (s.cycle + 1 == 20) k_at_20 = k;
    }
  }
  rms.rms.push_back(std::sqrt(rms.sq / rms.n));
  ASSERT_EQ(int(rms.rms.size()), cycles);
  EXPECT_EQ(faults, 0);
  EXPECT_EQ(controller_faults, 0);
  EXPECT_TRUE(finite);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LE(k_abs_max[i], gains.k_max_nm[i]) << i;
    EXPECT_LE(d_hat_max[i], gains.k_max_nm[i]) << i;
  }
  for (int m = 0; m < 4; ++m) {
    EXPECT_GE(l_hat_max[m], 0.0);
    EXPECT_LE(l_hat_max[m], gains.l_max[m]) << m;
  }
  // "Its 20-cycle value": the mean RMS of cycles 16–20 (one noisy cycle alone
  // scatters by ~10 %). Learning must have converged by then...
  double ref = 0;
  for (int c = 15; c < 20; ++c) ref += rms.rms[std::size_t(c)] / 5;
  EXPECT_LT(ref, 0.02 * rms.rms[0]);
  // ...and every later cycle, each on its own, within twice that.
  double worst = 0;
  int worst_cycle = 0;
  for (int c = 20; c < cycles; ++c)
    if (rms.rms[std::size_t(c)] > worst) {
      worst = rms.rms[std::size_t(c)];
      worst_cycle = c + 1;
    }
  EXPECT_LE(worst, 2 * ref) << "cycle " << worst_cycle;
  // k̂ settles: its RMS change from cycle 20 to 1000 stays small against the
  // bounds (3.8 / 1.4 N·m without the Q-filter).
  const Eigen::MatrixXd drift = rlc_ctrl.disturbance_learner().coefficients() - k_at_20;
  const double n = double(drift.cols());
  const double drift_rms[2] = {std::sqrt(drift.row(0).squaredNorm() / n),
                               std::sqrt(drift.row(1).squaredNorm() / n)};
  EXPECT_LE(drift_rms[0], 2.0);
  EXPECT_LE(drift_rms[1], 0.8);
  std::printf(
      "soak: cycle-1 RMS %.3f deg, cycles 16-20 %.4f deg, worst later cycle %.4f deg (cycle %d, "
      "%.2fx); max |k| %.1f / %.1f N.m (bounds %.0f / %.0f), k drift 20->1000 %.2f / %.2f N.m RMS; "
      "L_hat max %.3f %.3f %.3f %.3f (bound 2 2 1 0.5)\n",
      rms.rms[0] / kDeg, ref / kDeg, worst / kDeg, worst_cycle, worst / ref, k_abs_max[0],
      k_abs_max[1], gains.k_max_nm[0], gains.k_max_nm[1], drift_rms[0], drift_rms[1], l_hat_max[0],
      l_hat_max[1], l_hat_max[2], l_hat_max[3]);
}

// Runs `controller` for `before` cycles at 1.0×, then commands 0.8× — through
// `ramp` when given, else at once — and runs `after` more cycles. Returns the
// per-cycle RMS and the index of the first cycle run entirely at 0.8×.
template <typename Controller>
std::vector<double> speed_change_run(Controller& c, const rlc::GaitSpeedRamp<double>* ramp,
                                     bool noise, int before, int after, int* first_full = nullptr) {
  const auto traj = rlc::presets::paper_gait<double>();
  LegBench bench(traj.omega_rad_s());
  bench.start_on(traj);
  EncoderSensor sensor(kSigmaRad, kVelocityCutoffHz, bench.dt(), 77);
  if (noise) bench.set_sensor(&sensor);
  rlc::GaitSpeedRamp<double> local = ramp ? *ramp : rlc::GaitSpeedRamp<double>(1e9);
  CycleRms rms;
  int full = -1;
  bool at_target_since_cycle_start = false;
  while (bench.clock().cycle() < before + after) {
    if (bench.clock().cycle() >= before) {
      EXPECT_EQ(local.set_target(0.8), rlc::ClockStatus::kOk);
      EXPECT_EQ(local.advance(bench.clock(), bench.dt()), rlc::ClockStatus::kOk);
    }
    const auto s = bench.step<double>(c);
    EXPECT_FALSE(rlc::is_fault(s.status));
    rms.add(s, traj.at_phase(s.phase, bench.clock().speed_factor()).position);
    if (bench.clock().cycle() != s.cycle) {  // cycle s.cycle just ended
      if (full < 0 && at_target_since_cycle_start) full = int(s.cycle);
      at_target_since_cycle_start = local.target() == 0.8 && local.settled(bench.clock());
    }
  }
  rms.rms.push_back(std::sqrt(rms.sq / rms.n));
  if (first_full) *first_full = full;
  return rms.rms;
}

// The criterion, through the supported way to change speed at run
// time (GaitSpeedRamp on the phase clock, default rate 0.2 per 30 s), with
// the soak's sensing: the next cycle after the change — and every cycle during
// it — within 3× the steady error before the change, and far below PD.
TEST(SpeedChange, RampedChangeToPointEightKeepsTheErrorWithinThreeTimesSteady) {
  const auto traj = rlc::presets::paper_gait<double>();
  const auto gains = rlc::presets::tuned_default<double>();
  Rlc rlc_ctrl(traj, gains);
  Pd pd(traj, rlc::pd_gains_matching(gains));
  const rlc::GaitSpeedRamp<double> ramp;
  const int before = 20, after = 16;
  int first_full = -1;
  const auto r = speed_change_run(rlc_ctrl, &ramp, true, before, after, &first_full);
  const auto p = speed_change_run(pd, &ramp, true, before, after);
  ASSERT_GT(first_full, before);
  ASSERT_LT(first_full, before + after);
  double steady = 0;
  for (int c = before - 5; c < before; ++c) steady += r[std::size_t(c)] / 5;
  EXPECT_LE(r[std::size_t(first_full)], 3 * steady) << "next cycle at 0.8x: " << first_full;
  for (int c = before; c < before + after; ++c) {
    EXPECT_LE(r[std::size_t(c)], 3 * steady) << "cycle " << c + 1;
    EXPECT_LE(r[std::size_t(c)], 0.02 * p[std::size_t(c)]) << "cycle " << c + 1;
  }
  std::printf("speed ramp: steady %.4f deg; cycle after the change %.4f deg (%.2fx); PD %.3f deg\n",
              steady / kDeg, r[std::size_t(first_full)] / kDeg, r[std::size_t(first_full)] / steady,
              p[std::size_t(first_full)] / kDeg);
}

// An abrupt change (set_speed at a cycle boundary). The phase-indexed D̂ stays
// aligned, so the error does not go back to the first-cycle level and stays
// far below PD; but k̂ also holds the speed-dependent part of the leg's
// dynamics (inertia ∝ speed², friction ∝ speed), which no phase-indexed
// learner can carry across speeds: the next cycle is ~10× the noisy steady
// error (~100× the noise-free one) and settles back to 3× within 3 cycles.
TEST(SpeedChange, AbruptChangeStaysFarBelowFirstCycleAndPdAndRecovers) {
  const auto traj = rlc::presets::paper_gait<double>();
  const auto gains = rlc::presets::tuned_default<double>();
  Rlc rlc_ctrl(traj, gains);
  Pd pd(traj, rlc::pd_gains_matching(gains));
  const int before = 20, after = 6;
  const auto r = speed_change_run(rlc_ctrl, nullptr, true, before, after);
  const auto p = speed_change_run(pd, nullptr, true, before, after);
  double steady = 0;
  for (int c = before - 5; c < before; ++c) steady += r[std::size_t(c)] / 5;
  const double next = r[std::size_t(before)];
  EXPECT_LE(next, 0.15 * r[0]) << "back near the first-cycle level";
  EXPECT_LE(next, 0.05 * p[std::size_t(before)]);
  EXPECT_LE(r[std::size_t(before + 2)], 3 * steady);
  std::printf(
      "abrupt 0.8x: first cycle %.3f deg, steady %.4f deg, next %.4f deg (%.1fx steady), "
      "then %.4f, %.4f; PD %.3f deg\n",
      r[0] / kDeg, steady / kDeg, next / kDeg, next / steady, r[std::size_t(before + 1)] / kDeg,
      r[std::size_t(before + 2)] / kDeg, p[std::size_t(before)] / kDeg);
}

// Soft start from a resting posture into the gait with a patient's learned
// profile, two cycles of walking, soft stop back to rest.
struct SoftRun {
  std::vector<Eigen::Vector2d> reference, torque, q, dq;
  std::vector<rlc::GaitMode> mode;
  std::vector<double> phase;
  std::size_t start = 0, walking = 0, stop = 0, resting = 0;  // period indices
  bool k_frozen_in_ramps = true, k_learned_walking = false;
};

SoftRun soft_run(bool hard_start) {
  const auto gait = rlc::presets::paper_gait<double>();
  const auto gains = rlc::presets::tuned_default<double>();
  // A profile learned earlier (15 cycles on the gait).
  Rlc teacher(gait, gains);
  {
    LegBench b(gait.omega_rad_s());
    b.start_on(gait);
    while (b.clock().cycle() < 15) b.step<double>(teacher);
  }
  const auto profile = rlc::capture_profile(teacher, "patient");

  using Soft = rlc::SoftStartTrajectory<double, 2, Traj>;
  rlc::GaitTransition<double> tr(3.0);
  const Eigen::Vector2d rest(0.0, 5 * kDeg);
  const Soft ref(gait, rest, tr);
  rlc::RepetitiveLearningController<double, 2, Soft> c(ref, gains);
  rlc::apply_profile(c, profile, "patient");
  rlc::SafetySupervisor<double, 2> sup(rlc::presets::leg_supervisor<double>());
  sup.check_trajectory(gait);
  sup.check_posture("rest", rest);

  LegBench bench(gait.omega_rad_s());
  bench.set_state(rest, Eigen::Vector2d::Zero());
  SoftRun out;
  // (Eigen copies, not std::vector(ptr, ptr): GCC 12 -O2 warns falsely,
  // -Wfree-nonheap-object, on the latter here.)
  using K = Eigen::Matrix<double, 2, Eigen::Dynamic>;
  const auto k_bits = [&]() -> K { return c.disturbance_learner().coefficients(); };
  K k_at_start;
  const std::size_t periods = 14000;  // 0.5 rest, 3 ramp, 6 walk, 3 ramp, 1.5 rest (s)
  for (std::size_t n = 0; n < periods; ++n) {
    if (n == 500) {
      out.start = n;
      k_at_start = k_bits();
      if (hard_start)
        tr.set_walking();
      else
        tr.start();
    }
    if (n == 9500) {
      out.stop = n;
      tr.stop();
    }
    tr.sync(c, !sup.faulted());
    bench.set_disturbance_scale(tr.blend());  // the foot meets the belt as the gait fades in
    const double phase = bench.clock().phase();
    out.reference.push_back(c.trajectory().at_phase(phase, 1.0).position);
    out.mode.push_back(tr.mode());
    out.phase.push_back(phase);
    const auto s = bench.step<double>(c);
    rlc::SupervisedFeedback<double, 2> fb;
    fb.position_rad = s.q_meas;
    fb.velocity_rad_s = s.dq_meas;
    fb.desired_position_rad = out.reference.back();
    fb.sequence_echo = sup.last_sequence();
    sup.next_sequence();
    if (!hard_start) {
      EXPECT_EQ(sup.check_feedback(fb), rlc::SafetyVerdict::kOk) << n;
      EXPECT_FALSE(rlc::is_fault(s.status)) << n;
    }
    out.torque.push_back(s.torque_nm);
    out.q.push_back(s.q);
    out.dq.push_back(s.dq);
    const auto before = tr.mode();
    EXPECT_EQ(tr.advance(bench.dt()), rlc::ClockStatus::kOk);
    if (before == rlc::GaitMode::kStarting && tr.mode() == rlc::GaitMode::kWalking) {
      out.walking = n + 1;
      if (!(k_bits().array() == k_at_start.array()).all()) out.k_frozen_in_ramps = false;
    }
    if (before == rlc::GaitMode::kStopping && tr.mode() == rlc::GaitMode::kResting)
      out.resting = n + 1;
    if (n + 1 == 9500) {
      out.k_learned_walking = !(k_bits().array() == k_at_start.array()).all();
      k_at_start = k_bits();
    }
  }
  if (!(k_bits().array() == k_at_start.array()).all()) out.k_frozen_in_ramps = false;
  if (hard_start) out.walking = out.start;
  return out;
}

double max_step_in(const std::vector<Eigen::Vector2d>& v, std::size_t from, std::size_t to) {
  double m = 0;
  for (std::size_t n = std::max<std::size_t>(from, 1); n < std::min(to, v.size()); ++n)
    m = std::max(m, (v[n] - v[n - 1]).cwiseAbs().maxCoeff());
  return m;
}

TEST(SoftStart, RampsFromRestIntoTheGaitAndBackWithoutAStep) {
  const auto r = soft_run(false);
  const auto gait = rlc::presets::paper_gait<double>();
  const Eigen::Vector2d rest(0.0, 5 * kDeg);
  ASSERT_EQ(r.start, 500u);
  EXPECT_NEAR(double(r.walking - r.start), 3000, 2);  // 3 s ramp
  EXPECT_NEAR(double(r.resting - r.stop), 3000, 2);

  // Reference: no step anywhere. Bound from the blend's derivative, computed
  // here: |θ̇_d| ≤ max|θ̇_g| + (15/8)(1/T_ramp) max|θ_g − q_r|.
  double v_gait = 0, dist = 0;
  for (int k = 0; k < 3000; ++k) {
    const auto p = gait.at_phase(k / 3000.0);
    v_gait = std::max(v_gait, p.velocity.cwiseAbs().maxCoeff());
    dist = std::max(dist, (p.position - rest).cwiseAbs().maxCoeff());
  }
  const double dt = 1e-3;
  const double bound = (v_gait + 15.0 / 8.0 / 3.0 * dist) * dt * 1.01;
  EXPECT_LE(max_step_in(r.reference, 0, r.reference.size()), bound);
  // Exact end points: rest before the start and after the stop; the gait on it.
  for (std::size_t n = 0; n <= r.start; ++n) EXPECT_EQ(r.reference[n], rest);
  for (std::size_t n = r.resting; n < r.reference.size(); ++n) EXPECT_EQ(r.reference[n], rest);
  for (std::size_t n = r.walking; n < r.stop; n += 97)
    EXPECT_LT((r.reference[n] - gait.at_phase(r.phase[n]).position).norm(), 1e-12) << n;

  // Torque: no step at the start, at the end of either ramp and at the stop.
  // Without the ramp (the control run below) the first period alone steps by
  // several N·m; with it, 100 ms around each transition change by < 0.05 N·m
  // per period — smaller than the torque changes of steady walking.
  const double at_start = max_step_in(r.torque, r.start - 100, r.start + 100);
  const double at_walk = max_step_in(r.torque, r.walking - 100, r.walking + 100);
  const double at_stop = max_step_in(r.torque, r.stop - 100, r.stop + 100);
  const double at_rest = max_step_in(r.torque, r.resting - 100, r.resting + 100);
  const double walking = max_step_in(r.torque, r.walking + 100, r.stop - 100);
  for (double x : {at_start, at_walk, at_stop, at_rest}) {
    EXPECT_LT(x, 0.05);
    EXPECT_LT(x, walking);
  }
  // The leg follows the blended reference, and comes to rest at the posture.
  double track = 0;
  for (std::size_t n = r.start; n < r.resting; ++n)
    track = std::max(track, (r.q[n] - r.reference[n]).cwiseAbs().maxCoeff());
  // (the learned D̂ is faded in by β, but the leg's own dynamics along the
  // blended path are not the gait's: a few degrees, far inside the 15° limit)
  EXPECT_LT(track, 3.0 * kDeg);
  // At rest the guidance is 0: the linear feedback τ = −(K_p + K_s Λ)(q − q_r)
  // alone holds the leg against its static torque G(q) + E(q). The leg must
  // settle at that equilibrium, solved here by Newton's method on the model's
  // inverse dynamics (finite-difference Jacobian).
  const rlc::LegModel<double> leg(rlc::LegParameters<double>::default_scenario());
  const auto g = rlc::presets::tuned_default<double>();
  const Eigen::Vector2d k_fb = g.kp + g.ks.cwiseProduct(g.lambda);
  const auto residual = [&](const Eigen::Vector2d& q) -> Eigen::Vector2d {
    return -k_fb.cwiseProduct(q - rest) -
           leg.inverse_dynamics(q, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  };
  Eigen::Vector2d q_eq = rest;
  for (int it = 0; it < 30; ++it) {
    Eigen::Matrix2d jac;
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d h = Eigen::Vector2d::Zero();
      h[j] = 1e-6;
      jac.col(j) = (residual(q_eq + h) - residual(q_eq - h)) / 2e-6;
    }
    q_eq -= jac.lu().solve(residual(q_eq));
  }
  EXPECT_LT(residual(q_eq).norm(), 1e-9);
  EXPECT_LT((r.q.back() - q_eq).cwiseAbs().maxCoeff(), 0.05 * kDeg)
      << "rest " << r.q.back().transpose() << " equilibrium " << q_eq.transpose();
  // Learning frozen while ramping, active while walking.
  EXPECT_TRUE(r.k_frozen_in_ramps);
  EXPECT_TRUE(r.k_learned_walking);
  std::printf(
      "soft start: max |dtau| per period at start %.4f, ramp end %.4f, stop %.4f, rest %.4f, "
      "walking %.3f N.m; max tracking %.3f deg\n",
      at_start, at_walk, at_stop, at_rest, walking, track / kDeg);
}

TEST(SoftStart, HardStartIsTheStepTheRampRemoves) {
  // Control experiment: jumping straight onto the gait at full guidance.
  const auto r = soft_run(true);
  EXPECT_GT(max_step_in(r.torque, r.start - 1, r.start + 2), 1.0);
}

}  // namespace
