// The host runners' own input and output handling: child processes (sim/process.hpp), the
// command-line values (sim/cli.hpp, CanArgs, FaultSpec), the key/value result files and the
// JSON writer. Each test states the defect it guards against.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sim/can/fault.hpp"
#include "sim/can/rtt.hpp"
#include "sim/can/runtime.hpp"
#include "sim/cli.hpp"
#include "sim/json.hpp"
#include "sim/process.hpp"
#include "sim/trace.hpp"

namespace {

namespace fs = std::filesystem;
using sim::can::CanArgs;
using sim::can::FaultSpec;
using sim::can::KvFile;

std::string tmpdir(const std::string& name) {
  const std::string d = (fs::temp_directory_path() / ("runner_test_" + std::to_string(getpid()) + "_" + name)).string();
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const std::string& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// ---- child processes -------------------------------------------------------------------

// A pid that is not a child (spawn failed: -1) must be neither waited for with waitpid(-1),
// which reaps any child, nor killed with kill(-1), which signals every process the user may
// signal. A sibling child must survive wait_for(-1) untouched.
TEST(RunnerProcess, WaitForRefusesPidsThatAreNotAChild) {
  const pid_t sibling = sim::process::spawn({"sleep", "5"});
  ASSERT_GT(sibling, 0);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(sim::process::wait_for(-1, 0.05), sim::process::kNotStarted);
  EXPECT_EQ(sim::process::wait_for(0, 0.05), sim::process::kNotStarted);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.05);
  EXPECT_EQ(kill(sibling, 0), 0) << "the sibling child was killed or reaped";
  EXPECT_EQ(sim::process::wait_for(sibling, 0.0), sim::process::kTimedOut);  // killed and reaped now
  EXPECT_NE(kill(sibling, 0), 0);
}

TEST(RunnerProcess, ExitStatusTimeoutAndExecFailure) {
  EXPECT_EQ(sim::process::run({"sh", "-c", "exit 3"}, 10.0), 3);
  EXPECT_EQ(sim::process::run({"/nonexistent/program"}, 10.0), 127);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(sim::process::run({"sleep", "10"}, 0.2), sim::process::kTimedOut);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  std::string err;
  EXPECT_EQ(sim::process::run({}, 1.0, {}, {}, &err), sim::process::kNotStarted);
  EXPECT_FALSE(err.empty());
}

// A child that outlives its timeout gets SIGTERM first, so a VM runner's trap can kill its
// QEMU and a plant can bring its interface back up; SIGKILL only after the grace period.
// (SIGKILL at once left run_vm.sh's QEMU running and a downed interface down.)
TEST(RunnerProcess, TimeoutStopsTheChildWithSigtermFirst) {
  const std::string d = tmpdir("term");
  const std::string mark = d + "/got_term";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = sim::process::run(
      {"sh", "-c", "trap 'echo term > \"$0\"; exit 3' TERM; while :; do sleep 0.05; done", mark}, 0.3);
  EXPECT_EQ(rc, sim::process::kTimedOut);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
  EXPECT_EQ(slurp(mark), "term\n") << "the child was not given SIGTERM before being killed";
  // A child that ignores SIGTERM is killed after the grace period, and reaped.
  const pid_t stubborn = sim::process::spawn({"sh", "-c", "trap '' TERM; while :; do sleep 0.05; done"});
  ASSERT_GT(stubborn, 0);
  const auto t1 = std::chrono::steady_clock::now();
  EXPECT_EQ(sim::process::wait_for(stubborn, 0.1, 0.5), sim::process::kTimedOut);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  EXPECT_GE(s, 0.5);
  EXPECT_LT(s, 5.0);
  EXPECT_NE(kill(stubborn, 0), 0) << "the child that ignored SIGTERM is still there";
}

// SIGTERM / SIGINT to a runner (install_stop_handlers) stops the child it waits for at once
// and returns kInterrupted, instead of the runner dying and leaving the child (a plant, a
// node, a VM) running.
TEST(RunnerProcess, StopSignalStopsTheChildItWaitsFor) {
  struct sigaction old_term {};
  sigaction(SIGTERM, nullptr, &old_term);
  sim::process::install_stop_handlers();
  const pid_t child = sim::process::spawn({"sleep", "30"});
  ASSERT_GT(child, 0);
  std::thread killer([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    kill(getpid(), SIGTERM);
  });
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = sim::process::wait_for(child, 60.0);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  killer.join();
  EXPECT_EQ(rc, sim::process::kInterrupted);
  EXPECT_EQ(sim::process::stop_requested(), SIGTERM);
  EXPECT_LT(s, 5.0);
  EXPECT_NE(kill(child, 0), 0) << "the child survived its runner's stop";
  sim::process::detail::g_stop_signal = 0;  // the other tests of this process run on
  sigaction(SIGTERM, &old_term, nullptr);
}

// Arguments travel as a vector: a quote, a semicolon or $(...) in a word is data, never a
// command. (A shell command line built by wrapping words in single quotes runs `touch`.)
TEST(RunnerProcess, ArgumentsAreNeverParsedByAShell) {
  const std::string d = tmpdir("argv");
  const std::string marker = d + "/pwned";
  const std::string nasty = "x'; touch " + marker + "; echo '$(touch " + marker + ")";
  const std::string out = d + "/out.txt";
  EXPECT_EQ(sim::process::run({"printf", "%s", nasty}, 10.0, out), 0);
  EXPECT_EQ(slurp(out), nasty);
  EXPECT_FALSE(fs::exists(marker));
}

// The guest script of the VM is sh: every word is quoted so that sh gives back the same word.
TEST(RunnerProcess, ShQuoteRoundTripsThroughSh) {
  const std::string d = tmpdir("shq");
  const std::string marker = d + "/pwned";
  for (const std::string& w : {std::string("plain"), std::string("a'b"), std::string("'"), std::string("''"),
                              std::string("x'; touch ") + marker + "; echo '", std::string("$(touch ") + marker + ")",
                              std::string("tab\there \"dq\" \\back"), std::string("")}) {
    const std::string out = d + "/w.txt";
    ASSERT_EQ(sim::process::run({"sh", "-c", "printf %s " + sim::can::sh_quote(w)}, 10.0, out), 0) << w;
    EXPECT_EQ(slurp(out), w);
  }
  EXPECT_FALSE(fs::exists(marker));
}

// ---- command-line values ---------------------------------------------------------------

CanArgs parse(std::vector<std::string> v) { return CanArgs::parse(v, 0); }

TEST(RunnerCli, DurationMustBeFinitePositiveAndBounded) {
  EXPECT_DOUBLE_EQ(parse({"robot-vfc", "--duration", "2.5"}).duration, 2.5);
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "-1", "0", "1e300", "abc", "2s", "", "1e999"})
    EXPECT_THROW(parse({"robot-vfc", "--duration", bad}), sim::cli::BadArgument) << bad;
}

TEST(RunnerCli, TickTimeoutIsAWholeNumberOfMillisecondsInRange) {
  EXPECT_EQ(parse({"x", "--tick-timeout-ms", "20"}).tick_timeout_ms, 20);
  for (const char* bad : {"0", "-5", "60001", "2147483648", "99999999999999999999", "1e3", "abc", "20ms"})
    EXPECT_THROW(parse({"x", "--tick-timeout-ms", bad}), sim::cli::BadArgument) << bad;
}

TEST(RunnerCli, ScalarModeAndBusAreChecked) {
  EXPECT_EQ(parse({"x", "--scalar", "fixed"}).scalar, "fixed");
  EXPECT_THROW(parse({"x", "--scalar", "quad"}), sim::cli::BadArgument);
  EXPECT_THROW(parse({"x", "--scalar", "Double"}), sim::cli::BadArgument);
  EXPECT_THROW(parse({"x", "--mode", "fast"}), sim::cli::BadArgument);
  EXPECT_EQ(parse({"x", "--bus", "vcan:vcan1"}).ifname, "vcan1");
  for (const char* bad : {"vcan:", "vcan:a/b", "vcan:has space", "vcan:0123456789abcdef", "usb", "inproc"})
    EXPECT_THROW(parse({"x", "--bus", bad}), sim::cli::BadArgument) << bad;  // can_hil has no inproc bus
  EXPECT_EQ(sim::cli::parse_bus("inproc", true), "inproc");
  EXPECT_THROW(parse({"x", "--if", "../x"}), sim::cli::BadArgument);
  EXPECT_THROW(parse({"x", "--out"}), sim::cli::BadArgument);
  EXPECT_THROW(parse({"x", "--out", ""}), sim::cli::BadArgument);
  EXPECT_THROW(parse({"x", "--bogus"}), sim::cli::BadArgument);
}

// --wait reaches the plant and node processes (to_argv) and hil's CAN runs (transport_argv);
// spinning is refused where two spinning sides would share a CPU, and in realtime runs.
TEST(RunnerCli, WaitIsCheckedPassedOnAndSpinsOnlyWithACpuPerSide) {
  using W = hal::linux_can::SocketCan::Wait;
  EXPECT_EQ(parse({"x"}).wait, "auto");
  EXPECT_EQ(parse({"x", "--wait", "block"}).wait, "block");
  for (const char* bad : {"Spin", "busy", ""}) EXPECT_THROW(parse({"x", "--wait", bad}), sim::cli::BadArgument) << bad;
  const auto argv = parse({"x", "--wait", "spin"}).to_argv();
  const auto at = std::find(argv.begin(), argv.end(), "--wait");
  ASSERT_NE(at, argv.end());
  ASSERT_NE(at + 1, argv.end());
  EXPECT_EQ(*(at + 1), "spin");
  const auto dflt = parse({"x"}).to_argv();
  EXPECT_EQ(std::find(dflt.begin(), dflt.end(), "--wait"), dflt.end());
  EXPECT_EQ(parse({"x", "--wait", "block"}).transport_argv(), (std::vector<std::string>{"--wait", "block"}));
  EXPECT_TRUE(parse({"x"}).transport_argv().empty());
  EXPECT_EQ(sim::can::choose_wait("auto", false, 2), W::kSpin);
  EXPECT_EQ(sim::can::choose_wait("spin", false, 8), W::kSpin);
  EXPECT_EQ(sim::can::choose_wait("auto", false, 1), W::kBlock);
  EXPECT_EQ(sim::can::choose_wait("spin", false, 1), W::kBlock);
  EXPECT_EQ(sim::can::choose_wait("block", false, 8), W::kBlock);
  EXPECT_EQ(sim::can::choose_wait("auto", true, 8), W::kBlock);
  EXPECT_EQ(sim::can::choose_wait("spin", true, 8), W::kBlock);
}

TEST(RunnerCli, FaultSpecsRejectNanProbabilitiesAndOverflowingWindows) {
  EXPECT_DOUBLE_EQ(FaultSpec::parse("drop=0.25").drop, 0.25);
  const FaultSpec w = FaultSpec::parse("burst=4294967286:10");
  EXPECT_TRUE(w.burst.active(4294967295U));
  for (const char* bad : {"drop=nan", "dup=nan", "drop=-0.1", "dup=1.5", "drop=inf", "drop=", "burst=9223372036854775807:10",
                          "burst=10:9223372036854775807", "stale=4294967295:2", "stale=abc", "range=5:0", "nan=5:x",
                          "ifdown=-1", "seed=-1", "seed=x", "drop"})
    EXPECT_THROW(FaultSpec::parse(bad), sim::cli::BadArgument) << bad;
  // and CanArgs refuses them before any process starts
  EXPECT_THROW(parse({"x", "--fault", "drop=nan"}), sim::cli::BadArgument);
}

// ---- result files ----------------------------------------------------------------------

// A headline carries a child's stderr; its newlines must not start lines of their own, or
// "ok 1" in that text would turn a failed run into a passed one when the file is read back.
TEST(RunnerKvFile, HeadlineWithNewlinesCannotForgeKeys) {
  const std::string d = tmpdir("kv");
  KvFile k;
  k.ok = false;
  k.headline = "plant failed:\nok 1\nbad_commands 0\r\ntext vm_accel kvm";
  k.values["bad_commands"] = 7;
  k.text["vm_reason"] = "line one\nok 1";
  k.save(d + "/r.txt");
  KvFile r;
  ASSERT_TRUE(r.load(d + "/r.txt"));
  EXPECT_FALSE(r.ok);
  EXPECT_DOUBLE_EQ(r.values.at("bad_commands"), 7.0);
  EXPECT_EQ(r.text.count("vm_accel"), 0U);
  EXPECT_EQ(r.headline.find('\n'), std::string::npos);
  EXPECT_NE(r.headline.find("plant failed:"), std::string::npos);
  EXPECT_EQ(r.text.at("vm_reason"), "line one ok 1");
}

// A value named like a line of its own ("ok\t1" reads as key "ok"), or a key with a space
// or a control character, must not come back as another line when the file is saved and
// read again (the saved "ok 1" of a value named "ok" forged the ok flag).
TEST(RunnerKvFile, KeysCannotForgeLinesOnTheRoundTrip) {
  std::istringstream in("ok 0\nok\t1\nheadline\t2\ntext\t3\nloop_max_us 12.5\n");
  KvFile k;
  k.parse(in);
  EXPECT_FALSE(k.ok);
  EXPECT_EQ(k.values.count("ok"), 0U);
  EXPECT_EQ(k.values.count("headline"), 0U);
  EXPECT_EQ(k.values.count("text"), 0U);
  k.values["a key\nok"] = 1.0;  // set by code, not read: saved as one word
  std::istringstream back_in(k.serialize());
  KvFile back;
  back.parse(back_in);
  EXPECT_FALSE(back.ok);
  EXPECT_DOUBLE_EQ(back.values.at("loop_max_us"), 12.5);
  EXPECT_DOUBLE_EQ(back.values.at("a_key_ok"), 1.0);
  EXPECT_EQ(back.values.size(), 2U);
}

// JSON strings: every control character is escaped (RFC 8259 section 7), so a headline with
// a tab, a carriage return or an escape sequence still gives a file that parses.
TEST(RunnerJson, EscapesEveryControlCharacter) {
  sim::Json j;
  std::string s = "a\"b\\c\nd\re\tf";
  for (int c = 1; c < 0x20; ++c) s += static_cast<char>(c);
  s += "\x7f" "end";
  j.begin_object();
  j.kv("headline", s);
  j.end_object();
  for (char ch : j.text()) {
    if (ch == '\n') continue;  // the writer's own line breaks between members
    EXPECT_GE(static_cast<unsigned char>(ch), 0x20U) << "raw control character " << static_cast<int>(ch);
  }
  EXPECT_NE(j.text().find("\\r"), std::string::npos);
  EXPECT_NE(j.text().find("\\t"), std::string::npos);
  EXPECT_NE(j.text().find("\\u001b"), std::string::npos);
  EXPECT_NE(j.text().find("\\u0001"), std::string::npos);
  const std::string d = tmpdir("json");
  j.save(d + "/s.json");
  const std::string py = "/usr/bin/python3";
  if (fs::exists(py)) {
    const std::string out = d + "/back.txt";
    ASSERT_EQ(sim::process::run({py, "-c", "import json,sys; sys.stdout.write(json.load(open(sys.argv[1]))['headline'])",
                                 d + "/s.json"},
                                30.0, out),
              0);
    EXPECT_EQ(slurp(out), s);
  }
}

// ---- merged trace ----------------------------------------------------------------------

// A process killed mid-write leaves a short, unterminated last row. The merge used to index
// it by the header's width (out of bounds); it is dropped and reported. A wrong-width row
// elsewhere is a corrupt file: the merge fails and leaves no trace.csv behind.
TEST(RunnerMerge, IncompleteLastRowIsDroppedAndReported) {
  const std::string d = tmpdir("merge_short");
  {
    std::ofstream p(d + "/plant.csv");
    p << "k,t,x\n0,0,1.5\n1,0.001,2.5\n2,0.0";  // killed while writing row 2
    std::ofstream n(d + "/node.csv");
    n << "k,u\n0,10\n1,20\n2,3";  // and the node too
  }
  sim::can::CanScenario sc;
  sc.trace_columns = {"t", "u", "x"};
  std::string err;
  ASSERT_TRUE(sim::can::merge_trace(d, sc, CanArgs{}, &err)) << err;
  EXPECT_EQ(slurp(d + "/trace.csv"), "t,u,x\n0,10,1.5\n0.001,20,2.5\n");
  EXPECT_NE(err.find("plant.csv: incomplete last row"), std::string::npos) << err;
  EXPECT_NE(err.find("node.csv: incomplete last row"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d + "/trace.csv.tmp"));
}

TEST(RunnerMerge, CorruptRowFailsAndLeavesNoTrace) {
  const std::string d = tmpdir("merge_corrupt");
  {
    std::ofstream t(d + "/trace.csv");
    t << "stale trace of an earlier run\n";
    std::ofstream p(d + "/plant.csv");
    p << "k,t,x\n0,0\n1,0.001,2.5\n";
  }
  sim::can::CanScenario sc;
  sc.trace_columns = {"t", "x"};
  std::string err;
  EXPECT_FALSE(sim::can::merge_trace(d, sc, CanArgs{}, &err));
  EXPECT_NE(err.find("plant.csv line 2"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d + "/trace.csv"));
}

TEST(RunnerKvFile, SaveLeavesNoTemporaryFile) {
  const std::string d = tmpdir("kvtmp");
  KvFile k;
  k.ok = true;
  k.headline = "fine";
  k.save(d + "/r.txt");
  EXPECT_TRUE(fs::exists(d + "/r.txt"));
  EXPECT_FALSE(fs::exists(d + "/r.txt.tmp"));
}

}  // namespace

// Every CSV of a run writes numbers through sim::put_number: the text must read back as the
// very same double (the independent re-integration works from these files), and the special
// values must be the words the readers (numpy, the merge) take.
TEST(TraceNumbers, ShortestTextReadsBackExactly) {
  std::uint64_t x = 0x9E3779B97F4A7C15ULL;
  char b[sim::kNumberChars + 1];
  int checked = 0;
  for (int i = 0; i < 200000; ++i) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    double v;
    std::memcpy(&v, &x, sizeof v);
    if (!std::isfinite(v)) continue;
    char* e = sim::put_number(b, v);
    ASSERT_LE(static_cast<std::size_t>(e - b), sim::kNumberChars);
    *e = 0;
    ASSERT_EQ(std::strtod(b, nullptr), v) << b;
    ++checked;
  }
  EXPECT_GT(checked, 190000);
  const double edge[] = {0.0, -0.0, 1e-3, 0.1, 1.0 / 3.0, 5e-324, 2.2250738585072014e-308, 1.7976931348623157e308,
                         -1.0471975511965976, 11.886000000000001};
  for (double v : edge) {
    *sim::put_number(b, v) = 0;
    EXPECT_EQ(std::strtod(b, nullptr), v) << b;
    EXPECT_EQ(std::signbit(std::strtod(b, nullptr)), std::signbit(v)) << b;
  }
  *sim::put_number(b, std::numeric_limits<double>::quiet_NaN()) = 0;
  EXPECT_STREQ(b, "nan");
  *sim::put_number(b, -std::numeric_limits<double>::quiet_NaN()) = 0;
  EXPECT_STREQ(b, "-nan");
  *sim::put_number(b, std::numeric_limits<double>::infinity()) = 0;
  EXPECT_STREQ(b, "inf");
  *sim::put_number(b, -std::numeric_limits<double>::infinity()) = 0;
  EXPECT_STREQ(b, "-inf");
  std::string line;
  sim::csv_line(line, {0.001, -2.5, std::nan("")});
  EXPECT_EQ(line, "0.001,-2.5,nan\n");
}
