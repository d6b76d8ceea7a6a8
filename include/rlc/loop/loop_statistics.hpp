// Sample statistics of loop timings (period, jitter, round trip, compute
// time): storage reserved once at construction, add() is noexcept and
// allocation-free (samples beyond the capacity are counted in min/max/mean
// but not kept for the median).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace rlc {

struct SampleSummary {
  std::uint64_t count{0};
  double min{0}, median{0}, max{0}, mean{0};
};

class SampleStatistics {
 public:
  /// Keeps up to `capacity` samples for the median (allocates once).
  explicit SampleStatistics(std::size_t capacity) { samples_.reserve(capacity); }

  void add(double v) noexcept {
    if (!std::isfinite(v)) return;
    if (samples_.size() < samples_.capacity()) samples_.push_back(v);
    min_ = std::min(min_, v);
    max_ = std::max(max_, v);
    sum_ += v;
    ++count_;
  }

  std::uint64_t count() const noexcept { return count_; }

  /// min / median (of the kept samples) / max / mean; all zero without samples.
  /// Sorts a copy (allocates: call outside the real-time path).
  SampleSummary summary() const {
    SampleSummary s;
    if (count_ == 0) return s;
    std::vector<double> v(samples_);
    const std::size_t mid = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
    double med = v[mid];
    if (v.size() % 2 == 0)
      med =
          0.5 * (med + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
    s.count = count_;
    s.min = min_;
    s.median = med;
    s.max = max_;
    s.mean = sum_ / static_cast<double>(count_);
    return s;
  }

 private:
  std::vector<double> samples_;
  double min_{std::numeric_limits<double>::infinity()};
  double max_{-std::numeric_limits<double>::infinity()};
  double sum_{0};
  std::uint64_t count_{0};
};

}  // namespace rlc
