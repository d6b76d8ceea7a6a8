// plc_probe (examples/plc_probe.cpp) as a user runs it, against the node-snap7
// test server on loopback (DB100:68 command, DB101:152 feedback): the three
// measurements and the recommended period in its JSON, the idle command it
// leaves in DB100, its refusal to touch a PLC in torque/hold or one another
// client is commanding, bad flags and a closed port. Every test starts its
// own server on a free port.
#include "../transport/snap7_server_process.hpp"
#include "child_process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <rlc/transport/s7/big_endian.hpp>
#include <rlc/transport/s7/s7_client.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using rlc::TransportStatus;
using rlc::test::Snap7ServerProcess;
namespace be = rlc::be;

struct ProbeRun {
  int code = -1;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Runs plc_probe with `args` (killed after 60 s); its exit code and output.
ProbeRun probe(std::vector<std::string> args) {
  char out_name[] = "/tmp/plc_probe_out.XXXXXX", err_name[] = "/tmp/plc_probe_err.XXXXXX";
  const int out = ::mkstemp(out_name), err = ::mkstemp(err_name);
  args.insert(args.begin(), RLC_PLC_PROBE_EXE);
  const pid_t pid = rlc::test::spawn_child(args, out, err, {out, err});
  ::close(out);
  ::close(err);
  ProbeRun r;
  int status = 0;
  const auto until = std::chrono::steady_clock::now() + 60s;
  while (pid > 0 && ::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > until) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(5ms);
  }
  if (pid > 0 && WIFEXITED(status)) r.code = WEXITSTATUS(status);
  r.out = slurp(out_name);
  r.err = slurp(err_name);
  ::unlink(out_name);
  ::unlink(err_name);
  return r;
}

std::vector<std::string> flags(std::uint16_t port, std::vector<std::string> more) {
  std::vector<std::string> a = {"--plc", "127.0.0.1", "--port", std::to_string(port)};
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

/// An S7 client of the test's own, for what the probe wrote or must see.
struct Peer {
  rlc::S7Client client;
  explicit Peer(std::uint16_t port) : client(config(port)) {
    EXPECT_EQ(client.connect(rlc::TransportClock::now() + 3s), TransportStatus::kOk);
  }
  static rlc::S7ClientConfig config(std::uint16_t port) {
    rlc::S7ClientConfig c;
    c.port = port;
    return c;
  }
  std::vector<std::uint8_t> read(int db, std::size_t n) {
    std::vector<std::uint8_t> b(n, 0xEE);
    EXPECT_EQ(client.read_db(std::uint16_t(db), 0, b, rlc::TransportClock::now() + 1s),
              TransportStatus::kOk);
    return b;
  }
  void write(int db, std::uint32_t offset, std::vector<std::uint8_t> bytes) {
    EXPECT_EQ(client.write_db(std::uint16_t(db), offset, bytes, rlc::TransportClock::now() + 1s),
              TransportStatus::kOk);
  }
};

const char* const kBusy =
    "plc_probe: the PLC is in torque/hold mode (a session may be running); stop it first";

TEST(PlcProbe, JsonHasThreeMeasurementsAndAConsistentPeriod) {
  Snap7ServerProcess server(rlc::test::free_loopback_port(), {{100, 68}, {101, 152}});
  ASSERT_TRUE(server.start());
  const ProbeRun r = probe(flags(server.port(), {"--exchanges", "50", "--json"}));
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["feedback_bytes"], 152);
  EXPECT_EQ(j["exchanges"], 50);
  for (const char* name : {"write", "read", "write_read"}) {
    const json& m = j["measurements"][name];
    EXPECT_EQ(m["count"], 50) << name;
    EXPECT_EQ(m["failed"], 0) << name;
    EXPECT_TRUE(m["failures"].empty()) << name;
    const double median = m["median_ms"], p99 = m["p99_ms"], max = m["max_ms"];
    EXPECT_GT(median, 0) << name;
    EXPECT_LE(median, p99) << name;
    EXPECT_LE(p99, max) << name;
  }
  // The rule: the smallest whole ms with p99(read) <= 0.45 dt and
  // p99(write + read) <= 0.9 dt.
  const double p99_read = j["measurements"]["read"]["p99_ms"];
  const double p99_pair = j["measurements"]["write_read"]["p99_ms"];
  const int dt = j["recommended_period_ms"];
  const auto fits = [&](int ms) { return p99_read <= 0.45 * ms && p99_pair <= 0.9 * ms; };
  ASSERT_GE(dt, 1);
  EXPECT_TRUE(fits(dt)) << dt;
  if (dt > 1) {
    EXPECT_FALSE(fits(dt - 1)) << dt;
  }
  EXPECT_EQ(r.err.empty(), dt <= 10) << r.err;  // the warning above max_dt_s (10 ms) only
  EXPECT_EQ(j["plc_cycle_ms"], 0.0);  // the test server has no PLC program: no cycle counter
}

TEST(PlcProbe, WritesOnlyTheIdleCommand) {
  Snap7ServerProcess server(rlc::test::free_loopback_port(), {{100, 68}, {101, 152}});
  ASSERT_TRUE(server.start());
  const ProbeRun r = probe(flags(server.port(), {"--exchanges", "10"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("RECOMMENDED CONTROL PERIOD: "), std::string::npos) << r.out;
  Peer peer(server.port());
  const auto b = peer.read(100, 68);
  EXPECT_EQ(be::get_i16(&b[0]), 3);           // layout_version
  EXPECT_EQ(be::get_i16(&b[2]), 0);           // mode: idle
  EXPECT_EQ(be::get_i32(&b[4]), 20);          // sequence: +1 per write, 10 + 10 writes
  EXPECT_EQ(be::get_u16(&b[8]), 0);           // leg_enable_mask
  EXPECT_EQ(be::get_u16(&b[10]), 100);        // watchdog_ms
  EXPECT_EQ(be::get_u32(&b[12]), 0u);         // fault_bits
  for (std::size_t i = 16; i < 64; i += 4) {  // tensions
    EXPECT_EQ(be::get_f32(&b[i]), 0.0f) << i;
    EXPECT_EQ(be::get_u32(&b[i]), 0u) << i;  // +0.0, not -0.0
  }
  EXPECT_EQ(be::get_i32(&b[64]), 0);  // apply_at_cycle (idle acts at once anyway)
}

TEST(PlcProbe, FallsBackTo148BytesAndSaysSo) {
  Snap7ServerProcess server(rlc::test::free_loopback_port(), {{100, 68}, {101, 148}});
  ASSERT_TRUE(server.start());
  const ProbeRun r = probe(flags(server.port(), {"--exchanges", "10", "--json"}));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["feedback_bytes"], 148);
  EXPECT_NE(r.err.find("DB101 is shorter than 152 bytes"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("address_error"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("148 bytes"), std::string::npos) << r.err;
}

TEST(PlcProbe, RefusesAPlcInTorqueOrHoldAndWritesNothing) {
  Snap7ServerProcess server(rlc::test::free_loopback_port(), {{100, 68}, {101, 152}});
  ASSERT_TRUE(server.start());
  Peer peer(server.port());
  struct Case {
    const char* what;
    std::uint32_t offset;
    std::vector<std::uint8_t> bytes;
  };
  for (const Case& c : {Case{"mode 1 (torque)", 2, {0, 1}}, Case{"mode 2 (hold)", 2, {0, 2}},
                        Case{"status_word bit 2 (torque active)", 12, {0, 4}},
                        Case{"status_word bit 8 (hold active)", 12, {1, 0}}}) {
    peer.write(101, 0, std::vector<std::uint8_t>(152, 0));
    peer.write(101, c.offset, c.bytes);
    const ProbeRun r = probe(flags(server.port(), {"--exchanges", "10"}));
    EXPECT_EQ(r.code, 1) << c.what;
    EXPECT_EQ(r.err, std::string(kBusy) + "\n") << c.what;
    EXPECT_EQ(peer.read(100, 68), std::vector<std::uint8_t>(68, 0)) << c.what;
  }
}

TEST(PlcProbe, RefusesWhileAnotherClientCommandsThePlc) {
  Snap7ServerProcess server(rlc::test::free_loopback_port(), {{100, 68}, {101, 152}});
  ASSERT_TRUE(server.start());
  // A stand-in session: the PLC's sequence echo moves every 2 ms, idle mode.
  std::atomic<bool> stop{false};
  std::thread session([&] {
    Peer peer(server.port());
    for (std::int32_t seq = 1; !stop; ++seq) {
      std::vector<std::uint8_t> echo(4);
      be::put_i32(echo.data(), seq);
      peer.write(101, 4, echo);
      std::this_thread::sleep_for(2ms);
    }
  });
  const ProbeRun r = probe(flags(server.port(), {"--exchanges", "10"}));
  stop = true;
  session.join();
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("sequence echo is moving"), std::string::npos) << r.err;
  EXPECT_EQ(Peer(server.port()).read(100, 68), std::vector<std::uint8_t>(68, 0));
}

TEST(PlcProbe, BadFlagsExit2WithOneLine) {
  const std::vector<std::vector<std::string>> cases = {
      {"--plc", "127.0.0.1", "--exchanges", "5"},
      {"--plc", "127.0.0.1", "--exchanges", "1000001"},
      {"--plc", "127.0.0.1", "--exchanges", "50x"},
      {"--exchanges", "50"},  // no --plc
      {"--plc", "127.0.0.1", "--port", "0"},
      {"--plc", "127.0.0.1", "--rack", "8"},
      {"--plc", "127.0.0.1", "--db-command", "7", "--db-feedback", "7"},
      {"--plc", "127.0.0.1", "--bogus"},
  };
  for (const auto& args : cases) {
    const ProbeRun r = probe(args);
    std::string line;
    for (const auto& a : args) line += a + " ";
    EXPECT_EQ(r.code, 2) << line;
    EXPECT_EQ(r.err.rfind("plc_probe: ", 0), 0u) << line << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << line << r.err;
  }
  const ProbeRun help = probe({"--help"});
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--exchanges"), std::string::npos);
}

TEST(PlcProbe, ClosedPortExit1NamingTheConnect) {
  const ProbeRun r = probe(flags(rlc::test::free_loopback_port(), {"--exchanges", "10"}));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("connect"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("connection_refused"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

}  // namespace
