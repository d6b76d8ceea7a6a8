// Fixed-rate loop runner (POSIX): calls step() once per period on absolute
// deadlines t_k = t_0 + k·period, sleeping with
// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) so that the period does not
// drift with the step's own run time. Optionally SCHED_FIFO and mlockall for
// the calling thread while it runs; when the system does not permit them the
// runner says so in realtime_status().message and carries on with the normal
// scheduler (no failure).
//
// Statistics per run (TimingStats, no allocation while running):
//  - period: time between consecutive wake-ups (mean, min, max, std-dev);
//  - latency: wake-up time − deadline (≥ 0; its spread is the jitter);
//  - step time: how long step() ran;
//  - overruns: periods whose step() ended after the next deadline; when a
//    whole period or more was lost the missed deadlines are skipped (counted
//    in missed_deadlines) instead of being run back to back.
#pragma once

#include "rlc/core/validation.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>

namespace rlc {

struct RunnerConfig {
  std::chrono::nanoseconds period{std::chrono::milliseconds(1)};  ///< > 0
  bool realtime_priority{false};  ///< request SCHED_FIFO for the calling thread
  int fifo_priority{80};          ///< 1…99 (sched_get_priority_min/max)
  bool lock_memory{false};        ///< request mlockall(MCL_CURRENT | MCL_FUTURE)

  void validate() const {
    if (period.count() <= 0)
      detail::throw_config_error("runner.period_ns", period.count(), "must be > 0");
    const int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
    if (realtime_priority && (fifo_priority < lo || fifo_priority > hi))
      detail::throw_config_error(
          "runner.fifo_priority", fifo_priority,
          "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
};

/// What the runner obtained from the system for the last run.
struct RealtimeStatus {
  bool fifo_requested{false};
  bool fifo_active{false};
  int fifo_errno{0};
  bool lock_requested{false};
  bool memory_locked{false};
  int lock_errno{0};
  std::string message{};  ///< one line per request, e.g. why SCHED_FIFO was refused
};

/// Per-period information handed to step().
struct PeriodInfo {
  std::int64_t index{0};               ///< 0-based period number
  std::chrono::nanoseconds latency{};  ///< wake-up − deadline
  std::int64_t deadline_ns{0};         ///< CLOCK_MONOTONIC deadline of this period
};

struct TimingStats {
  std::int64_t periods{0};           ///< step() calls
  std::int64_t overruns{0};          ///< step() ended after the next deadline
  std::int64_t missed_deadlines{0};  ///< deadlines skipped after an overrun
  double requested_period_ns{0};
  double mean_period_ns{0}, min_period_ns{0}, max_period_ns{0}, stddev_period_ns{0};
  double mean_latency_ns{0}, max_latency_ns{0};
  double mean_step_ns{0}, max_step_ns{0};
  double elapsed_ns{0};  ///< first wake-up to the end of the last step

  /// Largest deviation of a period from the requested one (ns).
  double jitter_ns() const noexcept {
    return periods < 2
               ? 0.0
               : std::max(max_period_ns - requested_period_ns, requested_period_ns - min_period_ns);
  }
  /// One-line summary (allocates).
  std::string summary() const {
    std::ostringstream os;
    os << periods << " periods of " << requested_period_ns / 1e3 << " us: mean "
       << mean_period_ns / 1e3 << " us, min " << min_period_ns / 1e3 << ", max "
       << max_period_ns / 1e3 << ", sd " << stddev_period_ns / 1e3 << "; latency mean "
       << mean_latency_ns / 1e3 << " us, max " << max_latency_ns / 1e3 << "; step mean "
       << mean_step_ns / 1e3 << " us, max " << max_step_ns / 1e3 << "; overruns " << overruns
       << ", missed " << missed_deadlines;
    return os.str();
  }
};

class FixedRateRunner {
 public:
  explicit FixedRateRunner(const RunnerConfig& config) : config_(config) { config_.validate(); }

  const RunnerConfig& config() const noexcept { return config_; }
  const RealtimeStatus& realtime_status() const noexcept { return rt_; }

  /// Runs `step` (callable as bool(const PeriodInfo&), noexcept; false ends
  /// the run) for at most `max_periods` periods (≤ 0: unbounded) or until
  /// `*stop` becomes true. The first deadline is one period from now. The
  /// thread's scheduling and memory locking are restored afterwards.
  template <typename Step>
  TimingStats run(Step&& step, std::int64_t max_periods, const std::atomic<bool>* stop = nullptr) {
    RealtimeScope scope(config_, rt_);  // allocates the message before the loop
    const std::int64_t period = config_.period.count();
    TimingStats st;
    st.requested_period_ns = double(period);
    st.min_period_ns = std::numeric_limits<double>::infinity();
    double mean = 0, m2 = 0, lat_sum = 0, step_sum = 0;
    std::int64_t n_periods = 0;
    std::int64_t deadline = now_ns() + period;
    std::int64_t previous_wake = 0, first_wake = 0, end = 0;
    for (std::int64_t k = 0; max_periods <= 0 || k < max_periods; ++k) {
      if (stop && stop->load(std::memory_order_relaxed)) break;
      sleep_until(deadline);
      const std::int64_t wake = now_ns();
      const std::int64_t latency = wake - deadline;
      if (k == 0) {
        first_wake = wake;
      } else {  // Welford on the wake-to-wake period
        const double x = double(wake - previous_wake);
        ++n_periods;
        const double d = x - mean;
        mean += d / double(n_periods);
        m2 += d * (x - mean);
        st.min_period_ns = std::min(st.min_period_ns, x);
        st.max_period_ns = std::max(st.max_period_ns, x);
      }
      previous_wake = wake;
      lat_sum += double(latency);
      st.max_latency_ns = std::max(st.max_latency_ns, double(latency));
      const PeriodInfo info{k, std::chrono::nanoseconds(latency), deadline};
      const bool go_on = step(info);
      end = now_ns();
      const double step_ns = double(end - wake);
      step_sum += step_ns;
      st.max_step_ns = std::max(st.max_step_ns, step_ns);
      ++st.periods;
      deadline += period;
      if (end > deadline) {  // overran into the next period
        ++st.overruns;
        if (end > deadline + period) {  // whole periods lost: skip them
          const std::int64_t skip = (end - deadline) / period;
          st.missed_deadlines += skip;
          deadline += skip * period;
        }
      }
      if (!go_on) break;
    }
    if (st.periods > 0) {
      st.mean_latency_ns = lat_sum / double(st.periods);
      st.mean_step_ns = step_sum / double(st.periods);
      st.elapsed_ns = double(end - first_wake);
    }
    if (n_periods > 0) {
      st.mean_period_ns = mean;
      st.stddev_period_ns = n_periods > 1 ? std::sqrt(m2 / double(n_periods - 1)) : 0.0;
    } else {
      st.min_period_ns = 0;
    }
    return st;
  }

  /// CLOCK_MONOTONIC now (ns).
  static std::int64_t now_ns() noexcept {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return std::int64_t(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
  }

  /// Absolute-deadline sleep on CLOCK_MONOTONIC (resumes after signals).
  static void sleep_until(std::int64_t deadline_ns) noexcept {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(deadline_ns / 1000000000LL);
    ts.tv_nsec = static_cast<long>(deadline_ns % 1000000000LL);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }

 private:
  // Applies SCHED_FIFO / mlockall for the scope of a run and undoes them.
  class RealtimeScope {
   public:
    RealtimeScope(const RunnerConfig& c, RealtimeStatus& rt) {
      rt = RealtimeStatus{};
      rt.fifo_requested = c.realtime_priority;
      rt.lock_requested = c.lock_memory;
      std::ostringstream msg;
      if (c.realtime_priority) {
        pthread_getschedparam(pthread_self(), &old_policy_, &old_param_);
        sched_param p{};
        p.sched_priority = c.fifo_priority;
        const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
        rt.fifo_errno = err;
        rt.fifo_active = err == 0;
        restore_sched_ = err == 0;
        if (err == 0) {
          msg << "SCHED_FIFO priority " << c.fifo_priority << ": active";
        } else {
          msg << "SCHED_FIFO priority " << c.fifo_priority << ": not permitted ("
              << std::strerror(err)
              << (err == EPERM ? "; needs CAP_SYS_NICE or RLIMIT_RTPRIO >= priority" : "")
              << "), running with the default scheduler";
        }
      } else {
        msg << "SCHED_FIFO: not requested";
      }
      msg << "; ";
      if (c.lock_memory) {
        const int r = mlockall(MCL_CURRENT | MCL_FUTURE);
        const int err = r == 0 ? 0 : errno;
        rt.lock_errno = err;
        rt.memory_locked = r == 0;
        unlock_ = r == 0;
        if (r == 0) {
          msg << "mlockall: memory locked";
        } else {
          msg << "mlockall: not permitted (" << std::strerror(err)
              << (err == EPERM || err == ENOMEM ? "; needs CAP_IPC_LOCK or a larger RLIMIT_MEMLOCK"
                                                : "")
              << "), pages may be swapped";
        }
      } else {
        msg << "mlockall: not requested";
      }
      rt.message = msg.str();
    }
    ~RealtimeScope() {
      if (restore_sched_) pthread_setschedparam(pthread_self(), old_policy_, &old_param_);
      if (unlock_) munlockall();
    }
    RealtimeScope(const RealtimeScope&) = delete;
    RealtimeScope& operator=(const RealtimeScope&) = delete;

   private:
    int old_policy_{SCHED_OTHER};
    sched_param old_param_{};
    bool restore_sched_{false};
    bool unlock_{false};
  };

  RunnerConfig config_;
  RealtimeStatus rt_{};
};

}  // namespace rlc
