// Plant-side fault injection on the sensor frames of a CAN run (`--fault SPEC`).
// SPEC is a comma list; probabilities apply per sensor frame, windows are periods [K, K+L)
// (L defaults to 10):
//   drop=P        drop each sensor frame with probability P
//   burst=K[:L]   drop every sensor frame in the window (burst loss)
//   dup=P         send each sensor frame twice
//   dlc=K[:L]     sensor frames with a wrong DLC (one byte short)
//   unknown=K[:L] an extra frame with an unknown id (this node, msg 0x0F) before each sensor frame
//   stale=K[:L]   repeat the previous period's sensor frames (old data, old counter)
//   range=K[:L]   first measured signal of each sensor frame out of range (max + 1)
//   nan=K[:L]     first measured signal of each sensor frame = the reserved N/A value (NaN)
//   delay=K[:L]   every sensor frame of the window one period late: after SYNC k, ahead of
//                 period k+1's frames (the node must not take it as fresh in k+1)
//   replay=K[:L]  before each sensor frame, the frame of the same message from 16 periods
//                 earlier (same 4-bit counter, old data) -- a replay the counter cannot see
//   ifdown=K[:L]  the CAN interface down for the window (SIOCSIFFLAGS; needs CAP_NET_ADMIN)
//   seed=N        PRNG seed (default 1): the run stays deterministic
// SYNC (the tick) is never faulted except by ifdown.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hal/can/frame.hpp"

namespace sim::can {

struct Window {
  std::int64_t start = -1;
  std::int64_t len = 0;
  bool active(std::uint32_t k) const { return start >= 0 && k >= start && k < start + len; }
  bool on() const { return start >= 0; }
};

struct FaultSpec {
  double drop = 0.0;
  double dup = 0.0;
  Window burst, dlc, unknown, stale, range, nan, ifdown, delay, replay;
  std::uint64_t seed = 1;
  bool any() const {
    return drop > 0 || dup > 0 || burst.on() || dlc.on() || unknown.on() || stale.on() || range.on() || nan.on() ||
           ifdown.on() || delay.on() || replay.on();
  }
  /// The window of the (single) windowed fault, for the fault-matrix checks.
  Window window() const;
  /// Throws std::runtime_error on a malformed spec.
  static FaultSpec parse(const std::string& spec);
  std::string describe() const;
};

class FaultInjector {
 public:
  explicit FaultInjector(const FaultSpec& s) : spec_(s), rng_(s.seed * 0x9E3779B97F4A7C15ULL + 1ULL) {}

  /// The frames to put on the bus for the sensor frames `in` of period k.
  void apply(std::uint32_t k, const std::vector<hal::can::Frame>& in, std::vector<hal::can::Frame>& out);
  bool link_down(std::uint32_t k) const { return spec_.ifdown.active(k); }
  const FaultSpec& spec() const { return spec_; }
  std::uint32_t injected() const { return injected_; }

 private:
  double uniform();
  FaultSpec spec_;
  std::uint64_t rng_;
  std::vector<hal::can::Frame> prev_;
  std::vector<hal::can::Frame> delayed_;  ///< frames held back for the next period (delay)
  struct Past {
    std::int64_t k = -1;
    std::vector<hal::can::Frame> frames;
  };
  Past hist_[16];  ///< the clean sensor frames of the last 16 periods (replay)
  std::uint32_t injected_ = 0;
};

}  // namespace sim::can
