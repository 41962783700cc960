// Loop/phase statistics from static storage (DESIGN.md "Timing and budgets"):
// count, min, max (+ the index of the sample that set it), mean and variance (Welford),
// a fixed-bucket histogram (kBuckets linear buckets up to 2x the budget, plus one overflow
// bucket), p99 from the histogram (an upper bound with bucket resolution), and overruns
// against a budget. Units are whatever the caller feeds: nanoseconds in the loop, instructions
// in the target replay.
//
// The budget is a constructor argument so that it can be a constexpr of the node
// (`static constexpr std::uint32_t kStepBudgetNs = 500000;`); storage is a plain array, no
// heap, the object is trivially destructible and can live in .bss.
//
// Mean/variance: Welford's algorithm in its block form (Chan, Golub & LeVeque's pairwise
// update, the merge step of Welford). Samples are first summed exactly in integers relative to
// the block's first sample (one subtract, one 32x32->64 multiply, two 64-bit adds per sample);
// every kBlock samples (or when a sample is more than 2^24 away from the block's reference)
// the block is merged into the running double mean/M2. The per-sample cost on the Cortex-M
// is ~15 instructions instead of the ~1,200 of a soft-double Welford update, and the result
// is at least as accurate: the block sums are exact. A merge is soft double on the Cortex-M
// (~700 instructions, three divisions); with kBlock = 4096 a 1 kHz loop merges every 4.1 s
// instead of every period, and mean()/variance() merge a copy of the pending block when read.
#pragma once

#include <cstdint>

namespace fw::timing {

class Stats {
 public:
  static constexpr int kBuckets = 64;

  explicit constexpr Stats(std::uint32_t budget = 1000000U)
      : budget_ns_(budget), bucket_ns_((2U * budget) / kBuckets == 0U ? 1U : (2U * budget) / kBuckets) {}

  void reset() { *this = Stats(budget_ns_); }

  void add(std::uint32_t v) {
    ++count_;
    if (v < min_) min_ = v;
    if (v > max_ || count_ == 1U) {
      max_ = v;
      max_index_ = count_ - 1U;
    }
    last_ = v;
    if (blk_n_ != 0U) {
      const std::uint32_t ad = v >= blk_ref_ ? v - blk_ref_ : blk_ref_ - v;
      if (ad >= kMaxBlockDelta) merge_block();
    }
    if (blk_n_ == 0U) blk_ref_ = v;
    const std::int64_t d = static_cast<std::int64_t>(v) - static_cast<std::int64_t>(blk_ref_);
    const std::uint32_t ad = static_cast<std::uint32_t>(d < 0 ? -d : d);
    blk_s1_ += d;
    blk_s2_ += static_cast<std::uint64_t>(ad) * ad;
    if (++blk_n_ == kBlock) merge_block();
    std::uint32_t b = v / bucket_ns_;
    if (b >= static_cast<std::uint32_t>(kBuckets)) b = kBuckets;  // overflow bucket
    ++hist_[b];
    if (v > budget_ns_) ++overruns_;
  }

  std::uint32_t count() const { return count_; }
  std::uint32_t min() const { return count_ != 0U ? min_ : 0U; }
  std::uint32_t max() const { return max_; }
  std::uint32_t max_index() const { return max_index_; }  ///< 0-based sample index of max()
  std::uint32_t last() const { return last_; }
  double mean() const {
    double n = 0.0, mean = 0.0, m2 = 0.0;
    combined(n, mean, m2);
    return mean;
  }
  /// Sample variance (n-1); 0 for fewer than two samples.
  double variance() const {
    double n = 0.0, mean = 0.0, m2 = 0.0;
    combined(n, mean, m2);
    return n > 1.0 ? m2 / (n - 1.0) : 0.0;
  }
  std::uint32_t overruns() const { return overruns_; }
  std::uint32_t budget_ns() const { return budget_ns_; }
  std::uint32_t budget() const { return budget_ns_; }
  std::uint32_t bucket_ns() const { return bucket_ns_; }
  std::uint32_t bucket_width() const { return bucket_ns_; }
  std::uint32_t bucket(int i) const { return (i >= 0 && i <= kBuckets) ? hist_[i] : 0U; }
  std::uint32_t overflow_count() const { return hist_[kBuckets]; }

  /// Upper edge of the histogram bucket holding the q-quantile (q in (0,1]): an upper bound
  /// with bucket resolution, never above max(); max() itself if it falls in the overflow bucket.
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
  static constexpr std::uint32_t kBlock = 4096U;
  /// |d| < 2^24 keeps the block's sums exact: 4096 squares < 2^60 in blk_s2_, 4096 |d| < 2^36.
  static constexpr std::uint32_t kMaxBlockDelta = 1U << 24U;

  /// Chan/Welford merge of (na, mean_a, m2_a) with the pending integer block.
  void merge_into(double& na, double& mean_a, double& m2_a) const {
    if (blk_n_ == 0U) return;
    const double nb = static_cast<double>(blk_n_);
    const double s1 = static_cast<double>(blk_s1_);
    const double mean_b = static_cast<double>(blk_ref_) + s1 / nb;
    const double m2_b = static_cast<double>(blk_s2_) - s1 * s1 / nb;
    const double n = na + nb;
    const double delta = mean_b - mean_a;
    mean_a += delta * nb / n;
    m2_a += (m2_b > 0.0 ? m2_b : 0.0) + delta * delta * na * nb / n;
    na = n;
  }
  void merge_block() {
    merge_into(n_merged_, mean_, m2_);
    blk_n_ = 0U;
    blk_s1_ = 0;
    blk_s2_ = 0U;
  }
  void combined(double& n, double& mean, double& m2) const {
    n = n_merged_;
    mean = mean_;
    m2 = m2_;
    merge_into(n, mean, m2);
  }

  std::uint32_t budget_ns_;
  std::uint32_t bucket_ns_;
  std::uint32_t count_ = 0U;
  std::uint32_t min_ = 0xFFFFFFFFU;
  std::uint32_t max_ = 0U;
  std::uint32_t max_index_ = 0U;
  std::uint32_t last_ = 0U;
  std::uint32_t overruns_ = 0U;
  double n_merged_ = 0.0;
  double mean_ = 0.0;
  double m2_ = 0.0;
  std::uint32_t blk_n_ = 0U;
  std::uint32_t blk_ref_ = 0U;
  std::int64_t blk_s1_ = 0;
  std::uint64_t blk_s2_ = 0U;
  std::uint32_t hist_[kBuckets + 1] = {};
};

/// The loop's figures as one classical CAN telemetry payload (8 bytes, little endian):
///   [0..1] max step time, µs (saturating)   [2..3] mean step time, µs
///   [4..5] p99 step time, µs                [6..7] overruns (saturating at 65535)
/// The CAN protocol (hal/can) owns the frame id; this only fixes the payload.
struct TimingTelemetry {
  std::uint16_t max_us = 0;
  std::uint16_t mean_us = 0;
  std::uint16_t p99_us = 0;
  std::uint16_t overruns = 0;

  static std::uint16_t sat16(std::uint32_t v) { return v > 0xFFFFU ? std::uint16_t{0xFFFF} : static_cast<std::uint16_t>(v); }

  static TimingTelemetry from(const Stats& s) {
    TimingTelemetry t;
    t.max_us = sat16(s.max() / 1000U);
    const double mean_ns = s.mean();
    const std::uint64_t mn = mean_ns > 4.0e12 ? 4000000000000ULL : static_cast<std::uint64_t>(mean_ns);
    const std::uint64_t mean_us = (mn + 500U) / 1000U;  // round to nearest µs
    t.mean_us = sat16(mean_us > 0xFFFFU ? 0xFFFFU : static_cast<std::uint32_t>(mean_us));
    t.p99_us = sat16(s.p99() / 1000U);
    t.overruns = sat16(s.overruns());
    return t;
  }
  void encode(std::uint8_t out[8]) const {
    const std::uint16_t v[4] = {max_us, mean_us, p99_us, overruns};
    for (int i = 0; i < 4; ++i) {
      out[2 * i] = static_cast<std::uint8_t>(v[i] & 0xFFU);
      out[2 * i + 1] = static_cast<std::uint8_t>(v[i] >> 8U);
    }
  }
  static TimingTelemetry decode(const std::uint8_t in[8]) {
    std::uint16_t v[4];
    for (int i = 0; i < 4; ++i) v[i] = static_cast<std::uint16_t>(in[2 * i] | (in[2 * i + 1] << 8U));
    TimingTelemetry t;
    t.max_us = v[0];
    t.mean_us = v[1];
    t.p99_us = v[2];
    t.overruns = v[3];
    return t;
  }
};

}  // namespace fw::timing
