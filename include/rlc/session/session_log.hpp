// Session log: one record per control period, pushed by the real-time thread
// into an SpscRing and written by a writer thread to a CSV file.
//
// The real-time side (push) never blocks, allocates or does I/O: a full ring
// drops the record and counts it (dropped()). The writer thread drains the
// ring every millisecond (whole lines per write, so a killed process leaves a
// file whose every line parses); a syncer thread fsyncs at least every
// kSyncInterval, and at once after request_flush() (real time, e.g. at a
// fault) has been drained. The file is written as
// PATH.partial and renamed to PATH by close() only when every write, the
// fsync and the close succeeded, so a file under the final name is always
// complete; a failed log keeps the .partial name and close() says why.
//
// Columns (SI units, joint order hip, knee; ropes 0..5 of the leg):
//   period, time_s, phase, state, <leg>, read_status, write_status, fault_reason
// where <leg> is theta_{hip,knee}_rad, dtheta_{hip,knee}_rad_s,
//   theta_d_{hip,knee}_rad, e_f_{hip,knee}_rad, tau_{hip,knee}_nm,
//   tension_{0..5}_n, safe_output, loop_status, control_status, tension_status
// once for a one-leg session, and for two legs once per leg with its side as
// prefix (left_theta_hip_rad, …, right_tension_status). `phase` is the gait
// clock's (the left leg's; the right leg walks at phase + its offset), and
// fault_reason the session's latched fault (the leg that latched it first).
// Statuses are written by name (to_string of their enums); a gap in `period`
// is where records were dropped.
#pragma once

#include "rlc/cable/tension_result.hpp"
#include "rlc/control/types.hpp"
#include "rlc/core/robot.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/loop/loop_report.hpp"
#include "rlc/safety/fault.hpp"
#include "rlc/session/session_state.hpp"
#include "rlc/session/spsc_ring.hpp"
#include "rlc/transport/status.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

namespace rlc {

/// One leg in one period, as logged.
struct SessionLogLeg {
  std::array<double, kJointsPerLeg> position_rad{};
  std::array<double, kJointsPerLeg> velocity_rad_s{};
  std::array<double, kJointsPerLeg> desired_position_rad{};
  std::array<double, kJointsPerLeg> e_f_rad{};
  std::array<double, kJointsPerLeg> torque_nm{};
  std::array<double, kRopesPerLeg> tension_n{};
  std::uint8_t safe_output{0};
  std::uint8_t loop_status{0};
  std::uint8_t control_status{0};
  std::uint8_t tension_status{0};

  /// The leg's columns of one period's report.
  template <typename Scalar>
  static SessionLogLeg of(const LoopReport<Scalar>& r) noexcept {
    SessionLogLeg l;
    for (std::size_t j = 0; j < std::size_t(kJointsPerLeg); ++j) {
      const auto i = Eigen::Index(j);
      l.position_rad[j] = double(r.position_rad[i]);
      l.velocity_rad_s[j] = double(r.velocity_rad_s[i]);
      l.desired_position_rad[j] = double(r.desired_position_rad[i]);
      l.e_f_rad[j] = double(r.e_f_rad[i]);
      l.torque_nm[j] = double(r.torque_nm[i]);
    }
    for (std::size_t i = 0; i < std::size_t(kRopesPerLeg); ++i)
      l.tension_n[i] = double(r.tension_n[Eigen::Index(i)]);
    l.safe_output = r.safe_output;
    l.loop_status = static_cast<std::uint8_t>(r.status);
    l.control_status = static_cast<std::uint8_t>(r.control_status);
    l.tension_status = static_cast<std::uint8_t>(r.tension_status);
    return l;
  }
};

/// One period of the session, as logged (double whatever the controller's
/// Scalar); legs beyond the log's leg count are not written.
struct SessionLogRecord {
  std::uint64_t period{0};
  double time_s{0};
  double phase{0};
  std::uint8_t state{0};
  std::array<SessionLogLeg, kMaxLegs> leg{};
  std::uint8_t read_status{0};
  std::uint8_t write_status{0};
  std::uint8_t fault_reason{0};
};

/// Thrown by SessionLog's constructor and close() (configuration side).
class SessionLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SessionLog {
 public:
  /// Opens PATH.partial (SessionLogError naming the path and the OS reason),
  /// writes the header and starts the writer thread. `capacity`: records the
  /// ring holds (power of two; 2^14 ≈ 16 s at 1 kHz). `legs`: 1 or 2 (ConfigError).
  SessionLog(std::string path, std::size_t capacity = std::size_t(1) << 14, int legs = 1)
      : path_(std::move(path)),
        partial_(path_ + ".partial"),
        ring_(capacity, "session.log_capacity"),
        legs_(legs) {
    if (legs < 1 || legs > kMaxLegs)
      detail::throw_config_error("session.log_legs", legs, "must be 1 or 2");
    fd_ = ::open(partial_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) fail("cannot create", errno);
    write_text(header(legs).c_str());
    if (error_ != 0) {
      ::close(fd_);
      fd_ = -1;
      fail("cannot write", error_);
    }
    writer_ = std::thread([this] { drain_loop(); });
    syncer_ = std::thread([this] { sync_loop(); });
  }
  SessionLog(const SessionLog&) = delete;
  SessionLog& operator=(const SessionLog&) = delete;
  ~SessionLog() {
    if (writer_.joinable() || syncer_.joinable()) {
      try {
        close();
      } catch (...) {  // a destructor cannot report; close() explicitly to know
      }
    }
  }

  /// Real-time side: queue one record; false (counted in dropped()) when full.
  bool push(const SessionLogRecord& r) noexcept {
    if (ring_.try_push(r)) return true;
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  /// Real-time side: ask the writer to flush and fsync after its next drain.
  void request_flush() noexcept { flush_requested_.store(true, std::memory_order_release); }

  /// Stops the writer after it wrote every queued record, fsyncs, closes and
  /// renames PATH.partial → PATH. Throws SessionLogError on any failure (the
  /// .partial file stays). Idempotent.
  void close() {
    if (writer_.joinable()) {
      stop_.store(true, std::memory_order_release);
      writer_.join();
    }
    if (syncer_.joinable()) {
      sync_stop_.store(true, std::memory_order_release);
      syncer_.join();
      if (error_ == 0) error_ = sync_error_.load(std::memory_order_acquire);
    }
    if (fd_ >= 0) {
      if (error_ == 0 && ::fsync(fd_) != 0) error_ = errno;
      if (::close(fd_) != 0 && error_ == 0) error_ = errno;
      fd_ = -1;
      if (error_ == 0 && std::rename(partial_.c_str(), path_.c_str()) != 0) error_ = errno;
      closed_ok_ = error_ == 0;
    }
    if (!closed_ok_) fail("cannot write", error_);
  }

  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t written() const noexcept { return written_.load(std::memory_order_relaxed); }
  /// errno of the first failed write (0: none so far).
  int error() const noexcept { return error_atomic_.load(std::memory_order_relaxed); }
  /// Flushes completed (request_flush answered).
  std::uint64_t flushes() const noexcept { return flushes_.load(std::memory_order_acquire); }
  /// Periodic fsyncs done (at most kSyncInterval apart while the log is open).
  std::uint64_t syncs() const noexcept { return syncs_.load(std::memory_order_acquire); }
  static constexpr std::chrono::milliseconds kSyncInterval{500};
  const std::string& path() const noexcept { return path_; }
  std::size_t capacity() const noexcept { return ring_.capacity(); }
  /// Records queued, not yet taken by the writer (a stepper in simulated
  /// time waits on it so that it never outruns the disk: log_backlog()).
  std::size_t queued() const noexcept { return ring_.size(); }
  int legs() const noexcept { return legs_; }

  /// The header line (with its newline) of a log of `legs` legs.
  static std::string header(int legs) {
    static constexpr const char* kLegColumns[] = {
        "theta_hip_rad",   "theta_knee_rad",   "dtheta_hip_rad_s", "dtheta_knee_rad_s",
        "theta_d_hip_rad", "theta_d_knee_rad", "e_f_hip_rad",      "e_f_knee_rad",
        "tau_hip_nm",      "tau_knee_nm",      "tension_0_n",      "tension_1_n",
        "tension_2_n",     "tension_3_n",      "tension_4_n",      "tension_5_n",
        "safe_output",     "loop_status",      "control_status",   "tension_status"};
    std::string h = "period,time_s,phase,state";
    for (int i = 0; i < legs; ++i) {
      const std::string prefix =
          legs == 1 ? "" : std::string(to_string(static_cast<LegSide>(i))) + "_";
      for (const char* c : kLegColumns) h.append(",").append(prefix).append(c);
    }
    return h + ",read_status,write_status,fault_reason\n";
  }

 private:
  [[noreturn]] void fail(const char* what, int err) const {
    throw SessionLogError("rlc: session log: " + std::string(what) + " '" + partial_ +
                          "': " + std::strerror(err));
  }

  void write_text(const char* p, std::size_t n) {
    while (n > 0 && error_ == 0) {
      const ssize_t w = ::write(fd_, p, n);
      if (w < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        error_atomic_.store(error_, std::memory_order_relaxed);
        return;
      }
      p += w;
      n -= static_cast<std::size_t>(w);
    }
  }
  void write_text(const char* s) { write_text(s, std::strlen(s)); }

  // Writer thread: batches records into a text buffer, one write per batch.
  // It never waits for the disk: the fsyncs are the syncer thread's.
  void drain_loop() {
    std::string text;
    text.reserve(1 << 16);
    SessionLogRecord r;
    for (;;) {
      const bool stopping = stop_.load(std::memory_order_acquire);
      const bool flush = flush_requested_.exchange(false, std::memory_order_acq_rel);
      std::uint64_t n = 0;
      while (ring_.try_pop(r)) {
        append(text, r);
        ++n;
        if (text.size() > (1 << 16) - 512) {
          write_text(text.data(), text.size());
          text.clear();
        }
      }
      write_text(text.data(), text.size());
      text.clear();
      written_.fetch_add(n, std::memory_order_relaxed);
      if (flush) sync_now_.store(true, std::memory_order_release);  // what was drained so far
      if (stopping) return;  // the ring was drained after stop_ was seen
      if (n == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  // Syncer thread: fsync at once when asked (a fault) and at least every
  // kSyncInterval, so a slow disk never holds up the writer (rows not yet
  // written are what a killed process loses).
  void sync_loop() {
    auto last = std::chrono::steady_clock::now();
    while (!sync_stop_.load(std::memory_order_acquire)) {
      const bool flush = sync_now_.exchange(false, std::memory_order_acq_rel);
      const auto now = std::chrono::steady_clock::now();
      if (flush || now - last >= kSyncInterval) {
        if (::fsync(fd_) != 0) {
          int none = 0;
          (void)sync_error_.compare_exchange_strong(none, errno);
        }
        last = now;
        (flush ? flushes_ : syncs_).fetch_add(1, std::memory_order_release);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }

  static std::string_view state_name(const SessionLogRecord& r) noexcept {
    return to_string(static_cast<SessionState>(r.state));
  }
  void append(std::string& out, const SessionLogRecord& r) const {
    char buf[1536];
    int len = std::snprintf(buf, sizeof buf, "%llu,%.9g,%.9g,%.*s",
                            static_cast<unsigned long long>(r.period), r.time_s, r.phase,
                            int(state_name(r).size()), state_name(r).data());
    const auto num = [&](double v) {
      len += std::snprintf(buf + len, sizeof buf - std::size_t(len), ",%.9g", v);
    };
    const auto name = [&](std::string_view s) {
      len +=
          std::snprintf(buf + len, sizeof buf - std::size_t(len), ",%.*s", int(s.size()), s.data());
    };
    for (int i = 0; i < legs_; ++i) {
      const SessionLogLeg& l = r.leg[std::size_t(i)];
      for (const auto* a :
           {&l.position_rad, &l.velocity_rad_s, &l.desired_position_rad, &l.e_f_rad, &l.torque_nm})
        for (double v : *a) num(v);
      for (double v : l.tension_n) num(v);
      len += std::snprintf(buf + len, sizeof buf - std::size_t(len), ",%d", int(l.safe_output));
      name(to_string(static_cast<LoopStatus>(l.loop_status)));
      name(to_string(static_cast<ControlStatus>(l.control_status)));
      name(to_string(static_cast<TensionStatus>(l.tension_status)));
    }
    name(to_string(static_cast<TransportStatus>(r.read_status)));
    name(to_string(static_cast<TransportStatus>(r.write_status)));
    name(to_string(static_cast<FaultReason>(r.fault_reason)));
    out.append(buf, std::size_t(len));
    out.push_back('\n');
  }

  std::string path_;
  std::string partial_;
  SpscRing<SessionLogRecord> ring_;
  int legs_{1};
  int fd_{-1};
  int error_{0};  // writer thread until join, then close()
  bool closed_ok_{false};
  std::atomic<int> error_atomic_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> flush_requested_{false};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> flushes_{0};
  std::atomic<std::uint64_t> syncs_{0};
  std::atomic<bool> sync_now_{false};
  std::atomic<bool> sync_stop_{false};
  std::atomic<int> sync_error_{0};
  std::thread writer_;
  std::thread syncer_;
};

}  // namespace rlc
