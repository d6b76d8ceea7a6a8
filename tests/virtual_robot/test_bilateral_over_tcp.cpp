// Both legs over real sockets: a supervised BilateralControlLoop on
// S7Transport → node-snap7 server ← rlc_virtual_robot --bilateral (the
// two-leg stub PLC as its own process). Oracle: the same loop on the
// in-process BilateralSimulatedPlc; the transport waits for the echo of each
// command (await_echo, the lockstep robot), so the two runs see the same
// bytes and must agree bit for bit, period by period, on both legs.
#include "../bilateral/bilateral_rig.hpp"
#include "../transport/snap7_server_process.hpp"
#include "virtual_robot_process.hpp"

#include <gtest/gtest.h>
#include <rlc/transport/s7/s7.hpp>

#include <array>
#include <chrono>
#include <cstdio>
#include <vector>

namespace {

using namespace std::chrono_literals;
using namespace rlc;
using test::BilateralRig;
using test::Rlc;
using Supervised = LoopSafetySupervisor<double>;
using SteadyClock = std::chrono::steady_clock;

constexpr int kCycles = 3;

TEST(VirtualRobot, BothLegsOverTcpAgreeWithTheInProcessPlcBitForBit) {
  // In-process reference: the same supervised loop on the two-leg stub.
  std::vector<std::array<Eigen::Matrix<double, 6, 1>, 2>> ref;
  {
    BilateralRig<Rlc, Supervised> rig;
    while (rig.loop->clock().cycle() < kCycles) {
      const auto b = rig.loop->step();
      ASSERT_EQ(b.status, LoopStatus::kOk) << to_string(b.status);
      ref.push_back({b.leg[0].tension_n, b.leg[1].tension_n});
    }
  }

  test::VirtualRobotRig rig({"--bilateral"});
  ASSERT_TRUE(rig.start());
  S7TransportConfig tc;
  tc.client.port = rig.port;
  tc.command_db = test::VirtualRobotRig::kCommandDb;
  tc.feedback_db = test::VirtualRobotRig::kFeedbackDb;
  tc.await_echo = true;
  S7Transport s7(tc);
  ASSERT_EQ(s7.connect(TransportClock::now() + 3s), TransportStatus::kOk);
  BilateralRig<Rlc, Supervised> parts;  // gait, controllers, solvers, geometry (its PLC unused)
  ControlLoopConfig<double> cfg;
  cfg.max_sequence_lag = 1;  // a poll that runs into its deadline sees a lag of 1
  BilateralControlLoop<Rlc, test::Solver, S7Transport, Supervised> loop(
      {parts.left_controller, parts.right_controller}, {parts.left_solver, parts.right_solver}, s7,
      parts.geometry, cfg, BilateralRig<Rlc, Supervised>::supervisors(parts.gait));

  const auto give_up = SteadyClock::now() + 60s;
  std::size_t k = 0, lagged = 0, differ = 0;
  for (; k < ref.size() && SteadyClock::now() < give_up; ++k) {
    const auto now = TransportClock::now();
    const auto b = loop.step(now + 2s, now + 4s);
    ASSERT_EQ(b.status, LoopStatus::kOk) << to_string(b.status) << " at " << k;
    lagged += k > 0 && b.leg[0].sequence_echo != b.leg[0].sequence - 1;
    for (int i = 0; i < 2; ++i) differ += b.leg[std::size_t(i)].tension_n != ref[k][std::size_t(i)];
    // What went out on the wire: both legs' tensions at leg 0's and leg 1's offsets.
    const auto& bytes = s7.command_bytes();
    for (std::size_t r = 0; r < 6; ++r) {
      ASSERT_EQ(be::get_f32(&bytes[command_layout::kLeg0 + 4 * r]),
                float(b.leg[0].tension_n[int(r)]));
      ASSERT_EQ(be::get_f32(&bytes[command_layout::kLeg0 + command_layout::kLegStride + 4 * r]),
                float(b.leg[1].tension_n[int(r)]));
    }
  }
  ASSERT_EQ(k, ref.size()) << "only " << k << " of " << ref.size() << " periods in 60 s";
  EXPECT_EQ(lagged, 0u);
  EXPECT_EQ(differ, 0u) << "periods whose tensions differ from the in-process run";
  std::printf("%zu periods of both legs over TCP: %zu lagged, %zu differing leg-periods\n", k,
              lagged, differ);
}

}  // namespace
