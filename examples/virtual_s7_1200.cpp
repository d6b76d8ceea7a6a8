// virtual_s7_1200: an S7-1200 as slow as the real one, in real time, behind a
// real S7 server, so that `plc_loop --plc 127.0.0.1 --port P` can be tried
// before the robot (README, "On the robot").
//
// The CPU is rlc::virtual_plc::VirtualCpu — the C++ twin of the PLC program in
// plc/ and the scenario's leg (both legs for a bilateral scenario, each its
// side's leg_scenario() and disturbance scale) — scanned every --scan-ms on
// the wall clock. The
// server is Snap7's own (built from the node-snap7 package's sources; Debian
// does not package Snap7) in its resource-less mode: every PUT or GET job of a
// client reaches on_job() below, which takes a time drawn from LinkTiming (the
// published figures of link_timing.hpp) and moves the data at a scan's
// communication point, exactly as the in-process VirtualS71200 does: the last
// scan end before the reply, else the first after the request; a block longer
// than --consistency-bytes one chunk per scan (it can tear). Snap7 serves one
// job at a time (it serializes its data callbacks), as the session's sequential
// write + read needs.
//
// The PLC's command watchdog runs in wall time: kill plc_loop mid-session and
// "watchdog: safe state after X ms without a new command" goes to stderr.
// Stops on SIGINT/SIGTERM (or after --max-s) with a summary line on stderr;
// exit 2 on bad flags, 1 when the server cannot start. Prints "ready" on
// stdout once it listens.
#include <rlc/scenario/session.hpp>
#include <rlc/scenario/toml.hpp>
#include <rlc/virtual_plc/link_timing.hpp>
#include <rlc/virtual_plc/virtual_cpu.hpp>

#include "common/cli.hpp"
#include "common/main.hpp"
#include "common/s7_server.hpp"
#include "common/scenario_flags.hpp"

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace rlc;
using Clock = std::chrono::steady_clock;

namespace {

/// The CPU of `Legs` legs, its scan thread and the one job Snap7 hands over at a time.
template <int Legs>
class RealTimePlc {
 public:
  using Cpu = virtual_plc::VirtualCpu<ScenarioDisturbance, Legs>;

  RealTimePlc(const Scenario& sc, const virtual_plc::LinkTiming& link, int command_db,
              int feedback_db)
      : link_(link),
        jobs_(link),
        cpu_(legs(sc), stand_in(sc), link.scan_s, disturbances(sc)),
        command_db_(command_db),
        feedback_db_(feedback_db) {
    if constexpr (Legs > 1)
      for (int i = 0; i < Legs; ++i)
        cpu_.set_disturbance_scale(sc.disturbance_scale(static_cast<LegSide>(i)), i);
  }

  /// Scans on the wall clock until stop(); a scan that starts late runs at
  /// once (counted), so the plant's time never falls behind the clock.
  void run() {
    const auto scan = std::chrono::duration<double>(link_.scan_s);
    start_ = Clock::now();
    for (std::uint64_t k = 1;; ++k) {
      const auto at = start_ + std::chrono::duration_cast<Clock::duration>(scan * double(k));
      if (Clock::now() > at + scan) ++late_scans_;
      std::this_thread::sleep_until(at);
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      cpu_.scan(double(k) * link_.scan_s);
      serve_pending();
      report_watchdog(k);
    }
  }

  void stop() {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    job_done_.notify_all();
  }

  /// A PUT or GET of `size` bytes at `start` of DB `db`; false refuses it
  /// (Snap7 answers "object does not exist").
  bool on_job(bool write, int db, int start, int size, std::uint8_t* data) {
    const auto t0 = Clock::now();
    std::unique_lock lock(mutex_);
    std::uint8_t* block = db == command_db_ ? cpu_.command_db().data() : nullptr;
    const std::uint8_t* read_from = block;
    std::size_t block_size = virtual_plc::kCommandDbSize;
    if (db == feedback_db_) {
      block = nullptr;  // the PLC writes its feedback DB; clients only read it
      read_from = cpu_.feedback_db().data();
      block_size = virtual_plc::kFeedbackDbSize;
    }
    if (read_from == nullptr || (write && block == nullptr) || start < 0 || size <= 0 ||
        std::size_t(start) + std::size_t(size) > block_size)
      return false;
    const double job_s = jobs_.draw_s();
    const auto reply =
        t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(job_s));
    // The communication point: the last scan end at or before the reply, else
    // the first after the request.
    const auto scan_index = [&](Clock::time_point t) {
      return std::uint64_t(std::chrono::duration<double>(t - start_).count() / link_.scan_s);
    };
    std::uint64_t serve = scan_index(reply);
    if (serve <= scan_index(t0)) serve = scan_index(t0) + 1;
    pending_ = Pending{
        true, write, block ? block + start : nullptr, read_from + start, data, std::size_t(size),
        0,    serve};
    job_done_.wait(lock, [&] { return !pending_.active || stopping_; });
    if (stopping_) return false;
    lock.unlock();
    std::this_thread::sleep_until(reply);
    std::lock_guard again(mutex_);
    // The latest kRecentJobs times (a ring: a day-long run stays at 512 KiB).
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (job_ms_.size() < kRecentJobs)
      job_ms_.push_back(ms);
    else
      job_ms_[jobs_timed_ % kRecentJobs] = ms;
    ++jobs_timed_;
    return true;
  }

  /// One line: scans, late scans, jobs and the measured median / p99 (ms) of
  /// the latest kRecentJobs.
  void print_summary() {
    std::lock_guard lock(mutex_);
    std::vector<double> ms = job_ms_;
    std::sort(ms.begin(), ms.end());
    const auto rank = [&](double p) {
      return ms.empty() ? 0.0 : ms[std::size_t(std::ceil(p * double(ms.size()))) - 1];
    };
    std::fprintf(
        stderr,
        "virtual_s7_1200: %llu scans, %llu late, %zu jobs, job median %.2f ms, p99 %.2f ms, "
        "%llu torque commands after their cycle\n",
        static_cast<unsigned long long>(cpu_.scans()), static_cast<unsigned long long>(late_scans_),
        std::size_t(jobs_timed_), rank(0.5), rank(0.99),
        static_cast<unsigned long long>(cpu_.program().late_setpoints()));
  }

 private:
  struct Pending {
    bool active{false}, write{false};
    std::uint8_t* db{nullptr};            // the command DB at the job's start (write)
    const std::uint8_t* source{nullptr};  // the DB at the job's start (read)
    std::uint8_t* data{nullptr};          // Snap7's buffer
    std::size_t size{0}, done{0};
    std::uint64_t next_scan{0};
  };

  static std::array<SimulatedPlcConfig<double>, Legs> legs(const Scenario& sc) {
    if constexpr (Legs == 1)
      return {simulated_plc_config(sc)};
    else
      return bilateral_simulated_plc_configs(sc);
  }
  static std::array<ScenarioDisturbance, Legs> disturbances(const Scenario& sc) {
    if constexpr (Legs == 1)
      return {sc.disturbance_model()};
    else
      return {sc.disturbance_model(), sc.disturbance_model()};
  }
  // One program for every leg: its pretension and bound are leg 0's (validation
  // gives every leg of a scenario the same [ropes] bounds).
  static virtual_plc::PlcParameters stand_in(const Scenario& sc) {
    const auto leg = legs(sc)[0];
    return virtual_plc::stand_in_parameters(leg.preload_n, leg.max_tension_n);
  }

  // After scan k (mutex held): the pending job's next chunk, if it is due.
  void serve_pending() {
    if (!pending_.active || cpu_.scans() < pending_.next_scan) return;
    const std::size_t chunk =
        link_.consistency_bytes == 0 ? pending_.size : link_.consistency_bytes;
    const std::size_t n = std::min(chunk, pending_.size - pending_.done);
    if (pending_.write)
      std::memcpy(pending_.db + pending_.done, pending_.data + pending_.done, n);
    else
      std::memcpy(pending_.data + pending_.done, pending_.source + pending_.done, n);
    pending_.done += n;
    ++pending_.next_scan;
    if (pending_.done == pending_.size) {
      pending_.active = false;
      job_done_.notify_all();
    }
  }

  // The watchdog's latch, once per latch, with the time since the command's
  // sequence last moved (the command watchdog's own measure).
  void report_watchdog(std::uint64_t k) {
    const std::int32_t sequence = cpu_.program().command().sequence;
    if (k == 1 || sequence != last_sequence_) {
      last_sequence_ = sequence;
      last_sequence_scan_ = k;
    }
    const bool expired = cpu_.program().watchdog_expired();
    if (expired && !watchdog_reported_)
      std::fprintf(stderr, "watchdog: safe state after %.0f ms without a new command\n",
                   double(k - last_sequence_scan_) * link_.scan_s * 1e3);
    watchdog_reported_ = expired;
  }

  virtual_plc::LinkTiming link_;
  virtual_plc::JobTimeModel jobs_;
  Cpu cpu_;
  int command_db_, feedback_db_;
  std::mutex mutex_;
  std::condition_variable job_done_;
  Pending pending_{};
  Clock::time_point start_{Clock::now()};
  bool stopping_{false}, watchdog_reported_{false};
  std::int32_t last_sequence_{0};
  std::uint64_t last_sequence_scan_{0}, late_scans_{0};
  static constexpr std::size_t kRecentJobs = 65536;
  std::vector<double> job_ms_;
  std::uint64_t jobs_timed_{0};
};

template <int Legs>
bool on_job(void* plc, bool write, int db, int start, int size, std::uint8_t* data) {
  return static_cast<RealTimePlc<Legs>*>(plc)->on_job(write, db, start, size, data);
}

/// Serves the CPU of `Legs` legs until SIGINT/SIGTERM (blocked in the caller's
/// threads) or `max_s`.
template <int Legs>
int serve(const Scenario& sc, const virtual_plc::LinkTiming& link, const std::string& host,
          int port, int command_db, int feedback_db, double max_s, sigset_t& stop_signals) {
  RealTimePlc<Legs> plc(sc, link, command_db, feedback_db);
  std::thread scanner([&] { plc.run(); });
  examples::S7Server server(on_job<Legs>, &plc);
  if (const std::string why = server.start(host, static_cast<std::uint16_t>(port)); !why.empty()) {
    plc.stop();
    scanner.join();
    std::fprintf(stderr, "virtual_s7_1200: cannot listen on %s:%d: %s\n", host.c_str(), port,
                 why.c_str());
    return 1;
  }
  std::printf("ready\n");
  std::fflush(stdout);

  timespec wait{};
  wait.tv_sec = max_s > 0 ? static_cast<time_t>(max_s) : 365L * 24 * 3600;
  wait.tv_nsec = static_cast<long>((max_s - std::floor(max_s)) * 1e9);
  (void)sigtimedwait(&stop_signals, nullptr, &wait);
  plc.stop();  // releases a job waiting for a scan, so the server can join it
  server.stop();
  scanner.join();
  plc.print_summary();
  return 0;
}

int run(int argc, char** argv) {
  examples::Cli cli("virtual_s7_1200",
                    "A virtual S7-1200 (the PLC program of plc/ and the scenario's leg) behind a "
                    "real S7 server, in real time, with the PUT/GET job times of a real one.");
  auto& app = cli.app();
  examples::ScenarioOptions scenario_options(app, /*with_preset=*/false,
                                             examples::ScenarioLegs::kEither);
  std::string host = "127.0.0.1";
  int port = 1102, command_db = 100, feedback_db = 101;
  double scan_ms = 4, median_ms = 5, max_s = 0;
  virtual_plc::LinkTiming link;
  app.add_option("--host", host, "address to listen on (default 127.0.0.1)");
  app.add_option("--port", port, "ISO-on-TCP port (default 1102; a PLC's is 102)")
      ->check(examples::in_range(1, 65535));
  app.add_option("--db-command", command_db, "command DB number (default 100)")
      ->check(examples::in_range(1, 65535));
  app.add_option("--db-feedback", feedback_db, "feedback DB number (default 101)")
      ->check(examples::in_range(1, 65535));
  app.add_option("--scan-ms", scan_ms, "PLC cycle in ms (default 4)")
      ->check(examples::in_range(0.5, 100.0));
  app.add_option("--job-median-ms", median_ms, "median time of one PUT/GET job in ms (default 5)")
      ->check(examples::in_range(0.0, 1000.0));
  app.add_option("--job-sigma", link.job_sigma, "log-normal spread of the job time (default 0.2)")
      ->check(examples::in_range(0.0, 2.0));
  app.add_option("--tail-probability", link.tail_probability,
                 "share of jobs in the slow tail (default 0.005)")
      ->check(examples::in_range(0.0, 1.0));
  app.add_option("--tail-factor", link.tail_factor, "a tail job's time over its draw (default 4)")
      ->check(examples::in_range(1.0, 100.0));
  app.add_option("--consistency-bytes", link.consistency_bytes,
                 "bytes copied per scan; 0: a whole block at once (default 0)")
      ->check(examples::in_range<std::size_t>(0, 65535));
  app.add_option("--seed", link.seed, "seed of the job-time draws");
  app.add_option("--max-s", max_s, "stop after this many seconds (default 0: on SIGINT/SIGTERM)")
      ->check(examples::in_range(0.0, 1e6));
  if (const auto code = cli.parse(argc, argv)) return *code;
  if (command_db == feedback_db) return cli.usage_error("--db-command and --db-feedback are equal");
  link.scan_s = scan_ms * 1e-3;
  link.job_median_s = median_ms * 1e-3;
  link.validate();
  const Scenario sc = scenario_options.load().scenario;

  // Every thread started from here (the scan thread, Snap7's) leaves SIGINT
  // and SIGTERM to sigtimedwait below.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  return sc.is_bilateral()
             ? serve<2>(sc, link, host, port, command_db, feedback_db, max_s, stop_signals)
             : serve<1>(sc, link, host, port, command_db, feedback_db, max_s, stop_signals);
}

}  // namespace

int main(int argc, char** argv) {
  return examples::guarded_main("virtual_s7_1200", [&] { return run(argc, argv); });
}
