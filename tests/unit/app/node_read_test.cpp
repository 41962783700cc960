// What each node's read() reports when several devices disagree: the worst status of all of
// them (hal::Status is ordered ok < stale < invalid < no data < fault), so that a device fault
// is never hidden behind a milder problem of another device. The loop treats kFault as safe
// at once and a stale measurement as a gap it may ride through: reporting the first failing
// device instead of the worst would let a faulted flap servo ride through on a stale pitch.
#include <gtest/gtest.h>

#include <cstdint>

#include "fw/app/loop.hpp"
#include "fw/app/wing_node.hpp"
#include "fw/timing/host_clock.hpp"

namespace {

struct Pitch final : hal::PitchSensor {
  hal::Status status = hal::Status::kOk;
  hal::Sample<std::int32_t> read() override {
    hal::Sample<std::int32_t> s;
    s.value = 1000;
    s.status = status;
    return s;
  }
};
struct Flap final : hal::FlapActuator {
  hal::Status status = hal::Status::kOk;
  std::int32_t cmd = 0;
  hal::Status command(std::int32_t a) override {
    cmd = a;
    return hal::Status::kOk;
  }
  hal::Sample<hal::FlapState> read() override {
    hal::Sample<hal::FlapState> s;
    s.status = status;
    return s;
  }
};

using Node = fw::app::WingNode<double>;

hal::Status wing_read(hal::Status pitch, hal::Status flap) {
  Pitch p;
  Flap f;
  p.status = pitch;
  f.status = flap;
  Node n(p, f, Node::Controller::Params{});
  Node::Measurement m;
  return n.read(m);
}

}  // namespace

TEST(NodeRead, WingReportsTheWorstOfPitchAndFlap) {
  using hal::Status;
  const Status all[] = {Status::kOk, Status::kStale, Status::kInvalid, Status::kNoData, Status::kFault};
  for (const Status a : all)
    for (const Status b : all) {
      const Status worst = static_cast<int>(a) > static_cast<int>(b) ? a : b;
      EXPECT_EQ(wing_read(a, b), worst) << "pitch " << hal::to_string(a) << ", flap " << hal::to_string(b);
    }
}

// End to end through the loop: after good periods, a stale pitch together with a faulted flap
// servo is safe at once (kFault), not a ride-through on the last command.
TEST(NodeRead, WingFlapFaultBesideAStalePitchIsSafeAtOnce) {
  Pitch p;
  Flap f;
  Node n(p, f, Node::Controller::Params{});
  fw::timing::NullClock clk;
  fw::app::ControlLoop<Node> loop(n, clk);
  for (std::uint32_t k = 0; k < 10; ++k) ASSERT_FALSE(loop.run_once(k).safe) << k;
  p.status = hal::Status::kStale;
  f.status = hal::Status::kFault;
  const fw::app::LoopReport r = loop.run_once(10);
  EXPECT_EQ(r.sensor, hal::Status::kFault);
  EXPECT_TRUE(r.safe);
  EXPECT_FALSE(r.held);
}
