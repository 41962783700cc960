// The plant side of a CAN run (sim/can/plant_bus.hpp) and the SocketCAN port's argument
// checks, without a CAN kernel: a scripted port feeds the frames a node would send, an
// unopened SocketCan stands in where only timing matters. Each test names the defect it
// guards against.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "hal/can/codec.hpp"
#include "hal/linux/socketcan.hpp"
#include "sim/can/canlog.hpp"
#include "sim/can/fault.hpp"
#include "sim/can/plant_bus.hpp"
#include "sim/cli.hpp"

namespace {

using hal::can::Frame;
using hal::can::Node;
using hal::can::Io;

// Delivers queued frames on recv (one per call), swallows sends, keeps no clock of its own.
class QueuePort final : public hal::can::Port {
 public:
  std::deque<Frame> rx;
  std::vector<int> sleeps;
  Io send(const Frame&, int) override { return Io::kOk; }
  Io recv(Frame& f, int, std::uint64_t* ts_ns) override {
    if (rx.empty()) return Io::kTimeout;
    f = rx.front();
    rx.pop_front();
    if (ts_ns != nullptr) *ts_ns = 0;
    return Io::kOk;
  }
  bool link_up() const override { return true; }
  std::uint64_t now_us() const override { return 0; }
  void sleep_us(int us) override { sleeps.push_back(us); }
};

Frame encode(Node n, std::uint8_t msg, std::vector<std::int32_t> raw, std::uint8_t counter) {
  const hal::can::MessageDef* m = hal::can::find_message(hal::can::make_id(n, msg));
  EXPECT_NE(m, nullptr);
  raw.resize(static_cast<std::size_t>(m->n_signals), 0);
  Frame f;
  EXPECT_TRUE(hal::can::encode(*m, raw.data(), counter, f).ok());
  return f;
}

sim::can::PlantBusConfig robot_config() {
  sim::can::PlantBusConfig c;
  c.node = Node::kRobot;
  c.ifname = "pbtest0";  // no such interface: set_link fails harmlessly, never touches a real one
  c.reply_timeout_us = 20000;
  c.command_msgs = {hal::can::kMsgCommand0};
  return c;
}

// Defect: STATUS / TIMING frames that failed decoding were read into the node view anyway
// (a Reason outside the protocol's range, a frame of the wrong length).
TEST(PlantBus, StatusAndTimingAreReadOnlyWhenTheyDecode) {
  QueuePort port;
  sim::can::FaultInjector inj(sim::can::FaultSpec::parse(""));
  sim::can::CanLog log;
  sim::can::PlantBus bus(port, robot_config(), inj, log);
  // STATUS: Safe, Reason, SensorStatus, ActuatorStatus, Period, SafePeriods, Counter
  port.rx.push_back(encode(Node::kRobot, hal::can::kMsgStatus, {1, 2, 0, 0, 7, 0}, 0));
  port.rx.push_back(encode(Node::kRobot, hal::can::kMsgTiming, {100, 50, 90, 0}, 0));
  hal::can::Decoded cmd[1];
  bool got[1];
  bus.exchange(0, {}, cmd, got);
  EXPECT_TRUE(bus.node().safe);
  EXPECT_EQ(bus.node().reason, 2);
  EXPECT_EQ(bus.node().status_period, 7U);
  EXPECT_EQ(bus.node().loop_max_us, 100U);
  EXPECT_EQ(bus.rejected_status(), 0U);

  // Reason 9 is outside 0..6 (the codec says out_of_range): must not become the view.
  Frame bad_reason = encode(Node::kRobot, hal::can::kMsgStatus, {0, 0, 0, 0, 8, 0}, 1);
  hal::can::set_raw(bad_reason, hal::can::kStatusSignals[1], 9);
  // A TIMING frame of 7 bytes (wrong DLC) with a different LoopMax.
  Frame short_timing = encode(Node::kRobot, hal::can::kMsgTiming, {4000, 50, 90, 0}, 1);
  short_timing.dlc = 7;
  port.rx.push_back(bad_reason);
  port.rx.push_back(short_timing);
  bus.exchange(1, {}, cmd, got);
  EXPECT_TRUE(bus.node().safe) << "a STATUS with an out-of-range Reason was read";
  EXPECT_EQ(bus.node().reason, 2) << "a STATUS with an out-of-range Reason was read";
  EXPECT_EQ(bus.node().status_period, 7U);
  EXPECT_EQ(bus.node().loop_max_us, 100U) << "a TIMING frame of the wrong length was read";
  EXPECT_EQ(bus.rejected_status(), 2U);

  // A skipped counter (frames drained unread while the link was down) is still read.
  port.rx.push_back(encode(Node::kRobot, hal::can::kMsgStatus, {0, 0, 0, 0, 9, 0}, 5));
  bus.exchange(2, {}, cmd, got);
  EXPECT_FALSE(bus.node().safe);
  EXPECT_EQ(bus.node().status_period, 9U);
  EXPECT_EQ(bus.rejected_status(), 2U);
}

// Defect: the down window of `--fault ifdown` in lockstep (tick timeout 1 s) slept
// 1,002,000 us through a timespec whose nanosecond field was 1.002e9, which nanosleep
// refuses at once, so the window was not held and the node never free-ran in it.
TEST(PlantBus, LinkDownWindowIsHeldForDownPeriods) {
  hal::linux_can::SocketCan port;  // unopened: nothing is sent or received
  auto cfg = robot_config();
  cfg.down_period_us = 1000 * 1000 + 2000;  // what PlantSide sets for the lockstep default
  sim::can::FaultInjector inj(sim::can::FaultSpec::parse("ifdown=0:1"));
  sim::can::CanLog log;
  sim::can::PlantBus bus(port, cfg, inj, log);
  hal::can::Decoded cmd[1];
  bool got[1];
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(bus.exchange(0, {}, cmd, got));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(s, 1.0) << "the down period of 1.002 s lasted " << s << " s";
  EXPECT_LT(s, 5.0);
  EXPECT_EQ(bus.missed(), 1U);
}

// Defect: a command frame of an earlier period still queued when period k began (the node
// late, or a realtime plant behind its schedule reading its socket periods late) was
// accepted as k's command when its 4-bit counter happened to equal k mod 16: a dead node
// "answered again" in realtime runs. Anything read before SYNC k is late.
TEST(PlantBus, CommandQueuedBeforeTheSyncIsLateWhateverItsCounter) {
  QueuePort port;
  auto cfg = robot_config();
  cfg.reply_timeout_us = 20000;
  sim::can::FaultInjector inj(sim::can::FaultSpec::parse(""));
  sim::can::CanLog log;
  sim::can::PlantBus bus(port, cfg, inj, log);
  hal::can::Decoded cmd[1];
  bool got[1];
  // ROBOT_TORQUE of period 4 (counter 4), still queued when period 20 (20 mod 16 = 4) starts
  port.rx.push_back(encode(Node::kRobot, hal::can::kMsgCommand0, {1234, -567}, 4));
  EXPECT_FALSE(bus.exchange(20, {}, cmd, got));
  EXPECT_FALSE(got[0]);
  EXPECT_EQ(bus.late(), 1U);
  EXPECT_EQ(bus.missed(), 1U);
}

// Defect: a node that died mid-run and never came back left the plant exiting 0 with a
// passing summary; the rule (docs/can.md "Process death and restart"): the node is lost in
// the (hold + 1)-th period in a row without its commands, the actuators are zero from that
// period on, and a node still lost at the end of the run fails it.
TEST(NodeWatch, NodeLostInTheFourthSilentPeriodAndStillLostAtTheEnd) {
  sim::can::NodeWatch w;
  std::vector<bool> hold;
  for (int k = 0; k < 20; ++k) hold.push_back(w.period(k, k < 10));  // the node dies after period 9
  for (int k = 10; k < 13; ++k) EXPECT_TRUE(hold[static_cast<std::size_t>(k)]) << "held in period " << k;
  for (int k = 13; k < 20; ++k) EXPECT_FALSE(hold[static_cast<std::size_t>(k)]) << "zero in period " << k;
  EXPECT_TRUE(w.lost);  // the run's verdict: fails (PlantSide::exit_code() == kNodeLost)
  EXPECT_EQ(w.lost_events, 1U);
  EXPECT_EQ(w.lost_first, 13);
  EXPECT_EQ(w.last_answer_before_loss, 9);
  EXPECT_EQ(w.rejoined, -1);
  EXPECT_EQ(w.missing_periods, 10U);
  EXPECT_EQ(w.zero_periods, 7U);
}

// A node that comes back ends the loss (the run can pass), and the gap stays counted; a gap
// of hold periods or less is no loss.
TEST(NodeWatch, NodeThatAnswersAgainRejoinsAndTheGapIsCounted) {
  sim::can::NodeWatch w;
  for (int k = 0; k < 30; ++k) w.period(k, k < 10 || k >= 20 ? true : false);  // silent 10..19
  for (int k = 30; k < 40; ++k) w.period(k, k < 33 || k >= 36);                // silent 33..35: held only
  EXPECT_FALSE(w.lost);
  EXPECT_EQ(w.lost_events, 1U);
  EXPECT_EQ(w.lost_first, 13);
  EXPECT_EQ(w.rejoined, 20);
  EXPECT_EQ(w.missing_periods, 13U);
  EXPECT_EQ(w.zero_periods, 7U);
}

// Defect: in lockstep a dead node cost the full reply timeout (2 s) in every remaining
// period, so a run whose node never came back took hours. While the node is lost a period
// waits lost_reply_timeout_us, and the full timeout again once a frame of the node arrives.
//
// Defect: the full wait lasted only for the period in which the restarted node's first
// frame arrived; the next periods, the node still lost, waited the short time again, so a
// restarted image whose first steps took longer than that (QEMU translating its code on a
// loaded machine) answered them late, and the plant counted it rejoined periods after the
// image had started serving. Once heard from, the node gets full waits until it answers or
// a whole period passes without any frame of it.
TEST(PlantBus, LostNodeCostsTheShortWaitUntilItsFirstFrameThenFullWaits) {
  QueuePort port;
  auto cfg = robot_config();
  cfg.reply_timeout_us = 300000;
  cfg.lost_reply_timeout_us = 10000;
  sim::can::FaultInjector inj(sim::can::FaultSpec::parse(""));
  sim::can::CanLog log;
  sim::can::PlantBus bus(port, cfg, inj, log);
  hal::can::Decoded cmd[1];
  bool got[1];
  auto timed = [&](std::uint32_t k) {
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_FALSE(bus.exchange(k, {}, cmd, got));
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  constexpr double kFull = 0.25, kShort = 0.15;
  EXPECT_GE(timed(0), kFull) << "the node answering normally: the full timeout";
  bus.set_node_lost(true);
  EXPECT_LT(timed(1), kShort) << "lost and silent";
  port.rx.push_back(encode(Node::kRobot, hal::can::kMsgStatus, {1, 1, 0, 0, 0, 0}, 0));  // a boot-up STATUS
  EXPECT_GE(timed(2), kFull) << "the period of the restarted node's first frame";
  EXPECT_GE(timed(3), kFull) << "still lost, but heard from in the period before";
  EXPECT_LT(timed(4), kShort) << "period 3 passed without a frame of the node";
  port.rx.push_back(encode(Node::kRobot, hal::can::kMsgCommand0, {1, 2}, 4));  // period 4's answer, late
  EXPECT_GE(timed(5), kFull) << "a late answer is a frame of the node";
  EXPECT_EQ(bus.late(), 1U);
  EXPECT_GE(timed(6), kFull);
  EXPECT_LT(timed(7), kShort);
  bus.set_node_lost(false);
  EXPECT_GE(timed(8), kFull) << "answering again: the full timeout";
  bus.set_node_lost(true);
  EXPECT_LT(timed(9), kShort) << "a new loss starts with short waits";
}

TEST(SocketCanPort, SleepLongerThanASecond) {
  hal::linux_can::SocketCan port;
  const auto t0 = std::chrono::steady_clock::now();
  port.sleep_us(1200000);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(s, 1.2);
  EXPECT_LT(s, 5.0);
}

// Defect: interface names were copied with strncpy(IFNAMSIZ - 1): a longer name was
// silently truncated and the ioctl acted on whatever interface the first 15 bytes name.
TEST(SocketCanPort, RefusesNamesTheKernelWouldNotTake) {
  const std::string long_name = "vcan0-and-more-bytes";  // 20 bytes: "vcan0-and-more-" after truncation
  for (const std::string& n : {long_name, std::string(), std::string("a/b"), std::string("a b"), std::string(".."),
                               std::string("x:1")}) {
    std::string err;
    EXPECT_FALSE(hal::linux_can::SocketCan::valid_ifname(n, &err)) << n;
    EXPECT_NE(err.find("interface name"), std::string::npos) << err;
    err.clear();
    EXPECT_FALSE(hal::linux_can::SocketCan::set_link(n, true, &err)) << n;
    EXPECT_NE(err.find("interface name"), std::string::npos) << "set_link('" << n << "'): " << err;
    err.clear();
    EXPECT_FALSE(hal::linux_can::SocketCan::create_vcan(n, &err)) << n;
    EXPECT_NE(err.find("interface name"), std::string::npos) << "create_vcan('" << n << "'): " << err;
    hal::linux_can::SocketCan p;
    EXPECT_FALSE(p.open(n, nullptr, 0));
    EXPECT_NE(p.error().find("interface name"), std::string::npos) << "open('" << n << "'): " << p.error();
    EXPECT_THROW(sim::cli::parse_bus("vcan:" + n, true), sim::cli::BadArgument) << n;
  }
  for (const std::string& n : {std::string("vcan0"), std::string("can-fd.15_bytes")}) {
    EXPECT_TRUE(hal::linux_can::SocketCan::valid_ifname(n)) << n;
    EXPECT_NO_THROW(sim::cli::parse_bus("vcan:" + n, true)) << n;
  }
}

// Defect: more than 32 filters were cut to 32 without a word.
TEST(SocketCanPort, RefusesMoreFiltersThanItCanInstall) {
  std::vector<hal::linux_can::Filter> f(hal::linux_can::SocketCan::kMaxFilters + 1, hal::linux_can::Filter{0x20, 0x7E0});
  hal::linux_can::SocketCan p;
  EXPECT_FALSE(p.open("vcan0", f.data(), static_cast<int>(f.size())));
  EXPECT_NE(p.error().find("filters"), std::string::npos) << p.error();
}

}  // namespace
