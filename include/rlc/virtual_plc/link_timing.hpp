// How long one PUT/GET job takes on an S7-1200, as a random model with
// published figures behind its defaults:
// - "setting a single value takes about 5 ms, a whole round trip"
//   (github.com/gijzelaerr/python-snap7/issues/198): the default median;
// - 1 000 reads of 84 bytes in 5.6 s (github.com/s7connector/s7connector,
//   issues/14): 5.6 ms a job;
// - 10–100 ms on a loaded CPU (github.com/S7NetPlus/s7netplus/issues/20):
//   the tail.
// A job's time is median · exp(σ z) (log-normal, so the median is exact), and
// with probability tail_probability it is multiplied by tail_factor (a
// communication share pushed back by a long scan). Seeded: a run repeats.
#pragma once

#include "rlc/core/validation.hpp"

#include <cmath>
#include <cstdint>
#include <random>

namespace rlc::virtual_plc {

struct LinkTiming {
  double scan_s{0.004};            ///< OB1 cycle; jobs are served at its end (s)
  double job_median_s{0.005};      ///< median time of one PUT or GET job (s)
  double job_sigma{0.2};           ///< σ of log(job time) (0: every job the median)
  double tail_probability{0.005};  ///< share of jobs in the tail, [0, 1]
  double tail_factor{4};           ///< a tail job takes this × its draw (≥ 1)
  /// Bytes the CPU copies consistently in one scan; a longer block is copied
  /// over consecutive scans (and can tear). 0: any size in one scan.
  std::size_t consistency_bytes{0};
  std::uint64_t seed{1};

  /// Throws ConfigError naming "link.<field>".
  void validate() const {
    require_positive("link.scan_s", scan_s);
    require_positive("link.job_median_s", job_median_s);
    require_non_negative("link.job_sigma", job_sigma);
    require_in_range("link.tail_probability", tail_probability, 0.0, 1.0);
    if (!(tail_factor >= 1.0 && std::isfinite(tail_factor)))
      rlc::detail::throw_config_error("link.tail_factor", tail_factor, "must be finite and >= 1");
  }
};

/// Draws job times from a LinkTiming (allocation-free, noexcept).
class JobTimeModel {
 public:
  explicit JobTimeModel(const LinkTiming& t) : t_(t), rng_(t.seed) { t_.validate(); }

  double draw_s() noexcept {
    double s = t_.job_median_s * std::exp(t_.job_sigma * normal_(rng_));
    if (t_.tail_probability > 0 && uniform_(rng_) < t_.tail_probability) s *= t_.tail_factor;
    return s;
  }
  const LinkTiming& timing() const noexcept { return t_; }

 private:
  LinkTiming t_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

}  // namespace rlc::virtual_plc
