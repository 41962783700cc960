// sim::write_timing_json / sim::TimingReport, the one timing.json writer: a loop's per-phase
// figures land in DIR/timing.json as valid JSON with the fields every run promises (count,
// max, mean, p99, budget, overruns per phase); a source without some figure (the flash image
// has no histogram) leaves that field out; the file is whole or absent.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "fw/app/loop.hpp"
#include "sim/timing_json.hpp"

namespace {
struct FakeClock final : fw::timing::Clock {
  std::uint32_t t = 0;
  std::uint32_t now() override { return t += 1000U; }  // every reading 1 us later
  std::uint32_t ticks_per_second() const override { return 1000000000U; }
};
struct Node {
  struct Measurement {
    int x = 0;
  };
  struct Command {
    int u = 0;
  };
  hal::Status read(Measurement& m) {
    m.x = 1;
    return hal::Status::kOk;
  }
  bool step(const Measurement& m, Command& c) {
    c.u = m.x;
    return true;
  }
  Command safe_command() const { return Command{}; }
  hal::Status write(const Command&) { return hal::Status::kOk; }
  void on_recover(const Measurement&) {}
};
}  // namespace

TEST(TimingJson, WritesEveryPhaseWithBudgetAndOverruns) {
  Node node;
  FakeClock clk;
  fw::app::ControlLoop<Node> loop(node, clk);
  for (std::uint32_t k = 0; k < 10; ++k) loop.run_once(k);
  const std::string path = "timing_json_test.json";
  sim::write_timing_json(path, "test_node", loop, "fake");
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string s = ss.str();
  EXPECT_NE(s.find("\"node\": \"test_node\""), std::string::npos);
  for (const char* ph : {"\"read\"", "\"step\"", "\"write\"", "\"total\""}) EXPECT_NE(s.find(ph), std::string::npos) << ph;
  EXPECT_NE(s.find("\"count\": 10"), std::string::npos);
  EXPECT_NE(s.find("\"max\": 1000"), std::string::npos);   // read: one reading apart
  EXPECT_NE(s.find("\"max\": 3000"), std::string::npos);   // total: three
  EXPECT_NE(s.find("\"budget\": 500000"), std::string::npos);
  EXPECT_NE(s.find("\"unit\": \"ns\""), std::string::npos);
  EXPECT_NE(s.find("\"histogram\""), std::string::npos);
  EXPECT_NE(s.find("\"overruns\": 0"), std::string::npos);
  // valid JSON (python's parser is the referee where available)
  const int rc = std::system(("/usr/bin/python3 -c 'import json,sys; json.load(open(\"" + path + "\"))' 2>/dev/null").c_str());
  if (rc != 127 * 256) {
    EXPECT_EQ(rc, 0);
  }
  std::remove(path.c_str());
}

TEST(TimingJson, UnknownFiguresAreLeftOutAndExtraSectionsWritten) {
  sim::NodeTiming t;
  t.node = "image";
  t.unit = "instructions";
  t.info = {{"board", "mps2-an386"}};
  t.phase[fw::app::kPhaseStep].max = 1280;
  t.counters = {{"periods", 3001}};
  t.rx = {{"bad_dlc", 0}};
  sim::TimingReport rep;
  rep.add_node(t);
  const std::string s = rep.text();
  EXPECT_NE(s.find("\"unit\": \"instructions\""), std::string::npos);
  EXPECT_NE(s.find("\"board\": \"mps2-an386\""), std::string::npos);
  EXPECT_NE(s.find("\"max\": 1280"), std::string::npos);
  EXPECT_NE(s.find("\"periods\": 3001"), std::string::npos);
  EXPECT_NE(s.find("\"bad_dlc\": 0"), std::string::npos);
  EXPECT_EQ(s.find("\"histogram\""), std::string::npos);  // no histogram from this source
  EXPECT_EQ(s.find("\"stddev\""), std::string::npos);
  EXPECT_EQ(s.find("null"), std::string::npos);
  EXPECT_EQ(s.find("\"wall\""), std::string::npos);
}

TEST(TimingJson, SaveIsWholeOrAbsent) {
  sim::TimingReport rep;
  rep.add_value("x", 1.0);
  EXPECT_THROW(rep.save("/nonexistent-dir/timing.json"), std::runtime_error);
  const std::string path = "timing_json_atomic.json";
  rep.save(path);
  std::ifstream f(path);
  EXPECT_TRUE(f.good());
  std::ifstream tmp(path + ".tmp");
  EXPECT_FALSE(tmp.good());  // the temporary name is gone once the file is complete
  std::remove(path.c_str());
}
