// Closed loop on a plant written here: unit inertia per joint, viscous friction
// and the periodic stance-step disturbance of docs/design.md §5, tracking the paper
// gait at 1 kHz (RK4, torque held over each step). PD's per-cycle RMS error
// settles and stays flat; RLC's falls by at least 10× within 20 cycles.
#include <gtest/gtest.h>

#include <rlc/control/control.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include <cmath>
#include <type_traits>
#include <vector>

namespace {

template <typename T>
class ClosedLoopTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ClosedLoopTyped, Scalars);

template <typename S>
using Traj = rlc::JointTrajectory<S, 2, 8>;

// Plant: θ̈_i = τ_i − D_i(φ) − b_i θ̇_i, D = (+5, −2.5) N·m during the first 60 %
// of each cycle (stance), zero otherwise. Integrated in double.
struct Plant {
  double q[2];
  double v[2];
  static constexpr double kDamping[2] = {1.0, 0.5};

  static double disturbance(int i, double phase) {
    const double p = phase - std::floor(phase);
    if (p >= 0.6) return 0;
    return i == 0 ? 5.0 : -2.5;
  }

  // RK4 over dt with τ held; the disturbance follows the phase inside the step.
  void step(const double tau[2], double phase, double rate, double dt) {
    for (int i = 0; i < 2; ++i) {
      auto acc = [&](double vel, double s) {
        return tau[i] - disturbance(i, phase + rate * s) - kDamping[i] * vel;
      };
      const double k1q = v[i], k1v = acc(v[i], 0);
      const double k2q = v[i] + 0.5 * dt * k1v, k2v = acc(k2q, 0.5 * dt);
      const double k3q = v[i] + 0.5 * dt * k2v, k3v = acc(k3q, 0.5 * dt);
      const double k4q = v[i] + dt * k3v, k4v = acc(k4q, dt);
      q[i] += dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q);
      v[i] += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
  }
};

// Per-cycle RMS of ‖e_f‖ (rad) for `cycles` gait cycles; index c = cycle c+1.
template <typename S, typename Controller>
std::vector<double> run(Controller& ctrl, int cycles) {
  const auto traj = rlc::presets::paper_gait<double>();
  rlc::GaitPhaseClock<S> clock(S(2.094));
  const double dt = 1e-3;
  const double rate = 2.094 / (2 * M_PI);
  const auto start = traj.at_phase(0.0);
  Plant plant{{start.position[0], start.position[1]}, {start.velocity[0], start.velocity[1]}};
  std::vector<double> rms;
  double sum = 0;
  int count = 0;
  std::int64_t cycle = 0;
  while (static_cast<int>(rms.size()) < cycles) {
    const double phase = double(clock.phase());
    const auto d = traj.at_phase(phase);
    const double e0 = plant.q[0] - d.position[0], e1 = plant.q[1] - d.position[1];
    sum += e0 * e0 + e1 * e1;
    ++count;
    const Eigen::Matrix<S, 2, 1> q(S(plant.q[0]), S(plant.q[1]));
    const Eigen::Matrix<S, 2, 1> v(S(plant.v[0]), S(plant.v[1]));
    const auto out = ctrl.update(clock, q, v, S(dt));
    EXPECT_FALSE(rlc::is_fault(out.status));
    if (rlc::is_fault(out.status)) return rms;
    const double tau[2] = {double(out.torque_nm[0]), double(out.torque_nm[1])};
    plant.step(tau, phase, rate, dt);
    EXPECT_EQ(clock.advance(S(dt)), rlc::ClockStatus::kOk);
    if (clock.cycle() != cycle) {
      cycle = clock.cycle();
      rms.push_back(std::sqrt(sum / count));
      sum = 0;
      count = 0;
    }
  }
  return rms;
}

TYPED_TEST(ClosedLoopTyped, PdStaysFlatAndRlcFallsTenfoldWithin20Cycles) {
  using S = TypeParam;
  const auto gains = rlc::presets::paper_table2<S>();
  rlc::RepetitiveLearningController<S, 2, Traj<S>, rlc::PeriodicHatBasis<S, 20>> rlc_ctrl(
      rlc::presets::paper_gait<S>(), gains);
  rlc::PdController<S, 2, Traj<S>> pd(rlc::presets::paper_gait<S>(), rlc::pd_gains_matching(gains));
  const auto e_pd = run<S>(pd, 20);
  const auto e_rlc = run<S>(rlc_ctrl, 20);
  ASSERT_EQ(e_pd.size(), 20u);
  ASSERT_EQ(e_rlc.size(), 20u);
  for (int c = 0; c < 20; ++c)
    std::printf("cycle %2d  PD %.3e  RLC %.3e rad\n", c + 1, e_pd[c], e_rlc[c]);
  // PD: the disturbance error repeats every cycle.
  EXPECT_GT(e_pd[19], 1e-2);
  EXPECT_NEAR(e_pd[19], e_pd[4], 0.1 * e_pd[4]);
  // RLC: starts like PD (nothing learned yet), then learns the disturbance.
  EXPECT_NEAR(e_rlc[0], e_pd[0], 0.5 * e_pd[0]);
  EXPECT_LE(e_rlc[19], e_rlc[0] / 10);
  EXPECT_LE(e_rlc[19], e_pd[19] / 10);
}

}  // namespace
