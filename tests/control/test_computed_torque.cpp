// Computed-torque controller and the JointController seam: the controllers
// satisfy the concept; with the exact leg model and no disturbance the closed
// loop obeys ë + K_d ė + K_p e = 0, checked against that ODE's analytic
// solution (the deviation must shrink with dt, as the torque is held over each
// period); faults give the safe torque.
#include <gtest/gtest.h>

#include <rlc/control/control.hpp>
#include <rlc/model/leg_model.hpp>
#include <rlc/sim/rk4.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include <cmath>
#include <limits>
#include <type_traits>

namespace {

template <typename S>
using Traj = rlc::JointTrajectory<S, 2, 8>;
template <typename S>
using Ct = rlc::ComputedTorqueController<S, 2, Traj<S>, rlc::LegModel<S>>;

static_assert(rlc::JointController<Ct<double>> && rlc::JointController<Ct<float>>);
static_assert(rlc::JointController<rlc::PdController<double, 2, Traj<double>>>);
static_assert(rlc::JointController<rlc::RepetitiveLearningController<float, 2, Traj<float>>>);
static_assert(rlc::JointController<rlc::RepetitiveLearningController<
                  double, 2, Traj<double>, rlc::PeriodicHatBasis<double, 20>>>);

// Without set_learning_frozen a controller is not a JointController.
struct NoFreeze {
  using Vector = Eigen::Vector2d;
  rlc::ControlOutput<double, 2> update(const rlc::ControlInput<double, 2>&) noexcept { return {}; }
  rlc::ControlOutput<double, 2> update(const rlc::GaitPhaseClock<double>&, const Vector&,
                                       const Vector&, double) noexcept {
    return {};
  }
  const Traj<double>& trajectory() const noexcept { return traj; }
  Traj<double> traj = rlc::presets::paper_gait<double>();
};
static_assert(!rlc::JointController<NoFreeze>);

// e(t) of ë + kd ė + kp e = 0 (underdamped: kd² < 4 kp).
double error_ode(double kp, double kd, double e0, double de0, double t) {
  const double a = kd / 2, wd = std::sqrt(kp - a * a);
  return std::exp(-a * t) * (e0 * std::cos(wd * t) + (de0 + a * e0) / wd * std::sin(wd * t));
}

struct RunResult {
  double max_deviation_rad = 0;  // max |e_k − e_ode(t_k)| over both joints
  double final_error_rad = 0;    // max |e| at the end
  int faults = 0, saturated = 0;
};

// The leg driven by the controller through the exact model, torque held over dt.
RunResult run_exact(double dt, double duration_s) {
  using V = Eigen::Vector2d;
  const auto params = rlc::LegParameters<double>::default_scenario();
  const rlc::LegModel<double> leg(params);
  rlc::ComputedTorqueGains<double, 2> g;
  g.kp_per_s2 << 100, 64;  // ω_n = 10, 8 rad/s
  g.kd_per_s << 12, 8;     // ζ = 0.6, 0.5
  Ct<double> ct(rlc::presets::paper_gait<double>(), leg, g);
  rlc::GaitPhaseClock<double> clock(ct.trajectory().omega_rad_s());
  const V e0(0.05, -0.03), de0(0.1, 0.2);
  const auto d0 = ct.trajectory().at_phase(0.0, 1.0);
  rlc::LegModel<double>::State x;
  x << d0.position + e0, d0.velocity + de0;
  RunResult r;
  const int steps = static_cast<int>(std::lround(duration_s / dt));
  for (int k = 0; k <= steps; ++k) {
    const V q = x.head<2>(), dq = x.tail<2>();
    const auto d = ct.trajectory().at_phase(clock.phase(), clock.speed_factor());
    const V e = q - d.position;
    for (int i = 0; i < 2; ++i)
      r.max_deviation_rad = std::max(r.max_deviation_rad,
                                     std::abs(e[i] - error_ode(g.kp_per_s2[i], g.kd_per_s[i], e0[i],
                                                               de0[i], clock.elapsed_s())));
    r.final_error_rad = e.cwiseAbs().maxCoeff();
    if (k == steps) break;
    const auto out = ct.update(clock, q, dq, dt);
    r.faults += rlc::is_fault(out.status);
    r.saturated += out.status == rlc::ControlStatus::kSaturated;
    const V tau = out.torque_nm;
    x = rlc::rk4_step([&](double, const auto& s) noexcept { return leg.state_derivative(s, tau); },
                      x, 0.0, dt);
    EXPECT_EQ(clock.advance(dt), rlc::ClockStatus::kOk);
  }
  return r;
}

TEST(ComputedTorque, ExactModelErrorFollowsTheClosedLoopOde) {
  const RunResult coarse = run_exact(1e-3, 2.0);
  const RunResult fine = run_exact(2.5e-4, 2.0);
  EXPECT_EQ(coarse.faults + fine.faults + coarse.saturated + fine.saturated, 0);
  // Same ODE up to the hold of τ over dt: first order in dt, so 4× smaller
  // dt gives ~4× smaller deviation (≥ 3×), and it is small against |e0| = 0.05.
  EXPECT_LT(fine.max_deviation_rad, 5e-4);
  EXPECT_GT(coarse.max_deviation_rad / fine.max_deviation_rad, 3.0)
      << coarse.max_deviation_rad << " " << fine.max_deviation_rad;
  // e → 0: the ODE's e^{-ζω_n t} (ζω_n ≥ 4 /s) leaves < 1e-3 of e0 after 2 s;
  // what remains is the hold of τ over dt, so it shrinks with dt too.
  EXPECT_LT(fine.final_error_rad, 0.01 * 0.05);
  EXPECT_LT(fine.final_error_rad, coarse.final_error_rad);
}

template <typename T>
class CtTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(CtTyped, Scalars);

TYPED_TEST(CtTyped, TrackingLimitAndBadInputGiveTheSafeTorque) {
  using S = TypeParam;
  using V = Eigen::Matrix<S, 2, 1>;
  const rlc::LegModel<S> leg(rlc::LegParameters<S>::default_scenario());
  rlc::ComputedTorqueGains<S, 2> g;
  g.max_tracking_error_rad = S(0.25);
  g.tau_max_nm << S(1e4), S(1e4);
  Ct<S> ct(rlc::presets::paper_gait<S>(), leg, g);
  rlc::ControlInput<S, 2> in;
  in.phase = S(0.3);
  in.dt_s = S(1e-3);
  const auto d = ct.trajectory().at_phase(in.phase, S(1));
  in.velocity_rad_s = d.velocity;
  // Just inside the limit: torque computed; just outside: fault, zero torque.
  in.position_rad = d.position + V(S(0.249), S(0));
  auto out = ct.update(in);
  EXPECT_EQ(out.status, rlc::ControlStatus::kOk);
  EXPECT_GT(out.torque_nm.cwiseAbs().maxCoeff(), S(0));
  in.position_rad = d.position + V(S(0), S(-0.251));
  out = ct.update(in);
  EXPECT_EQ(out.status, rlc::ControlStatus::kTrackingErrorLimit);
  EXPECT_EQ(out.torque_nm, V::Zero());
  in.position_rad = d.position;
  in.velocity_rad_s[1] = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(ct.update(in).status, rlc::ControlStatus::kInvalidInput);
  in.velocity_rad_s = d.velocity;
  in.dt_s = S(0);
  EXPECT_EQ(ct.update(in).status, rlc::ControlStatus::kInvalidStep);
  // On the trajectory: the feedback terms vanish, so the torque must give the
  // leg exactly θ̈_d. Checked through the forward dynamics (eq. 3 solved for
  // θ̈ with M⁻¹), not the inverse dynamics the controller calls.
  in.dt_s = S(1e-3);
  out = ct.update(in);
  Eigen::Matrix<S, 4, 1> x;
  x << d.position, d.velocity;
  const V accel = leg.state_derivative(x, out.torque_nm).template tail<2>();
  const S tol = std::is_same_v<S, float> ? S(1e-3) : S(1e-9);  // M's condition × ε
  EXPECT_LE((accel - d.acceleration).cwiseAbs().maxCoeff(),
            tol * (S(1) + d.acceleration.cwiseAbs().maxCoeff()));
}

TYPED_TEST(CtTyped, ClipsToTauMax) {
  using S = TypeParam;
  using V = Eigen::Matrix<S, 2, 1>;
  const rlc::LegModel<S> leg(rlc::LegParameters<S>::default_scenario());
  rlc::ComputedTorqueGains<S, 2> g;
  g.tau_max_nm << S(5), S(3);
  Ct<S> ct(rlc::presets::paper_gait<S>(), leg, g);
  rlc::ControlInput<S, 2> in;
  in.dt_s = S(1e-3);
  const auto d = ct.trajectory().at_phase(S(0), S(1));
  in.position_rad = d.position + V(S(0.2), S(-0.2));
  in.velocity_rad_s = d.velocity;
  const auto out = ct.update(in);
  EXPECT_EQ(out.status, rlc::ControlStatus::kSaturated);
  EXPECT_LE(std::abs(out.torque_nm[0]), S(5));
  EXPECT_LE(std::abs(out.torque_nm[1]), S(3));
  EXPECT_TRUE(out.saturated[0] || out.saturated[1]);
}

TEST(ComputedTorque, BadGainsNameTheField) {
  rlc::ComputedTorqueGains<double, 2> g;
  g.kd_per_s[1] = -1;
  try {
    Ct<double> ct(rlc::presets::paper_gait<double>(),
                  rlc::LegModel<double>(rlc::LegParameters<double>::default_scenario()), g);
    FAIL() << "accepted kd_per_s[1] = -1";
  } catch (const rlc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("computed_torque.kd_per_s[1]"), std::string::npos)
        << e.what();
  }
}

}  // namespace

namespace {

// update(in, reference) is update(in) with the reference evaluated by the
// caller: over 2 000 periods of an off-gait leg (so the learner moves) both give
// the same output bit for bit, the reference given is the one tracked, and bad
// input is refused before the reference is used.
template <typename Controller>
void expect_reference_overload_matches(Controller a, Controller b) {
  const auto gait = a.trajectory();
  rlc::ControlInput<double, 2> in;
  in.dt_s = 0.001;
  for (int k = 0; k < 2000; ++k) {
    in.phase = std::fmod(0.37 + k * 1e-3 / 3.0, 1.0);
    in.time_s = k * 1e-3;
    in.position_rad = gait.at_phase(in.phase).position + Eigen::Vector2d(0.05, -0.03);
    in.velocity_rad_s = Eigen::Vector2d(0.2 * std::sin(k * 1e-2), -0.1);
    const auto oa = a.update(in);
    const auto ob = b.update(in, gait.at_phase(rlc::wrap_phase(in.phase), in.speed_factor));
    ASSERT_EQ(oa.status, ob.status) << k;
    ASSERT_EQ(oa.torque_nm, ob.torque_nm) << k;
    ASSERT_EQ(oa.e_f_rad, ob.e_f_rad) << k;
    ASSERT_EQ(oa.disturbance_nm, ob.disturbance_nm) << k;
  }
  // The reference given is the one tracked (not re-evaluated inside).
  auto shifted = gait.at_phase(rlc::wrap_phase(in.phase), in.speed_factor);
  shifted.position += Eigen::Vector2d(0.01, -0.02);
  const auto os = b.update(in, shifted);
  ASSERT_FALSE(rlc::is_fault(os.status));
  EXPECT_EQ(os.e_f_rad, Eigen::Vector2d(in.position_rad - shifted.position));
  auto bad = in;
  bad.dt_s = -1.0;
  const auto refused = b.update(bad, gait.at_phase(0.5));
  EXPECT_EQ(refused.status, rlc::ControlStatus::kInvalidStep);
  EXPECT_EQ(refused.torque_nm, Eigen::Vector2d::Zero());
}

TEST(JointControllerSeam, ReferenceOverloadMatchesUpdate) {
  const auto gait = rlc::presets::paper_gait<double>();
  const auto rlc_gains = rlc::presets::tuned_default<double>();
  const rlc::RepetitiveLearningController<double, 2, Traj<double>> rlc(gait, rlc_gains);
  expect_reference_overload_matches(rlc, rlc);
  const rlc::PdController<double, 2, Traj<double>> pd(gait, rlc::pd_gains_matching(rlc_gains));
  expect_reference_overload_matches(pd, pd);
  const Ct<double> ct(gait, rlc::LegModel<double>(rlc::LegParameters<double>::default_scenario()),
                      rlc::computed_torque_gains_matching(rlc_gains));
  expect_reference_overload_matches(ct, ct);
}

}  // namespace
