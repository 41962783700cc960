// fw::timing::Stats: Welford mean/variance against a two-pass reference, min/max/index,
// histogram + p99 bound, overruns against the budget, telemetry payload round trip; the
// clock's tick-to-nanosecond conversion (TickScale) against its formula.
// Dual test: runs as GoogleTest on host and under QEMU on the target boards.
#include <cstdint>

#include "fw/timing/clock.hpp"
#include "fw/timing/stats.hpp"
#include "fwtest/fwtest.hpp"

namespace {
// Deterministic pseudo-random sequence (LCG), values in [lo, lo + span).
std::uint32_t lcg(std::uint32_t& s) {
  s = s * 1664525U + 1013904223U;
  return s >> 8U;
}

/// What TickScale::to_ns must return: min(floor(t 1e9 / hz), 2^32 - 1), hz > 0.
std::uint32_t formula_ns(std::uint32_t t, std::uint32_t hz) {
  const std::uint64_t exact = static_cast<std::uint64_t>(t) * 1000000000ULL / hz;
  return exact > 0xFFFFFFFFULL ? 0xFFFFFFFFU : static_cast<std::uint32_t>(exact);
}
}  // namespace

TEST(TimingStats, EmptyIsAllZero) {
  fw::timing::Stats s(1000U);
  EXPECT_EQ(s.count(), 0U);
  EXPECT_EQ(s.min(), 0U);
  EXPECT_EQ(s.max(), 0U);
  EXPECT_EQ(s.p99(), 0U);
  EXPECT_NEAR(s.variance(), 0.0, 0.0);
}

TEST(TimingStats, WelfordMatchesTwoPass) {
  static std::uint32_t xs[2000];
  std::uint32_t seed = 7U;
  fw::timing::Stats s(500000U);
  for (auto& x : xs) {
    x = 100000U + lcg(seed) % 50000U;
    s.add(x);
  }
  double sum = 0.0;
  for (auto x : xs) sum += static_cast<double>(x);
  const double mean = sum / 2000.0;
  double ss = 0.0;
  std::uint32_t mn = 0xFFFFFFFFU, mx = 0U, imx = 0U;
  for (std::uint32_t i = 0; i < 2000U; ++i) {
    const double d = static_cast<double>(xs[i]) - mean;
    ss += d * d;
    if (xs[i] < mn) mn = xs[i];
    if (xs[i] > mx) {
      mx = xs[i];
      imx = i;
    }
  }
  EXPECT_EQ(s.count(), 2000U);
  EXPECT_NEAR(s.mean(), mean, 1e-6);
  EXPECT_NEAR(s.variance(), ss / 1999.0, 1e-6 * ss / 1999.0);
  EXPECT_EQ(s.min(), mn);
  EXPECT_EQ(s.max(), mx);
  EXPECT_EQ(s.max_index(), imx);
  EXPECT_EQ(s.overruns(), 0U);
}

// Many blocks: 600,000 samples, deviations from a block's first sample up to ~2^24, with a jump
// of more than 2^24 at samples 250,000 and 500,000 (each closes a block early), so full blocks,
// blocks closed by a jump and a pending one at the end are all merged, against the two-pass mean
// and variance of the same sequence (regenerated from its seed: no 80 KB array on target).
TEST(TimingStats, BlockMergesMatchTwoPass) {
  constexpr std::uint32_t kN = 600000U;
  auto sample = [](std::uint32_t i, std::uint32_t& seed) {
    const std::uint32_t base = (i / 250000U) % 2U == 0U ? 200000U : 40000000U;  // 2^24 = 16.8e6 apart
    return base + lcg(seed) % 16000000U;  // deviations from a block's first sample up to ~2^24
  };
  fw::timing::Stats s(30000000U);
  std::uint32_t seed = 11U;
  double sum = 0.0;
  for (std::uint32_t i = 0; i < kN; ++i) {
    const std::uint32_t x = sample(i, seed);
    s.add(x);
    sum += static_cast<double>(x);
  }
  const double mean = sum / static_cast<double>(kN);
  seed = 11U;
  double ss = 0.0;
  for (std::uint32_t i = 0; i < kN; ++i) {
    const double d = static_cast<double>(sample(i, seed)) - mean;
    ss += d * d;
  }
  EXPECT_EQ(s.count(), kN);
  EXPECT_NEAR(s.mean(), mean, 1e-9 * mean);
  EXPECT_NEAR(s.variance(), ss / static_cast<double>(kN - 1U), 1e-9 * ss / static_cast<double>(kN - 1U));
  EXPECT_EQ(s.overruns(), 250000U);  // the 250,000 samples from 40e6, above the 30e6 budget
}

// The block sums at their bound: samples alternating between a reference and reference +
// 2^24 - 1 (the largest deviation a block takes) square to ~2^48 each, so a block's sum of
// squares is exact only while the block is short enough (4,096 of them: < 2^60); 300,000
// samples against the exact mean and variance.
TEST(TimingStats, BlockSumsExactAtTheDeltaBound) {
  constexpr std::uint32_t kN = 300000U, kD = (1U << 24U) - 1U;
  fw::timing::Stats s(1000000000U);
  for (std::uint32_t i = 0; i < kN; ++i) s.add(1000U + (i % 2U) * kD);
  const double d = static_cast<double>(kD);
  EXPECT_NEAR(s.mean(), 1000.0 + d / 2.0, 1e-9 * d);
  const double var = d * d / 4.0 * static_cast<double>(kN) / static_cast<double>(kN - 1U);
  EXPECT_NEAR(s.variance(), var, 1e-9 * var);
}

TEST(TimingStats, HistogramP99AndOverruns) {
  // budget 1000 -> 64 buckets of 31 up to 1984, overflow above.
  fw::timing::Stats s(1000U);
  EXPECT_EQ(s.bucket_width(), 31U);
  for (int i = 0; i < 990; ++i) s.add(100U);   // bucket 3
  for (int i = 0; i < 9; ++i) s.add(1500U);    // overruns, bucket 48
  s.add(5000U);                                // overflow bucket, overrun
  EXPECT_EQ(s.overruns(), 10U);
  EXPECT_EQ(s.bucket(3), 990U);
  EXPECT_EQ(s.bucket(48), 9U);
  EXPECT_EQ(s.overflow_count(), 1U);
  // p99 of 1000 samples = the 990th: bucket 3, upper edge 4*31 = 124 (>= the true 100).
  EXPECT_EQ(s.p99(), 124U);
  EXPECT_GE(s.p99(), 100U);
  // p99.95 lies in the overflow bucket: reported as the max.
  EXPECT_EQ(s.quantile_upper(0.9995), 5000U);
  EXPECT_EQ(s.max(), 5000U);
  EXPECT_EQ(s.max_index(), 999U);
  s.reset();
  EXPECT_EQ(s.count(), 0U);
  EXPECT_EQ(s.budget(), 1000U);
}

TEST(TimingStats, TelemetryRoundTrip) {
  fw::timing::Stats s(500000U);
  s.add(120000U);
  s.add(80000U);
  s.add(700000U);  // overrun
  const auto t = fw::timing::TimingTelemetry::from(s);
  EXPECT_EQ(t.max_us, 700U);
  EXPECT_EQ(t.mean_us, 300U);
  EXPECT_EQ(t.overruns, 1U);
  std::uint8_t buf[8];
  t.encode(buf);
  EXPECT_EQ(buf[0], 700U & 0xFFU);
  EXPECT_EQ(buf[1], 700U >> 8U);
  const auto u = fw::timing::TimingTelemetry::decode(buf);
  EXPECT_EQ(u.max_us, t.max_us);
  EXPECT_EQ(u.mean_us, t.mean_us);
  EXPECT_EQ(u.p99_us, t.p99_us);
  EXPECT_EQ(u.overruns, t.overruns);
}

TEST(TimingStats, BlockWelfordExactAcrossBlocksAndOutliers) {
  // Values spanning blocks, outliers beyond 2^24 from the block reference, and
  // a large common offset (variance small against mean^2): compare with a two-pass reference.
  static std::uint32_t xs[1000];
  std::uint32_t seed = 11U;
  fw::timing::Stats s(1000000U);
  for (int i = 0; i < 1000; ++i) {
    std::uint32_t x = 3000000000U + lcg(seed) % 1000U;
    if (i % 97 == 5) x = 20000U;          // outlier: > 2^24 away
    xs[i] = x;
    s.add(x);
    if (i == 10 || i == 63 || i == 64 || i == 500) {
      double sum = 0.0;
      for (int j = 0; j <= i; ++j) sum += static_cast<double>(xs[j]);
      const double mean = sum / static_cast<double>(i + 1);
      double ss = 0.0;
      for (int j = 0; j <= i; ++j) ss += (static_cast<double>(xs[j]) - mean) * (static_cast<double>(xs[j]) - mean);
      EXPECT_NEAR(s.mean(), mean, 1e-6 * mean);
      EXPECT_NEAR(s.variance(), ss / static_cast<double>(i), 1e-9 * ss / static_cast<double>(i) + 1e-6);
    }
  }
  double sum = 0.0;
  for (auto x : xs) sum += static_cast<double>(x);
  const double mean = sum / 1000.0;
  double ss = 0.0;
  for (auto x : xs) ss += (static_cast<double>(x) - mean) * (static_cast<double>(x) - mean);
  EXPECT_NEAR(s.mean(), mean, 1e-9 * mean);
  EXPECT_NEAR(s.variance(), ss / 999.0, 1e-9 * ss / 999.0);
}

TEST(TimingStats, ConstantInputHasZeroVariance) {
  fw::timing::Stats s(1000U);
  for (int i = 0; i < 300; ++i) s.add(480U);
  EXPECT_NEAR(s.mean(), 480.0, 0.0);
  EXPECT_NEAR(s.variance(), 0.0, 0.0);
}

namespace {
class FixedRateClock final : public fw::timing::Clock {
 public:
  explicit FixedRateClock(std::uint32_t hz) : hz_(hz) {}
  std::uint32_t now() override { return 0U; }
  std::uint32_t ticks_per_second() const override { return hz_; }

 private:
  std::uint32_t hz_;
};
}  // namespace

// min(floor(ticks * 1e9 / rate), 2^32 - 1), rate 0 read as 1, for rates that divide 1 GHz (the
// one-multiply path) and rates that do not (the 64-bit division), at the ends of the tick range
// and where the result saturates; Clock::to_ns and a kept TickScale give the same.
TEST(TickScale, EqualsTheFormulaAtEveryRate) {
  const std::uint32_t rates[] = {0U, 1U, 3U, 7U, 25000000U, 168000000U, 1000000000U, 4294967295U};
  const std::uint32_t ticks[] = {0U, 1U, 2U, 25U, 1000U, 4294U, 4295U, 123456789U, 2147483648U, 4294967295U};
  int n = 0;
  for (const std::uint32_t hz : rates) {
    const FixedRateClock clk(hz);
    const fw::timing::TickScale scale = clk.scale();
    for (const std::uint32_t t : ticks) {
      const std::uint32_t want = formula_ns(t, hz != 0U ? hz : 1U);
      EXPECT_EQ(scale.to_ns(t), want);
      EXPECT_EQ(clk.to_ns(t), want);
      ++n;
    }
  }
  EXPECT_EQ(n, 80);
  EXPECT_EQ(fw::timing::TickScale(25000000U).to_ns(25U), 1000U);  // SysTick under QEMU: 40 ns/tick
}

namespace {
std::uint64_t gcd64(std::uint64_t a, std::uint64_t b) {
  while (b != 0U) {
    const std::uint64_t r = a % b;
    a = b;
    b = r;
  }
  return a;
}

/// x with a x = 1 (mod n), for gcd(a, n) = 1 and n > 1 (extended Euclid; values below 2^32).
std::uint64_t inverse_mod(std::uint64_t a, std::uint64_t n) {
  std::int64_t t = 0, nt = 1;
  std::int64_t r = static_cast<std::int64_t>(n), nr = static_cast<std::int64_t>(a % n);
  while (nr != 0) {
    const std::int64_t k = r / nr;
    const std::int64_t tt = t - k * nt;
    t = nt;
    nt = tt;
    const std::int64_t rr = r - k * nr;
    r = nr;
    nr = rr;
  }
  return static_cast<std::uint64_t>(t < 0 ? t + static_cast<std::int64_t>(n) : t);
}
}  // namespace

// The reciprocal form is exact where an approximation fails first: at the largest tick counts
// whose t 1e9 / r is an integer (a reciprocal rounded down gives one less) and whose fraction
// is the largest possible, (r - g) / r with g = gcd(1e9, r) (one rounded up too far gives one
// more), plus pseudo-random counts, for the board rates and 400 pseudo-random rates over the
// whole 32-bit range.
TEST(TickScale, ExactAtTheFractionBoundaryForEveryRate) {
  std::uint32_t rates[406] = {168000000U, 180000000U, 72000000U, 16000000U, 3U, 4294967291U};
  std::uint32_t seed = 17U;
  for (int i = 6; i < 406; ++i) {
    const std::uint32_t r = (lcg(seed) << 8U) ^ lcg(seed);
    const int shift = static_cast<int>(lcg(seed) % 32U);  // rates of every magnitude
    rates[i] = (r >> shift) | 1U;
  }
  int checked = 0, boundary = 0;
  for (const std::uint32_t hz : rates) {
    const fw::timing::TickScale scale(hz);
    const std::uint64_t g = gcd64(1000000000ULL, hz);
    const std::uint64_t n = hz / g;  // t 1e9 / hz is an integer exactly when n divides t
    std::uint32_t ticks[24];
    int k = 0;
    // Largest multiple of n below 2^32, and the largest t with t 1e9 = hz - g (mod hz).
    ticks[k++] = static_cast<std::uint32_t>((0xFFFFFFFFULL / n) * n);
    if (n > 1U) {
      const std::uint64_t t0 = ((n - 1U) * inverse_mod((1000000000ULL / g) % n, n)) % n;
      const std::uint64_t top = t0 + ((0xFFFFFFFFULL - t0) / n) * n;
      ticks[k++] = static_cast<std::uint32_t>(top);
      ticks[k++] = static_cast<std::uint32_t>(t0);
      EXPECT_EQ((top % n) * (1000000000ULL / g) % n, n - 1U);  // the boundary really is hit
      boundary += 2;
    }
    while (k < 24) ticks[k++] = (lcg(seed) << 8U) ^ lcg(seed);
    for (int i = 0; i < k; ++i) {
      EXPECT_EQ(scale.to_ns(ticks[i]), formula_ns(ticks[i], hz));
      ++checked;
    }
  }
  EXPECT_EQ(checked, 406 * 24);
  EXPECT_GT(boundary, 700);
}
