// hal/can codec: packing, every rejection the codec names (and which signal), counters,
// the N/A value, the worst-case frame length of the bus-load report, and NodeBus's command
// frames (staged, then flushed) against encode(). Dual test: the same source runs as
// GoogleTest on host and under QEMU on the Cortex-M boards.
#include "fwtest/fwtest.hpp"
#include "hal/can/codec.hpp"
#include "hal/can/node_bus.hpp"
#include "hal/units.hpp"

using namespace hal::can;

namespace {
const MessageDef& msg(Node n, std::uint8_t m) { return *find_message(make_id(n, m)); }
}  // namespace

TEST(CanCodec, IdsAreNodeShiftedFiveOrMsg) {
  EXPECT_EQ(make_id(Node::kRobot, kMsgSensor0), 0x21);
  EXPECT_EQ(make_id(Node::kUuv, kMsgCommand0), (3 << 5) | 0x10);
  EXPECT_EQ(node_of(0x21), 1);
  EXPECT_EQ(msg_of(0x21), 1);
  for (int i = 0; i < kNumMessages; ++i) EXPECT_LT(kMessages[i].id, 0x800);
}

TEST(CanCodec, BitPackingRoundTripsSignedAndUnsigned) {
  std::uint8_t d[8] = {};
  set_raw(d, 3, 27, -123456);
  set_raw(d, 30, 32, 1073741824);
  set_raw(d, 62, 2, 3);
  EXPECT_EQ(get_raw(d, 3, 27, true), -123456);
  EXPECT_EQ(get_raw(d, 30, 32, true), 1073741824);
  EXPECT_EQ(get_raw(d, 62, 2, false), 3);
  set_raw(d, 30, 32, -1073741824);
  EXPECT_EQ(get_raw(d, 30, 32, true), -1073741824);
  EXPECT_EQ(get_raw(d, 3, 27, true), -123456);  // neighbours untouched
}

TEST(CanCodec, EncodeDecodeRobotEncoders) {
  const MessageDef& m = msg(Node::kRobot, kMsgSensor0);
  const std::int32_t raw[5] = {-1234567, 4096 * 100, 0, 0, 0};
  Frame f;
  EXPECT_TRUE(encode(m, raw, 5, f).ok());
  EXPECT_EQ(f.dlc, 8);
  Decoder dec(Node::kRobot, kRxSensor | kRxSync);
  Decoded d;
  const Result r = dec.decode(f, d);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(d.raw[0], -1234567);
  EXPECT_EQ(d.raw[1], 409600);
  EXPECT_EQ(d.counter, 5);
}

TEST(CanCodec, RejectsWrongDlcUnknownIdAndFrameType) {
  const MessageDef& m = msg(Node::kWing, kMsgSensor0);
  const std::int32_t raw[3] = {1000, 1, 0};
  Frame f;
  EXPECT_TRUE(encode(m, raw, 0, f).ok());
  Decoder dec(Node::kWing, kRxSensor | kRxSync);
  Decoded d;
  Frame g = f;
  g.dlc = static_cast<std::uint8_t>(f.dlc - 1);
  EXPECT_EQ(static_cast<int>(dec.decode(g, d).error), static_cast<int>(Error::kWrongDlc));
  g = f;
  g.id = make_id(Node::kWing, 0x0F);  // no such message
  EXPECT_EQ(static_cast<int>(dec.decode(g, d).error), static_cast<int>(Error::kUnknownId));
  g = f;
  g.id = make_id(Node::kRobot, kMsgSensor0);  // another node's message
  EXPECT_EQ(static_cast<int>(dec.decode(g, d).error), static_cast<int>(Error::kUnknownId));
  g = f;
  g.id = make_id(Node::kWing, kMsgCommand0);  // a command: not for the firmware node
  EXPECT_EQ(static_cast<int>(dec.decode(g, d).error), static_cast<int>(Error::kUnknownId));
  g = f;
  g.flags = kFlagRtr;
  EXPECT_EQ(static_cast<int>(dec.decode(g, d).error), static_cast<int>(Error::kBadFrameType));
  EXPECT_EQ(dec.counts()[Error::kWrongDlc], 1U);
  EXPECT_EQ(dec.counts()[Error::kUnknownId], 3U);
  EXPECT_EQ(dec.counts().rejected(), 5U);
}

TEST(CanCodec, RejectsStaleAndSkippedCountersThenResyncs) {
  const MessageDef& m = msg(Node::kFixture, kMsgSensor0);
  Decoder dec(Node::kFixture, kRxSensor);
  Decoded d;
  Frame f;
  const std::int32_t raw[3] = {10, 1, 0};
  encode(m, raw, 14, f);
  EXPECT_TRUE(dec.decode(f, d).ok());
  encode(m, raw, 15, f);
  EXPECT_TRUE(dec.decode(f, d).ok());
  const Result stale = dec.decode(f, d);  // the same frame again (duplicate / frozen sender)
  EXPECT_EQ(static_cast<int>(stale.error), static_cast<int>(Error::kStaleCounter));
  EXPECT_EQ(stale.signal, 2);  // says which: the counter
  encode(m, raw, 0, f);        // 15 -> 0 wraps: fine
  EXPECT_TRUE(dec.decode(f, d).ok());
  encode(m, raw, 3, f);        // 0 -> 3: two frames lost
  EXPECT_EQ(static_cast<int>(dec.decode(f, d).error), static_cast<int>(Error::kSkippedCounter));
  encode(m, raw, 4, f);        // resynchronised
  EXPECT_TRUE(dec.decode(f, d).ok());
}

TEST(CanCodec, RejectsOutOfRangeAndNotAvailableAndSaysWhichSignal) {
  const MessageDef& m = msg(Node::kRobot, kMsgCommand0);
  Frame f;
  const std::int32_t ok[3] = {40000, -20000, 0};
  EXPECT_TRUE(encode(m, ok, 1, f).ok());
  const std::int32_t big[3] = {0, 100001, 0};
  const Result r = encode(m, big, 1, f);  // the node can never put this on the bus
  EXPECT_EQ(static_cast<int>(r.error), static_cast<int>(Error::kOutOfRange));
  EXPECT_EQ(r.signal, 1);
  const std::int32_t nan[3] = {na_raw(m.signals[0]), 0, 0};
  EXPECT_EQ(static_cast<int>(encode(m, nan, 1, f).error), static_cast<int>(Error::kNotAvailable));
  // A received frame carrying them (written bit by bit, as a faulty sender would):
  Frame g;
  encode(m, ok, 2, g);
  set_raw(g, m.signals[1], 100001);
  Decoder dec(Node::kRobot, kRxCommand);
  Decoded d;
  Result rr = dec.decode(g, d);
  EXPECT_EQ(static_cast<int>(rr.error), static_cast<int>(Error::kOutOfRange));
  EXPECT_EQ(rr.signal, 1);
  set_raw(g, m.signals[1], 0);
  set_raw(g, m.signals[0], na_raw(m.signals[0]));
  rr = dec.decode(g, d);
  EXPECT_EQ(static_cast<int>(rr.error), static_cast<int>(Error::kNotAvailable));
  EXPECT_EQ(rr.signal, 0);
}

TEST(CanCodec, SignalScalesAreTheHalUnits) {
  const MessageDef& enc = msg(Node::kRobot, kMsgSensor0);
  EXPECT_NEAR(enc.signals[0].scale, 1.0, 0.0);
  EXPECT_NEAR(msg(Node::kRobot, kMsgCommand0).signals[0].scale, hal::units::kTorquePerLsb, 0.0);
  EXPECT_NEAR(msg(Node::kWing, kMsgSensor0).signals[0].scale, hal::units::kPitchPerLsb, 0.0);
  EXPECT_NEAR(msg(Node::kWing, kMsgSensor0 + 1).signals[0].scale, hal::units::kFlapAnglePerLsb, 0.0);
  EXPECT_NEAR(msg(Node::kWing, kMsgSensor0 + 1).signals[1].scale, hal::units::kFlapRatePerLsb, 0.0);
  EXPECT_NEAR(msg(Node::kUuv, kMsgSensor0).signals[0].scale, hal::units::kVelocityPerLsb, 0.0);
  EXPECT_NEAR(msg(Node::kUuv, kMsgSensor0 + 1).signals[0].scale, hal::units::kAngularRatePerLsb, 0.0);
  EXPECT_NEAR(msg(Node::kUuv, kMsgSensor0 + 2).signals[0].scale, hal::units::kQuatPerLsb, 0.0);
  EXPECT_NEAR(msg(Node::kUuv, kMsgSensor0 + 2).signals[1].scale, hal::units::kPositionPerLsb, 0.0);
  EXPECT_NEAR(msg(Node::kUuv, kMsgCommand0).signals[0].scale, hal::units::kThrustPerLsb, 0.0);
  EXPECT_NEAR(msg(Node::kUuv, kMsgCommand0).signals[1].scale, hal::units::kBodyTorquePerLsb, 0.0);
}

// The UUV navigation sensor model (sim_host/plants/uuv) reports a quantity invalid outside
// hal/uuv_msgs.hpp's ranges; they must be the CAN fields' accepted ranges, so in-process and
// CAN runs see the same "invalid". Every UUV message runs at the UUV loop period.
TEST(CanCodec, UuvNavRangesAndCycleAreTheHalOnes) {
  for (std::uint8_t m = kMsgSensor0 + 2; m <= kMsgSensor0 + 4; ++m) {
    EXPECT_EQ(msg(Node::kUuv, m).signals[1].max_raw, hal::kUuvNavPositionMaxRaw);
    EXPECT_EQ(msg(Node::kUuv, m).signals[1].min_raw, -hal::kUuvNavPositionMaxRaw);
  }
  for (int i = 0; i < 3; ++i) EXPECT_EQ(msg(Node::kUuv, kMsgSensor0).signals[i].max_raw, hal::kUuvNavVelocityMaxRaw);
  EXPECT_EQ(msg(Node::kUuv, kMsgSensor0 + 1).signals[0].max_raw, hal::kUuvNavRateMaxRaw);
  EXPECT_EQ(msg(Node::kUuv, kMsgSensor0 + 1).signals[1].max_raw, hal::kUuvNavRateMaxRaw);
  EXPECT_EQ(msg(Node::kUuv, kMsgSensor0 + 5).signals[1].max_raw, hal::kUuvNavRateMaxRaw);
  EXPECT_GT(hal::kUuvNavRateMaxRaw, 6300000);  // 63 rad/s: the float and offset-start runs
  for (const MessageDef& m : kMessages) {
    if (node_of(m.id) == static_cast<std::uint8_t>(Node::kUuv) && msg_of(m.id) < kMsgStatus) {
      EXPECT_EQ(m.cycle_us, hal::kUuvPeriodUs) << m.name;
    }
  }
}

TEST(CanCodec, WorstCaseStuffedFrameLength) {
  // 47 + 8n + floor((34 + 8n - 1) / 4): n = 0 -> 55, n = 8 -> 135 (ISO 11898-1 worst case)
  EXPECT_EQ(worst_case_bits(0), 55U);
  EXPECT_EQ(worst_case_bits(4), 95U);
  EXPECT_EQ(worst_case_bits(8), 135U);
}

TEST(CanCodec, EveryMessageEndsWithItsCounterAndFitsItsDlc) {
  for (int i = 0; i < kNumMessages; ++i) {
    const MessageDef& m = kMessages[i];
    EXPECT_EQ(m.signals[m.counter].start + 4, m.dlc * 8);
    for (int s = 0; s < m.n_signals; ++s) EXPECT_LE(m.signals[s].start + m.signals[s].length, m.dlc * 8);
  }
}

namespace {
/// A port that keeps the frames sent (the command path of NodeBus; nothing is received).
class CapturePort final : public Port {
 public:
  Io send(const Frame& f, int) override {
    if (n < 8) out[n++] = f;
    return Io::kOk;
  }
  Io recv(Frame&, int, std::uint64_t*) override { return Io::kTimeout; }
  bool link_up() const override { return true; }
  std::uint64_t now_us() const override { return 0U; }
  void sleep_us(int) override {}
  Frame out[8];
  int n = 0;
};
bool is_command_of(const MessageDef& m, Node node) {
  return node_of(m.id) == static_cast<std::uint8_t>(node) && group_of(m.id) == kRxCommand;
}
}  // namespace

// NodeBus's command path (stage() per signal, flush() in the loop's write phase) sends for
// every command message of the node, in table order, the frame encode() makes of the values
// staged in the period with the period's counter: 0 where nothing (or a refused value) was
// staged, bytes outside the fields 0.
TEST(CanCodec, StagedCommandFramesAreTheEncodedOnes) {
  const Node nodes[4] = {Node::kRobot, Node::kWing, Node::kUuv, Node::kFixture};
  std::uint32_t x = 12345U;  // LCG: the same values on host and target
  for (const Node node : nodes) {
    CapturePort port;
    NodeBusConfig cfg;
    cfg.node = node;
    NodeBus bus(port, cfg);
    for (std::uint32_t k = 0; k < 48U; ++k) {
      std::int32_t want[8][kMaxSignals] = {};
      for (const MessageDef& m : kMessages) {
        if (!is_command_of(m, node)) continue;
        const int c = msg_of(m.id) - kMsgCommand0;
        for (int s = 0; s < m.n_signals; ++s) {
          if (s == m.counter) continue;
          const SignalDef& sd = m.signals[s];
          x = x * 1664525U + 1013904223U;
          const std::uint32_t pick = x >> 28U;
          if (pick < 2U) continue;  // not staged
          const std::uint32_t span = static_cast<std::uint32_t>(sd.max_raw) - static_cast<std::uint32_t>(sd.min_raw);
          std::int32_t v;
          if (pick == 2U) {
            v = sd.min_raw;
          } else if (pick == 3U) {
            v = sd.max_raw;
          } else if (pick == 4U) {
            v = sd.max_raw + 1;  // refused
          } else if (pick == 5U) {
            v = sd.min_raw - 1;  // refused (the N/A value where min_raw is one above it)
          } else {
            v = static_cast<std::int32_t>(static_cast<std::uint32_t>(sd.min_raw) + (x >> 4U) % (span + 1U));
          }
          const hal::Status st = bus.stage(msg_of(m.id), s, v);
          if (pick == 4U || pick == 5U) {
            EXPECT_TRUE(st == hal::Status::kInvalid);
          } else {
            EXPECT_TRUE(st == hal::Status::kOk);
            want[c][s] = v;
          }
        }
      }
      port.n = 0;
      EXPECT_TRUE(bus.flush(k) == hal::Status::kOk);
      int j = 0;
      for (const MessageDef& m : kMessages) {
        if (!is_command_of(m, node)) continue;
        Frame f;
        EXPECT_TRUE(encode(m, want[msg_of(m.id) - kMsgCommand0], static_cast<std::uint8_t>(k % kCounterModulo), f).ok());
        ASSERT_LT(j, port.n);
        EXPECT_TRUE(port.out[j] == f);
        ++j;
      }
      EXPECT_EQ(port.n, j);
    }
    EXPECT_TRUE(bus.stage(kMsgSensor0, 0, 0) == hal::Status::kFault);  // not a command message
    EXPECT_TRUE(bus.stage(kMsgCommand0, 7, 0) == hal::Status::kFault);  // no such signal
  }
}
