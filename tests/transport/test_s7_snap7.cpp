// S7Client / S7Transport against a real Snap7 server (node-snap7) on loopback.
// Every test starts its own server on its own port. Prerequisite:
// `bash tests/transport/snap7_server/install.sh` (the tests FAIL without it).
#include "rlc/transport/s7/s7.hpp"

#include "alloc_counter.hpp"
#include "snap7_server_process.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <random>
#include <thread>
#include <vector>

namespace {

using namespace std::chrono_literals;
using rlc::TransportStatus;
using rlc::test::Snap7ServerProcess;

rlc::Deadline in(std::chrono::milliseconds ms) {
  return rlc::TransportClock::now() + ms;
}
double ms_since(rlc::TransportClock::time_point t0) {
  return std::chrono::duration<double, std::milli>(rlc::TransportClock::now() - t0).count();
}

rlc::S7ClientConfig local(std::uint16_t port) {
  rlc::S7ClientConfig c;
  c.port = port;
  return c;
}

std::vector<std::uint8_t> random_bytes(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<std::uint8_t> v(n);
  for (auto& b : v) b = static_cast<std::uint8_t>(rng());
  return v;
}

std::size_t ceil_div(std::size_t a, std::size_t b) {
  return (a + b - 1) / b;
}

TEST(S7Snap7, ConnectNegotiatesPdu) {
  Snap7ServerProcess server(17301, {{1, 100}});
  ASSERT_TRUE(server.start());
  // Snap7 answers the requested PDU clamped to [240, 4096] (s7_server.cpp,
  // PerformFunctionNegotiate); the client never uses more than it asked for.
  for (const std::uint16_t req : {480, 960, 240, 100}) {
    auto cfg = local(server.port());
    cfg.requested_pdu = req;
    rlc::S7Client client(cfg);
    EXPECT_EQ(client.called_tsap(), 0x0101);  // PG, rack 0, slot 1
    ASSERT_EQ(client.connect(in(3000ms)), TransportStatus::kOk) << req;
    EXPECT_TRUE(client.connected());
    EXPECT_EQ(client.pdu_length(), req) << req;
    EXPECT_EQ(client.max_read_chunk(), req - 18u);
    EXPECT_EQ(client.max_write_chunk(), req - 28u);
    std::uint8_t b[10];
    EXPECT_EQ(client.read_db(1, 0, b, in(1000ms)), TransportStatus::kOk);
    client.disconnect();
    EXPECT_FALSE(client.connected());
  }
}

TEST(S7Snap7, WriteThenReadBackRanges) {
  Snap7ServerProcess server(17302, {{7, 8192}});
  ASSERT_TRUE(server.start());
  rlc::S7Client client(local(server.port()));
  ASSERT_EQ(client.connect(in(3000ms)), TransportStatus::kOk);
  ASSERT_EQ(client.pdu_length(), 480);
  unsigned seed = 1;
  for (const std::size_t n : {1u, 2u, 461u, 462u, 463u, 4000u}) {
    for (const std::uint32_t start : {0u, 1u, 4096u - 1}) {
      const auto data = random_bytes(n, seed++);
      const auto jobs0 = client.stats().jobs;
      ASSERT_EQ(client.write_db(7, start, data, in(3000ms)), TransportStatus::kOk) << n;
      const auto jobs1 = client.stats().jobs;
      std::vector<std::uint8_t> back(n, 0);
      ASSERT_EQ(client.read_db(7, start, back, in(3000ms)), TransportStatus::kOk) << n;
      const auto jobs2 = client.stats().jobs;
      EXPECT_EQ(back, data) << "n=" << n << " start=" << start;
      // Writes carry at most 480 − 28 = 452 bytes, reads 480 − 18 = 462.
      EXPECT_EQ(jobs1 - jobs0, ceil_div(n, 452)) << n;
      EXPECT_EQ(jobs2 - jobs1, ceil_div(n, 462)) << n;
    }
  }
  // A write does not touch its neighbours.
  const std::vector<std::uint8_t> zeros(16, 0);
  ASSERT_EQ(client.write_db(7, 6000, zeros, in(1000ms)), TransportStatus::kOk);
  const std::uint8_t one = 0x5A;
  ASSERT_EQ(client.write_db(7, 6007, std::span<const std::uint8_t>(&one, 1), in(1000ms)),
            TransportStatus::kOk);
  std::vector<std::uint8_t> around(16, 0xFF);
  ASSERT_EQ(client.read_db(7, 6000, around, in(1000ms)), TransportStatus::kOk);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(around[i], i == 7 ? 0x5A : 0x00) << i;
}

TEST(S7Snap7, MissingDbAndPastEndGiveItemStatus) {
  Snap7ServerProcess server(17303, {{1, 100}});
  ASSERT_TRUE(server.start());
  rlc::S7Client client(local(server.port()));
  ASSERT_EQ(client.connect(in(3000ms)), TransportStatus::kOk);
  std::vector<std::uint8_t> b(20, 1);
  EXPECT_EQ(client.read_db(2, 0, b, in(1000ms)), TransportStatus::kNoSuchObject);
  EXPECT_EQ(client.last_reply_error().item_return_code, 0x0A);
  EXPECT_EQ(client.write_db(2, 0, b, in(1000ms)), TransportStatus::kNoSuchObject);
  EXPECT_EQ(client.read_db(1, 81, b, in(1000ms)), TransportStatus::kAddressError);  // 81+20 > 100
  EXPECT_EQ(client.last_reply_error().item_return_code, 0x05);
  EXPECT_EQ(client.write_db(1, 81, b, in(1000ms)), TransportStatus::kAddressError);
  EXPECT_EQ(client.read_db(1, 100, std::span<std::uint8_t>(b.data(), 1), in(1000ms)),
            TransportStatus::kAddressError);
  // Item errors keep the link; the last in-range bytes are fine.
  EXPECT_TRUE(client.connected());
  EXPECT_EQ(client.read_db(1, 80, b, in(1000ms)), TransportStatus::kOk);
  // A range split over two jobs whose second one runs past the end.
  rlc::S7Client small(local(server.port()));
  std::vector<std::uint8_t> big(600, 0);
  ASSERT_EQ(small.connect(in(3000ms)), TransportStatus::kOk);
  EXPECT_EQ(small.read_db(1, 0, big, in(1000ms)), TransportStatus::kAddressError);
}

TEST(S7Snap7, ServerKilledMidRunThenClientReconnects) {
  Snap7ServerProcess server(17304, {{1, 256}});
  ASSERT_TRUE(server.start());
  auto cfg = local(server.port());
  cfg.reconnect_interval = 50ms;
  rlc::S7Client client(cfg);
  ASSERT_EQ(client.connect(in(3000ms)), TransportStatus::kOk);
  const auto data = random_bytes(64, 99);
  ASSERT_EQ(client.write_db(1, 0, data, in(1000ms)), TransportStatus::kOk);
  std::vector<std::uint8_t> b(64);
  for (int i = 0; i < 20; ++i) ASSERT_EQ(client.read_db(1, 0, b, in(100ms)), TransportStatus::kOk);

  server.kill_hard();
  // Every call fails within its 50 ms deadline while the server is gone.
  for (int i = 0; i < 10; ++i) {
    const auto t0 = rlc::TransportClock::now();
    const auto s = client.read_db(1, 0, b, t0 + 50ms);
    const double took = ms_since(t0);
    EXPECT_TRUE(s == TransportStatus::kDisconnected || s == TransportStatus::kTimeout ||
                s == TransportStatus::kConnectionRefused)
        << rlc::to_string(s);
    EXPECT_LT(took, 50.0 + 25.0) << rlc::to_string(s);  // + scheduling slack
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_FALSE(client.connected());

  ASSERT_TRUE(server.start());  // same port, fresh (zeroed) DB
  TransportStatus s = TransportStatus::kDisconnected;
  const auto t0 = rlc::TransportClock::now();
  while (s != TransportStatus::kOk && ms_since(t0) < 5000) {
    s = client.read_db(1, 0, b, in(200ms));
    if (s != TransportStatus::kOk) std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(s, TransportStatus::kOk) << "no automatic reconnect within 5 s";
  EXPECT_EQ(b, std::vector<std::uint8_t>(64, 0));  // the new server's DB
  EXPECT_GE(client.stats().connects, 2u);
  EXPECT_EQ(client.write_db(1, 0, data, in(1000ms)), TransportStatus::kOk);
}

TEST(S7Snap7, ServerPausedGivesTimeoutWithinDeadline) {
  Snap7ServerProcess server(17305, {{1, 256}});
  ASSERT_TRUE(server.start());
  rlc::S7Client client(local(server.port()));
  ASSERT_EQ(client.connect(in(3000ms)), TransportStatus::kOk);
  const auto data = random_bytes(100, 5);
  ASSERT_EQ(client.write_db(1, 0, data, in(1000ms)), TransportStatus::kOk);
  server.pause();
  std::vector<std::uint8_t> b(100, 0);
  const auto t0 = rlc::TransportClock::now();
  EXPECT_EQ(client.read_db(1, 0, b, t0 + 30ms), TransportStatus::kTimeout);
  const double took = ms_since(t0);
  EXPECT_GE(took, 30.0);
  EXPECT_LT(took, 30.0 + 25.0);
  EXPECT_TRUE(client.connected());
  server.resume();
  // The late reply is discarded, the next read gets its own answer.
  ASSERT_EQ(client.read_db(1, 0, b, in(2000ms)), TransportStatus::kOk);
  EXPECT_EQ(b, data);
  EXPECT_EQ(client.stats().stale_replies, 1u);
}

TEST(S7Snap7, ExplicitReconnectWhenAutoReconnectIsOff) {
  Snap7ServerProcess server(17306, {{1, 64}});
  ASSERT_TRUE(server.start());
  auto cfg = local(server.port());
  cfg.auto_reconnect = false;
  rlc::S7Client client(cfg);
  ASSERT_EQ(client.connect(in(3000ms)), TransportStatus::kOk);
  std::uint8_t b[8];
  ASSERT_EQ(client.read_db(1, 0, b, in(1000ms)), TransportStatus::kOk);
  server.kill_hard();
  const auto s = client.read_db(1, 0, b, in(200ms));
  EXPECT_TRUE(s == TransportStatus::kDisconnected || s == TransportStatus::kTimeout)
      << rlc::to_string(s);
  ASSERT_TRUE(server.start());
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(client.read_db(1, 0, b, in(200ms)), TransportStatus::kDisconnected);  // stays down
  EXPECT_EQ(client.reconnect(in(3000ms)), TransportStatus::kOk);
  EXPECT_EQ(client.read_db(1, 0, b, in(1000ms)), TransportStatus::kOk);
  // Nothing listening at all: refused at once.
  server.kill_hard();
  const auto t0 = rlc::TransportClock::now();
  EXPECT_EQ(client.reconnect(in(1000ms)), TransportStatus::kConnectionRefused);
  EXPECT_LT(ms_since(t0), 200.0);
}

// Documented behaviour: Snap7's server does not filter TSAPs, so any rack/slot
// connects and works (a real CPU answers kConnectionRejected instead; see
// S7FakePeer.DisconnectRequestOnConnectIsRejected).
TEST(S7Snap7, WrongRackSlotIsAcceptedBySnap7) {
  Snap7ServerProcess server(17307, {{1, 64}});
  ASSERT_TRUE(server.start());
  for (const auto& [rack, slot] : {std::pair{3, 7}, std::pair{7, 31}, std::pair{0, 0}}) {
    auto cfg = local(server.port());
    cfg.rack = rack;
    cfg.slot = slot;
    cfg.connection_type = rlc::s7::ConnectionType::kOP;
    rlc::S7Client client(cfg);
    EXPECT_EQ(client.called_tsap(), (2 << 8) | (rack << 5) | slot);
    ASSERT_EQ(client.connect(in(3000ms)), TransportStatus::kOk) << rack << "/" << slot;
    const std::uint8_t w[3] = {1, 2, static_cast<std::uint8_t>(rack)};
    EXPECT_EQ(client.write_db(1, 10, w, in(1000ms)), TransportStatus::kOk);
    std::uint8_t r[3] = {};
    EXPECT_EQ(client.read_db(1, 10, r, in(1000ms)), TransportStatus::kOk);
    EXPECT_EQ(r[2], rack);
  }
}

TEST(S7Snap7, CommandAndFeedbackBlocksRoundTrip) {
  Snap7ServerProcess server(17308, {{100, int(rlc::command_layout::kSize)}, {101, 152}});
  ASSERT_TRUE(server.start());
  rlc::S7TransportConfig cfg;
  cfg.client = local(server.port());
  rlc::S7Transport transport(cfg);
  ASSERT_EQ(transport.connect(in(3000ms)), TransportStatus::kOk);

  rlc::CommandBlock cmd;
  cmd.mode = rlc::PlcMode::kTorque;
  cmd.sequence = 123456;
  cmd.leg_enable_mask = 0x1;
  cmd.fault_bits = rlc::controller_fault::kTrackingLimit;
  for (int i = 0; i < 6; ++i) cmd.tension_n[0][i] = 50.0 + 25.0 * i;
  cmd.tension_n[0][0] = 1.0;
  ASSERT_EQ(transport.write_command(cmd, in(1000ms)), TransportStatus::kOk);
  // What the PLC sees in DB100: decode it on the "PLC side".
  rlc::CommandBuffer raw;
  ASSERT_EQ(transport.client().read_db(100, 0, raw, in(1000ms)), TransportStatus::kOk);
  const std::uint8_t one[4] = {0x3F, 0x80, 0x00, 0x00};
  EXPECT_EQ(std::memcmp(&raw[16], one, 4), 0);
  rlc::BasicCommandBlock<float> plc_view;
  ASSERT_EQ(rlc::decode(raw, plc_view), rlc::CodecStatus::kOk);
  EXPECT_EQ(plc_view.mode, cmd.mode);
  EXPECT_EQ(plc_view.sequence, cmd.sequence);
  EXPECT_EQ(plc_view.fault_bits, cmd.fault_bits);
  for (int i = 0; i < 6; ++i)
    EXPECT_EQ(plc_view.tension_n[0][i], static_cast<float>(cmd.tension_n[0][i]));

  // The PLC answers in DB101.
  rlc::FeedbackBlock fb;
  fb.mode = rlc::PlcMode::kTorque;
  fb.sequence_echo = cmd.sequence;
  fb.cycle_counter = 42;
  fb.status_word = rlc::plc_status::kReady | rlc::plc_status::kTorqueActive;
  fb.leg_valid_mask = 1;
  fb.leg[0].joint_angle_rad << 0.25, 0.5;
  fb.leg[0].joint_velocity_rad_s << -1.0, 2.0;
  for (int i = 0; i < 6; ++i) {
    fb.leg[0].rope_length_m[i] = 0.75 + 0.125 * i;  // exact in binary32
    fb.leg[0].rope_force_n[i] = 100.0 + i;
  }
  rlc::FeedbackBuffer fraw;
  ASSERT_EQ(rlc::encode(fb, fraw), rlc::CodecStatus::kOk);
  ASSERT_EQ(transport.client().write_db(101, 0, fraw, in(1000ms)), TransportStatus::kOk);
  rlc::FeedbackBlock got;
  ASSERT_EQ(transport.read_feedback(got, in(1000ms)), TransportStatus::kOk);
  EXPECT_EQ(got.sequence_echo, cmd.sequence);
  EXPECT_EQ(got.cycle_counter, 42);
  EXPECT_EQ(got.status_word, fb.status_word);
  EXPECT_EQ(got.leg[0].joint_angle_rad, fb.leg[0].joint_angle_rad);
  EXPECT_EQ(got.leg[0].joint_velocity_rad_s, fb.leg[0].joint_velocity_rad_s);
  EXPECT_EQ(got.leg[0].rope_length_m, fb.leg[0].rope_length_m);
  EXPECT_EQ(got.leg[0].rope_force_n, fb.leg[0].rope_force_n);

  // A feedback DB the PLC has not initialised (all zero: layout version 0) is refused.
  const std::vector<std::uint8_t> zeros(152, 0);
  ASSERT_EQ(transport.client().write_db(101, 0, zeros, in(1000ms)), TransportStatus::kOk);
  rlc::FeedbackBlock untouched = got;
  EXPECT_EQ(transport.read_feedback(untouched, in(1000ms)), TransportStatus::kBadBlock);
  EXPECT_EQ(transport.last_codec_status(), rlc::CodecStatus::kBadLayoutVersion);
  EXPECT_EQ(untouched.cycle_counter, 42);
  // A command that does not encode is not sent.
  rlc::CommandBlock bad = cmd;
  bad.tension_n[1][2] = std::numeric_limits<double>::quiet_NaN();
  const auto jobs = transport.client().stats().jobs;
  EXPECT_EQ(transport.write_command(bad, in(1000ms)), TransportStatus::kBadBlock);
  EXPECT_EQ(transport.client().stats().jobs, jobs);
}

TEST(S7Snap7, BlockExchangeAndReconnectDoNotAllocate) {
  Snap7ServerProcess server(17309, {{100, int(rlc::command_layout::kSize)}, {101, 152}});
  ASSERT_TRUE(server.start());
  rlc::S7TransportConfig cfg;
  cfg.client = local(server.port());
  rlc::S7Transport transport(cfg);
  ASSERT_EQ(transport.connect(in(3000ms)), TransportStatus::kOk);
  rlc::FeedbackBuffer fraw;
  ASSERT_EQ(rlc::encode(rlc::FeedbackBlock{}, fraw), rlc::CodecStatus::kOk);
  ASSERT_EQ(transport.client().write_db(101, 0, fraw, in(1000ms)), TransportStatus::kOk);
  rlc::CommandBlock cmd;
  rlc::FeedbackBlock fb;
  int ok = 0;
  std::vector<double> rtt_ms;
  rtt_ms.reserve(200);
  rlc::test::AllocationCounter counter;
  for (int i = 0; i < 200; ++i) {
    const auto t0 = rlc::TransportClock::now();
    cmd.sequence = i;
    ok += transport.write_command(cmd, t0 + 100ms) == TransportStatus::kOk;
    ok += transport.read_feedback(fb, t0 + 100ms) == TransportStatus::kOk;
    rtt_ms.push_back(ms_since(t0));
  }
  ok += transport.client().reconnect(in(3000ms)) == TransportStatus::kOk;
  ok += transport.read_feedback(fb, in(1000ms)) == TransportStatus::kOk;
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(ok, 402);
  std::sort(rtt_ms.begin(), rtt_ms.end());
  RecordProperty("median_write_read_us", static_cast<int>(rtt_ms[100] * 1000));
  EXPECT_LT(rtt_ms[100], 10.0);  // loopback: far below a 1 kHz budget in practice
}

}  // namespace
