// Host-side pieces of the CAN HIL that need no bus: fault spec + injector, can.log format,
// the plant-side encode of unencodable values, the trace merge.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hal/can/codec.hpp"
#include "sim/can/canlog.hpp"
#include "sim/can/fault.hpp"
#include "sim/can/runtime.hpp"

using namespace sim::can;
using hal::can::Frame;

namespace {
std::vector<Frame> sensor_frames(std::uint32_t k) {
  const auto& m = *hal::can::find_message(hal::can::make_id(hal::can::Node::kFixture, hal::can::kMsgSensor0));
  Frame f;
  const std::int32_t raw[3] = {static_cast<std::int32_t>(k), 1, 0};
  hal::can::encode(m, raw, static_cast<std::uint8_t>(k % 16U), f);
  return {f};
}
std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
}  // namespace

TEST(CanFault, ParsesEverySpecAndRejectsJunk) {
  const FaultSpec s = FaultSpec::parse("drop=0.01,burst=100:5,dup=0.5,dlc=7,seed=3");
  EXPECT_DOUBLE_EQ(s.drop, 0.01);
  EXPECT_EQ(s.burst.start, 100);
  EXPECT_EQ(s.burst.len, 5);
  EXPECT_EQ(s.dlc.len, 10);
  EXPECT_EQ(s.seed, 3U);
  EXPECT_TRUE(s.any());
  EXPECT_FALSE(FaultSpec::parse("").any());
  EXPECT_THROW(FaultSpec::parse("bogus=1"), std::runtime_error);
  EXPECT_THROW(FaultSpec::parse("drop=2"), std::runtime_error);
  EXPECT_THROW(FaultSpec::parse("burst=-1"), std::runtime_error);
}

TEST(CanFault, WindowedFaultsHitOnlyTheirWindowAndAreDeterministic) {
  FaultInjector inj(FaultSpec::parse("burst=5:2"));
  std::vector<Frame> out;
  for (std::uint32_t k = 0; k < 10; ++k) {
    inj.apply(k, sensor_frames(k), out);
    EXPECT_EQ(out.size(), (k == 5 || k == 6) ? 0U : 1U) << k;
  }
  FaultInjector a(FaultSpec::parse("drop=0.3,seed=7")), b(FaultSpec::parse("drop=0.3,seed=7"));
  int dropped = 0;
  for (std::uint32_t k = 0; k < 1000; ++k) {
    std::vector<Frame> oa, ob;
    a.apply(k, sensor_frames(k), oa);
    b.apply(k, sensor_frames(k), ob);
    EXPECT_EQ(oa.size(), ob.size());
    dropped += oa.empty();
  }
  EXPECT_GT(dropped, 250);
  EXPECT_LT(dropped, 350);
}

TEST(CanFault, CorruptionsAreWhatTheCodecRejects) {
  hal::can::Decoder dec(hal::can::Node::kFixture, hal::can::kRxSensor);
  auto first_error = [&](const char* spec) {
    FaultInjector inj(FaultSpec::parse(spec));
    dec.reset();
    std::vector<Frame> out;
    hal::can::Error e = hal::can::Error::kOk;
    for (std::uint32_t k = 0; k < 8; ++k) {
      inj.apply(k, sensor_frames(k), out);
      for (const Frame& f : out) {
        hal::can::Decoded d;
        const auto r = dec.decode(f, d);
        if (!r.ok() && e == hal::can::Error::kOk) e = r.error;
      }
    }
    return e;
  };
  EXPECT_EQ(first_error("dlc=4:1"), hal::can::Error::kWrongDlc);
  EXPECT_EQ(first_error("unknown=4:1"), hal::can::Error::kUnknownId);
  EXPECT_EQ(first_error("stale=4:1"), hal::can::Error::kStaleCounter);
  EXPECT_EQ(first_error("range=4:1"), hal::can::Error::kOutOfRange);
  EXPECT_EQ(first_error("nan=4:1"), hal::can::Error::kNotAvailable);
  EXPECT_EQ(first_error("dup=1"), hal::can::Error::kStaleCounter);
  EXPECT_EQ(first_error("burst=4:2"), hal::can::Error::kSkippedCounter);
}

TEST(CanLog, CandumpLogFormat) {
  const std::string p = ::testing::TempDir() + "/can_test.log";
  {
    CanLog log;
    ASSERT_TRUE(log.open(p, "vcan0"));
    Frame f;
    f.id = 0x21;
    f.dlc = 3;
    f.data[0] = 0xDE;
    f.data[1] = 0xAD;
    f.data[2] = 0x01;
    log.write(1234567, f);
  }
  EXPECT_EQ(slurp(p), "(0000000001.234567) vcan0 021#DEAD01\n");
}

// The hand-formatted line is exactly the printf line candump -l writes, for simulated
// (small) and wall-clock (epoch, more than 10 digits of seconds) timestamps, every DLC.
TEST(CanLog, LineEqualsPrintfFormat) {
  const std::string p = ::testing::TempDir() + "/can_fmt.log";
  std::string want;
  {
    CanLog log;
    ASSERT_TRUE(log.open(p, "vcan12"));
    std::uint64_t x = 88172645463325252ULL;
    for (int i = 0; i < 2000; ++i) {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      Frame f;
      f.id = static_cast<std::uint32_t>(x & 0x7FFU);
      f.dlc = static_cast<std::uint8_t>((x >> 11) % 9U);
      for (int b = 0; b < 8; ++b) f.data[b] = static_cast<std::uint8_t>(x >> (16 + 5 * b));
      const std::uint64_t t = i % 3 == 0 ? x % 1000000000ULL : (i % 3 == 1 ? 1781000000000000ULL + x % 1000000ULL : x);
      log.write(t, f);
      char b[128];
      int n = std::snprintf(b, sizeof b, "(%010llu.%06llu) %s %03X#", static_cast<unsigned long long>(t / 1000000ULL),
                            static_cast<unsigned long long>(t % 1000000ULL), "vcan12", f.id & 0x7FFU);
      for (int k = 0; k < f.dlc; ++k) n += std::snprintf(b + n, sizeof b - static_cast<std::size_t>(n), "%02X", f.data[k]);
      want += std::string(b, static_cast<std::size_t>(n)) + "\n";
    }
  }
  EXPECT_EQ(slurp(p), want);
}

TEST(CanPlant, UnencodableSensorValuesTravelAsNotAvailable) {
  const auto& m = *hal::can::find_message(hal::can::make_id(hal::can::Node::kUuv, hal::can::kMsgSensor0 + 1));
  const std::int32_t raw[4] = {100, 9000000 /* 90 rad/s: beyond the DBC range */, 15, 0};
  Frame f;
  EXPECT_EQ(encode_sensor(m, raw, 3, f), 1);
  hal::can::Decoder dec(hal::can::Node::kUuv, hal::can::kRxSensor);
  hal::can::Decoded d;
  const auto r = dec.decode(f, d);
  EXPECT_EQ(r.error, hal::can::Error::kNotAvailable);
  EXPECT_EQ(r.signal, 1);
}

TEST(CanMerge, JoinsPlantAndNodeColumnsOnPeriodInTraceOrder) {
  const std::string dir = ::testing::TempDir() + "/can_merge";
  std::filesystem::create_directories(dir);
  {
    std::ofstream p(dir + "/plant.csv");
    p << "k,t,x\n0,0,1.5\n1,0.001,2.5\n2,0.002,3.5\n";
    std::ofstream n(dir + "/node.csv");
    n << "k,u,safe\n0,10,1\n2,30,0\n";
  }
  CanScenario sc;
  sc.trace_columns = {"t", "u", "x", "safe"};
  std::string err;
  ASSERT_TRUE(merge_trace(dir, sc, CanArgs{}, &err)) << err;
  EXPECT_EQ(slurp(dir + "/trace.csv"), "t,u,x,safe\n0,10,1.5,1\n0.001,nan,2.5,nan\n0.002,30,3.5,0\n");
  sc.trace_columns = {"t", "nope"};
  EXPECT_FALSE(merge_trace(dir, sc, CanArgs{}, &err));
}
