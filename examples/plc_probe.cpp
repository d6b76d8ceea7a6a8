// How fast is the link to the PLC? plc_probe connects to the S7 PLC and times
// `--exchanges` calls each of (a) writing the command block (68 bytes, DB100),
// (b) reading the feedback block (DB101: 152 bytes, layout versions 2 and 3;
// 148 bytes, version 1, when the DB is that short) and (c) a write followed by a
// read, one control period's I/O as the session does it, one after the other.
// It prints the median, p99 and max of each, the failed calls by status, and
// the RECOMMENDED CONTROL PERIOD: the session must finish the read within
// 0.45 dt and write + read within 0.9 dt (SessionConfig::io_periods = 0.9), so
// dt = the smallest whole millisecond with p99(read) <= 0.45 dt and
// p99(write + read) <= 0.9 dt. It also measures the PLC's cycle (the feedback's
// cycle_counter over the reads) and prints the prediction horizon the README
// gives for a slow link: the write's median when it is at least one PLC cycle,
// else two cycles (loop.prediction_horizon_s, with loop.plc_cycle_s = the
// cycle; ARCHITECTURE.md, "The prediction horizon near rest").
//
// SAFETY: the only command written is idle (layout_version 3 by the codec,
// mode 0, no leg enabled, fault_bits 0, every tension 0.0, watchdog_ms 100,
// apply_at_cycle 0, the sequence +1 per write). Nothing is written while the PLC reports torque or
// hold (mode 1 or 2, or status_word bit 2 or 8) or while another client's commands move its
// sequence echo; a feedback read during the probe that shows torque or hold
// stops it at once.
//
// Statistics are over the successful calls. Percentiles by the nearest-rank
// method: the p-th percentile of n sorted samples is the one at rank
// ceil(p n / 100) (1-based), always a measured value; the median is p50.
//
// Exit code 0: measured. 1: connect failed, the PLC is busy, a first feedback
// read failed, or more than 1 % of a measurement's calls failed. 2: bad flags.
#include <rlc/control/presets.hpp>
#include <rlc/transport/s7/big_endian.hpp>
#include <rlc/transport/s7/data_block_codec.hpp>
#include <rlc/transport/s7/s7_client.hpp>

#include "common/cli.hpp"
#include "common/main.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

using namespace rlc;
using namespace std::chrono_literals;
using nlohmann::json;

namespace {

constexpr std::size_t kCommandBytes = command_layout::kSize, kFeedbackV2 = 152, kFeedbackV1 = 148;
constexpr double kIoPeriods = 0.9;  // SessionConfig::io_periods: write by 0.9 dt, read by half
// The default gains' longest period (presets::tuned_default), in ms.
const int kMaxDtMs = int(std::lround(presets::tuned_default<double>().max_dt_s * 1e3));
constexpr auto kCallTimeout = 1000ms;

/// The safe command: idle, no leg, no tension; only the heartbeat moves.
CommandBuffer idle_command(std::int32_t sequence) {
  CommandBlock idle;  // mode idle, no leg, tensions 0, watchdog_ms 100
  idle.sequence = sequence;
  CommandBuffer b{};
  (void)encode(idle, b);  // a valid block: cannot fail
  return b;
}

/// Feedback of a PLC that drives or holds the ropes (a session may be running).
bool torque_or_hold(const std::uint8_t* fb) {
  const std::int16_t mode = be::get_i16(fb + 2);
  const unsigned status = be::get_u16(fb + 12);  // bit 2 torque active, bit 8 hold active (v2)
  return (status & ((1u << 2) | (1u << 8))) != 0 || mode == 1 || mode == 2;
}

struct Series {
  explicit Series(const char* n) : name(n) {}
  const char* name;
  std::vector<double> ms;  // successful calls, sorted by measure()
  std::uint64_t calls = 0, failed = 0;
  std::array<std::uint64_t, 256> by_status{};

  double percentile(std::size_t p) const {  // nearest rank
    return ms[std::max<std::size_t>(1, (p * ms.size() + 99) / 100) - 1];
  }
  json failures() const {  // {"timeout": 2, ...}
    json f = json::object();
    for (std::size_t i = 0; i < by_status.size(); ++i)
      if (by_status[i] > 0) f[std::string(to_string(TransportStatus(i)))] = by_status[i];
    return f;
  }
  std::string failures_text() const {
    std::string t;
    const json f = failures();
    for (const auto& [status, count] : f.items())
      t += (t.empty() ? "" : ", ") + status + " " + count.dump();
    return t;
  }
};

/// Times `n` calls; false as soon as more than 1 % of them failed.
template <typename Call>
bool measure(Series& s, int n, const bool& stop, Call&& call) {
  s.ms.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n && !stop; ++i) {
    const auto t0 = TransportClock::now();
    const TransportStatus st = call();
    const std::chrono::duration<double, std::milli> took = TransportClock::now() - t0;
    ++s.calls;
    if (st == TransportStatus::kOk) {
      s.ms.push_back(took.count());
    } else {
      ++s.failed;
      ++s.by_status[static_cast<std::size_t>(st)];
      if (s.failed > static_cast<std::uint64_t>(n / 100)) return false;
    }
  }
  std::sort(s.ms.begin(), s.ms.end());
  return true;
}

int refuse_busy() {
  std::fprintf(stderr,
               "plc_probe: the PLC is in torque/hold mode (a session may be running); stop it "
               "first\n");
  return 1;
}

int run(int argc, char** argv) {
  examples::Cli cli("plc_probe",
                    "times the S7 exchanges with the PLC and recommends the control period "
                    "(writes only the idle command)");
  auto& app = cli.app();
  std::string host;
  int port = 102, rack = 0, slot = 1, db_command = 100, db_feedback = 101, n = 1000;
  bool as_json = false;
  app.add_option("--plc", host, "HOST: the S7 PLC (required)")->required();
  app.add_option("--port", port, "ISO-on-TCP port (default 102)")
      ->check(examples::in_range(1, 65535));
  app.add_option("--rack", rack, "PLC rack (default 0)")->check(examples::in_range(0, 7));
  app.add_option("--slot", slot, "PLC slot (default 1)")->check(examples::in_range(0, 31));
  app.add_option("--db-command", db_command, "command DB (default 100)")
      ->check(examples::in_range(1, 65535));
  app.add_option("--db-feedback", db_feedback, "feedback DB (default 101)")
      ->check(examples::in_range(1, 65535));
  app.add_option("--exchanges", n, "calls per measurement (default 1000)")
      ->check(examples::in_range(10, 1000000));
  app.add_flag("--json", as_json, "print one JSON object instead of the text report");
  if (const auto code = cli.parse(argc, argv)) return *code;
  if (db_command == db_feedback)
    throw examples::UsageError{"--db-command and --db-feedback must differ"};

  S7ClientConfig cfg;
  cfg.host = host;
  cfg.port = static_cast<std::uint16_t>(port);
  cfg.rack = rack;
  cfg.slot = slot;
  S7Client plc(cfg);
  const auto dbc = static_cast<std::uint16_t>(db_command);
  const auto dbf = static_cast<std::uint16_t>(db_feedback);
  const auto deadline = [] { return TransportClock::now() + kCallTimeout; };
  if (const auto st = plc.connect(TransportClock::now() + 3s); st != TransportStatus::kOk) {
    std::fprintf(stderr, "plc_probe: connect to %s:%d (rack %d, slot %d) failed: %s\n",
                 host.c_str(), port, rack, slot, std::string(to_string(st)).c_str());
    return 1;
  }

  // Look before writing: the feedback size, and that nobody drives the leg.
  std::array<std::uint8_t, kFeedbackV2> fb{};
  std::size_t fb_bytes = kFeedbackV2;
  const auto read_fb = [&] { return plc.read_db(dbf, 0, {fb.data(), fb_bytes}, deadline()); };
  TransportStatus st = read_fb();
  if (st == TransportStatus::kAddressError) {
    std::fprintf(stderr,
                 "plc_probe: DB%d is shorter than %zu bytes (feedback layout version 2): the "
                 "read failed with address_error; measuring with %zu bytes (version 1)\n",
                 db_feedback, kFeedbackV2, kFeedbackV1);
    fb_bytes = kFeedbackV1;
    st = read_fb();
  }
  if (st != TransportStatus::kOk) {
    std::fprintf(stderr, "plc_probe: reading the feedback block DB%d (%zu bytes) failed: %s\n",
                 db_feedback, fb_bytes, std::string(to_string(st)).c_str());
    return 1;
  }
  if (torque_or_hold(fb.data())) return refuse_busy();
  const std::int32_t echo = be::get_i32(fb.data() + 4);
  std::this_thread::sleep_for(50ms);
  if (read_fb() == TransportStatus::kOk && be::get_i32(fb.data() + 4) != echo) {
    std::fprintf(stderr,
                 "plc_probe: the PLC's sequence echo is moving: another client writes DB%d "
                 "(a session may be running); stop it first\n",
                 db_command);
    return 1;
  }
  if (torque_or_hold(fb.data())) return refuse_busy();
  const int layout = be::get_i16(fb.data());

  CommandBuffer cmd{};
  std::int32_t sequence = 0;
  bool busy = false;
  const auto write = [&] {
    cmd = idle_command(++sequence);
    return plc.write_db(dbc, 0, cmd, deadline());
  };
  // The PLC's cycle: its cycle_counter between the first and the last read.
  std::optional<std::pair<TransportClock::time_point, std::int32_t>> first_count, last_count;
  const auto read = [&] {
    const TransportStatus s = read_fb();
    if (s == TransportStatus::kOk && torque_or_hold(fb.data())) busy = true;
    if (s == TransportStatus::kOk) {
      last_count = {TransportClock::now(), be::get_i32(fb.data() + 8)};
      if (!first_count) first_count = last_count;
    }
    return s;
  };
  std::array<Series, 3> m{Series{"write"}, Series{"read"}, Series{"write_read"}};
  const bool ok =
      measure(m[0], n, busy, write) && measure(m[1], n, busy, read) && measure(m[2], n, busy, [&] {
        const TransportStatus s = write();
        return s == TransportStatus::kOk ? read() : s;
      });
  if (busy) return refuse_busy();
  if (!ok) {
    const Series& bad = *std::find_if(m.begin(), m.end(), [&](const Series& s) {
      return s.failed > static_cast<std::uint64_t>(n / 100);
    });
    std::fprintf(stderr,
                 "plc_probe: too many failures: %s: %llu of %llu calls failed (%s), more than "
                 "1 %%: no control period recommended\n",
                 bad.name, static_cast<unsigned long long>(bad.failed),
                 static_cast<unsigned long long>(bad.calls), bad.failures_text().c_str());
    return 1;
  }

  const double p99_read = m[1].percentile(99), p99_pair = m[2].percentile(99);
  int dt = 1;
  while (!(p99_read <= kIoPeriods / 2 * dt && p99_pair <= kIoPeriods * dt)) ++dt;
  // Cycles counted over the whole probe (wrap-safe); 0 when the counter stood still.
  const auto counted = static_cast<std::uint32_t>(last_count->second) -
                       static_cast<std::uint32_t>(first_count->second);
  const double span_ms =
      std::chrono::duration<double, std::milli>(last_count->first - first_count->first).count();
  const double cycle_ms = counted > 0 ? span_ms / double(counted) : 0.0;
  // An over-predicted delay makes the leg oscillate near rest; a slightly
  // short one only costs tracking (ARCHITECTURE.md), so the lower estimate.
  const double write_median_ms = m[0].percentile(50);
  const double horizon_ms = write_median_ms >= cycle_ms ? write_median_ms : 2 * cycle_ms;
  if (as_json) {
    json out = {{"plc",
                 {{"host", host},
                  {"port", port},
                  {"rack", rack},
                  {"slot", slot},
                  {"pdu_length", plc.pdu_length()}}},
                {"command_db", db_command},
                {"command_bytes", kCommandBytes},
                {"feedback_db", db_feedback},
                {"feedback_bytes", fb_bytes},
                {"feedback_layout_version", layout},
                {"exchanges", n},
                {"percentiles", "nearest_rank"},
                {"measurements", json::object()},
                {"recommended_period_ms", dt},
                {"plc_cycle_ms", cycle_ms},
                {"recommended_prediction_horizon_ms", horizon_ms},
                {"max_dt_ms", kMaxDtMs},
                {"exceeds_max_dt", dt > kMaxDtMs}};
    for (const auto& s : m)
      out["measurements"][s.name] = {{"count", s.calls},           {"failed", s.failed},
                                     {"failures", s.failures()},   {"median_ms", s.percentile(50)},
                                     {"p99_ms", s.percentile(99)}, {"max_ms", s.percentile(100)}};
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf(
        "plc_probe: %s:%d rack %d slot %d, PDU %u; command DB%d %zu bytes, feedback DB%d "
        "%zu bytes (layout_version reads %d); %d calls each\n\n",
        host.c_str(), port, rack, slot, unsigned(plc.pdu_length()), db_command, kCommandBytes,
        db_feedback, fb_bytes, layout, n);
    std::printf("%-12s %10s %10s %10s  failed\n", "[ms]", "median", "p99", "max");
    for (const auto& s : m)
      std::printf("%-12s %10.3f %10.3f %10.3f  %llu%s%s%s\n", s.name, s.percentile(50),
                  s.percentile(99), s.percentile(100), static_cast<unsigned long long>(s.failed),
                  s.failed ? " (" : "", s.failures_text().c_str(), s.failed ? ")" : "");
    std::printf(
        "\nRECOMMENDED CONTROL PERIOD: %d ms, the smallest whole ms with p99(read) %.3f ms "
        "<= 0.45 dt = %.3f ms and p99(write+read) %.3f ms <= 0.9 dt = %.3f ms (the "
        "session reads by 0.45 dt and writes by 0.9 dt, SessionConfig::io_periods = "
        "0.9)\n",
        dt, p99_read, kIoPeriods / 2 * dt, p99_pair, kIoPeriods * dt);
    if (cycle_ms > 0)
      std::printf(
          "PLC CYCLE: %.3f ms (cycle_counter +%u in %.0f ms). Above a 5 ms period predict the "
          "state over the link: loop.prediction_horizon_s = %.4f (the write median, or two "
          "cycles when a job fits in one), loop.plc_cycle_s = %.4f\n",
          cycle_ms, unsigned(counted), span_ms, horizon_ms * 1e-3, cycle_ms * 1e-3);
    else
      std::printf("PLC CYCLE: unknown (cycle_counter did not move: is the PLC program running?)\n");
  }
  if (dt > kMaxDtMs)
    std::fprintf(stderr,
                 "plc_probe: warning: the recommended period %d ms exceeds the controller's "
                 "max_dt_s (%d ms): this link is too slow for the session\n",
                 dt, kMaxDtMs);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::guarded_main("plc_probe", [&] { return run(argc, argv); });
}
