// SessionConfig: the session's own settings — the soft start and soft stop,
// the guidance, the deadline accounting, the I/O budget (a scenario's
// [session] table, Scenario::session_config) — and the run's files (profile,
// log: per run, from the caller). The controller, loop and supervisor have
// their own configs.
#pragma once

#include "rlc/core/validation.hpp"

#include <cstddef>
#include <string>

namespace rlc {

/// Session settings that are not the controller's, the loop's or the
/// supervisor's (those come with their own configs).
struct SessionConfig {
  double ramp_s{4.0};    ///< soft start and soft stop duration (s), > 0
  double guidance{1.0};  ///< guidance on the gait, [0, 1]; changes are ramped
  /// Late periods in a row tolerated for up to this long (s, [0, 60]): the
  /// whole periods within it (3 at 1 kHz); one more latches kDeadlineMiss.
  double max_late_s{0.003};
  double late_fraction{0.5};  ///< late: start > late_fraction × dt after the deadline, (0, 1]
  /// The write must complete within io_periods × dt of the period's deadline,
  /// the read within half of that (defaults: 0.45 dt and 0.9 dt, inside the
  /// period). Above 1 a period may overrun (counted as late): for a test PLC
  /// slower than the loop, never for a patient. (0, 100].
  double io_periods{0.9};
  std::string patient_id{};  ///< written into the profile; a loaded profile must match
  /// Learned profile file ("" = none). Loaded by the constructor when it exists
  /// (unless fresh_start), saved by save_profile_if_ready() at done and fault.
  std::string profile_path{};
  bool fresh_start{false};  ///< ignore an existing profile (the next save replaces it)
  std::string log_path{};   ///< per-period CSV log ("" = none)
  std::size_t log_capacity{std::size_t(1) << 14};  ///< log ring records (power of two)
  std::size_t mailbox_capacity{64};                ///< operator commands queued (power of two)
  bool stop_on_fault{true};                        ///< run() returns on a latched fault

  void validate() const {
    require_positive("session.ramp_s", ramp_s);
    require_in_range("session.guidance", guidance, 0.0, 1.0);
    require_in_range("session.max_late_s", max_late_s, 0.0, 60.0);
    if (!(late_fraction > 0 && late_fraction <= 1))
      detail::throw_config_error("session.late_fraction", late_fraction, "must lie in (0, 1]");
    if (!(io_periods > 0 && io_periods <= 100))
      detail::throw_config_error("session.io_periods", io_periods, "must lie in (0, 100]");
  }
};

}  // namespace rlc
