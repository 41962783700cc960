// Loop/phase statistics from static storage: count, min, max, mean and variance (Welford),
// a fixed-bucket histogram (kBuckets linear buckets up to 2x the budget, plus overflow),
// p99 from the histogram, and overruns against a budget. All in nanoseconds.
#pragma once

#include <cstdint>

namespace fw::timing {

class Stats {
 public:
  static constexpr int kBuckets = 64;

  explicit Stats(std::uint32_t budget_ns = 1000000U) : budget_ns_(budget_ns) {
    bucket_ns_ = (2U * budget_ns_) / kBuckets;
    if (bucket_ns_ == 0U) bucket_ns_ = 1U;
  }

  void add(std::uint32_t ns) {
    ++count_;
    if (ns < min_) min_ = ns;
    if (ns > max_) {
      max_ = ns;
      max_index_ = count_ - 1U;
    }
    // Welford, in double on host and float-free integer-safe arithmetic on target alike:
    // the running mean/M2 are kept in double; this runs once per period, off the step.
    const double x = static_cast<double>(ns);
    const double d = x - mean_;
    mean_ += d / static_cast<double>(count_);
    m2_ += d * (x - mean_);
    std::uint32_t b = ns / bucket_ns_;
    if (b >= static_cast<std::uint32_t>(kBuckets)) b = kBuckets;  // overflow bucket
    ++hist_[b];
    if (ns > budget_ns_) ++overruns_;
  }

  std::uint32_t count() const { return count_; }
  std::uint32_t min() const { return count_ ? min_ : 0U; }
  std::uint32_t max() const { return max_; }
  std::uint32_t max_index() const { return max_index_; }
  double mean() const { return mean_; }
  double variance() const { return count_ > 1U ? m2_ / static_cast<double>(count_ - 1U) : 0.0; }
  std::uint32_t overruns() const { return overruns_; }
  std::uint32_t budget_ns() const { return budget_ns_; }
  std::uint32_t bucket_ns() const { return bucket_ns_; }
  std::uint32_t bucket(int i) const { return hist_[i]; }

  /// Upper edge of the histogram bucket holding the q-quantile (q in (0,1]); an
  /// upper bound with bucket resolution, the max itself if it falls in the overflow bucket.
  std::uint32_t quantile_upper(double q) const {
    if (count_ == 0U) return 0U;
    const double target = q * static_cast<double>(count_);
    std::uint32_t acc = 0U;
    for (int i = 0; i <= kBuckets; ++i) {
      acc += hist_[i];
      if (static_cast<double>(acc) >= target) {
        if (i == kBuckets) return max_;
        const std::uint32_t edge = static_cast<std::uint32_t>(i + 1) * bucket_ns_;
        return edge < max_ ? edge : max_;
      }
    }
    return max_;
  }
  std::uint32_t p99() const { return quantile_upper(0.99); }

 private:
  std::uint32_t budget_ns_;
  std::uint32_t bucket_ns_;
  std::uint32_t count_ = 0U;
  std::uint32_t min_ = 0xFFFFFFFFU;
  std::uint32_t max_ = 0U;
  std::uint32_t max_index_ = 0U;
  std::uint32_t overruns_ = 0U;
  double mean_ = 0.0;
  double m2_ = 0.0;
  std::uint32_t hist_[kBuckets + 1] = {};
};

}  // namespace fw::timing
