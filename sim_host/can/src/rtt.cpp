// can_hil rtt: the raw round trip of one lockstep period's frames on a SocketCAN interface,
// without plant, node, codec, CSV or logs: the floor a CAN run's period cannot go below on
// this machine. Two processes on the same SocketCan port class the runs use:
//   "plant" sends the period's plant -> node frames of the system (its sensor frames and the
//           SYNC, real ids and DLCs, zero payload; in one sendmmsg, as the plant sends them)
//           and waits for the node's command frames;
//   "node"  (a forked child, receive filter of the node like can_hil node) waits for the SYNC,
//           then sends the command frames.
// Both run under the lockstep runs' scheduling and receive wait (lockstep_scheduling; --wait
// as for a run, default auto).
// Printed: one key/value line per figure (us per period: wall mean / p50 / p99 / max; CPU
// user and system time of each process per period; context switches per period), also
// written to --out FILE when given.
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "hal/can/node_bus.hpp"
#include "hal/can/protocol.hpp"
#include "hal/linux/socketcan.hpp"
#include "sim/can/rtt.hpp"
#include "sim/cli.hpp"

namespace sim::can {
namespace {

struct Pattern {
  std::vector<hal::can::Frame> out;   ///< plant -> node per period, SYNC last
  std::vector<std::uint32_t> back;    ///< node -> plant command ids per period
  hal::can::Node node = hal::can::Node::kFixture;
};

bool node_of(const std::string& s, hal::can::Node& n) {
  if (s == "robot") n = hal::can::Node::kRobot;
  else if (s == "wing") n = hal::can::Node::kWing;
  else if (s == "uuv") n = hal::can::Node::kUuv;
  else if (s == "fixture") n = hal::can::Node::kFixture;
  else return false;
  return true;
}

/// The per-period frames of the node's messages: every message of the node whose cycle is the
/// node's period (the SYNC's cycle), split by direction (the SYNC's sender is the plant).
Pattern pattern_of(hal::can::Node n) {
  Pattern p;
  p.node = n;
  const hal::can::MessageDef* sync = hal::can::find_message(hal::can::make_id(n, hal::can::kMsgSync));
  hal::can::Frame sync_frame{};
  for (const auto& m : hal::can::kMessages) {
    if ((m.id >> 5U) != static_cast<unsigned>(n) || m.cycle_us != sync->cycle_us) continue;
    hal::can::Frame f{};
    f.id = m.id;
    f.dlc = m.dlc;
    if (&m == sync) sync_frame = f;
    else if (std::strcmp(m.sender, sync->sender) == 0) p.out.push_back(f);
    else p.back.push_back(m.id);
  }
  p.out.push_back(sync_frame);
  return p;
}

double us_of(const timeval& t) { return 1e6 * static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec); }

int echo_node(const std::string& ifname, const Pattern& p, long periods, int ready_fd, hal::linux_can::SocketCan::Wait wait) {
  hal::linux_can::SocketCan port;
  port.set_wait(wait);
  const hal::linux_can::Filter flt{hal::can::NodeBus::rx_id(p.node), hal::can::NodeBus::kRxMask};
  if (!port.open(ifname, &flt, 1)) {
    std::fprintf(stderr, "can_hil rtt (node): %s\n", port.error().c_str());
    return 1;
  }
  const char c = 1;
  if (::write(ready_fd, &c, 1) != 1) return 1;
  ::close(ready_fd);
  const std::uint32_t sync_id = p.out.back().id;
  hal::can::Frame f{};
  for (long k = 0; k < periods; ++k) {
    do {
      if (port.recv(f, 2000000) != hal::can::Io::kOk) return 1;
    } while (f.id != sync_id);
    for (std::uint32_t id : p.back) {
      hal::can::Frame o{};
      o.id = id;
      o.dlc = 8;
      if (port.send(o, 100000) != hal::can::Io::kOk) return 1;
    }
  }
  return 0;  // its CPU figures reach the parent through RUSAGE_CHILDREN
}

}  // namespace

int rtt_main(const std::vector<std::string>& a) {
  std::string ifname = "vcan0", sys = "robot", out, wait_option = "auto";
  long periods = 2000;
  for (std::size_t i = 1; i < a.size(); ++i) {
    const std::string& w = a[i];
    auto value = [&]() -> const std::string& {
      if (i + 1 >= a.size()) throw cli::BadArgument(w + ": needs a value");
      return a[++i];
    };
    if (w == "--if") ifname = value();
    else if (w == "--system") sys = value();
    else if (w == "--periods") periods = static_cast<long>(cli::parse_integer(w, value(), 1, 10000000));
    else if (w == "--out") out = value();
    else if (w == "--wait") wait_option = cli::parse_wait(value());
    else throw cli::BadArgument("rtt: unknown option " + w +
                                " (--if IF --system robot|wing|uuv|fixture --periods N --wait auto|block|spin --out FILE)");
  }
  hal::can::Node node{};
  if (!node_of(sys, node)) throw cli::BadArgument("rtt: --system " + sys + ": expected robot, wing, uuv or fixture");
  if (!hal::linux_can::SocketCan::is_can_interface(ifname)) throw cli::BadArgument("rtt: --if " + ifname + ": not a CAN interface");
  const Pattern p = pattern_of(node);
  int fds[2];
  if (::pipe(fds) != 0) return 1;
  const pid_t child = ::fork();
  if (child < 0) return 1;
  if (child == 0) {
    ::close(fds[0]);
    ::_exit(echo_node(ifname, p, periods, fds[1], lockstep_scheduling(false, wait_option, Side::kNode)));
  }
  const auto wait = lockstep_scheduling(false, wait_option, Side::kPlant);  // after the fork: see Side
  ::close(fds[1]);
  char c = 0;
  const bool ready = ::read(fds[0], &c, 1) == 1;
  ::close(fds[0]);
  hal::linux_can::SocketCan port;
  port.set_wait(wait);
  std::vector<hal::linux_can::Filter> flt;
  for (std::uint32_t id : p.back) flt.push_back({id, 0x7FFU});
  bool ok = ready && port.open(ifname, flt.data(), static_cast<int>(flt.size()));
  if (!ok) std::fprintf(stderr, "can_hil rtt: %s\n", ready ? port.error().c_str() : "the echo node did not start");
  std::vector<double> wall;
  wall.reserve(static_cast<std::size_t>(periods));
  rusage r0{}, r1{};
  ::getrusage(RUSAGE_SELF, &r0);
  const auto t_all = std::chrono::steady_clock::now();
  for (long k = 0; ok && k < periods; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    int sent = 0;  // one sendmmsg, as the plant sends a period's frames (PlantBus::send_all)
    ok = ok && port.send_many(p.out.data(), static_cast<int>(p.out.size()), 100000, &sent) == hal::can::Io::kOk;
    hal::can::Frame f{};
    for (std::size_t got = 0; ok && got < p.back.size();) {
      ok = port.recv(f, 2000000) == hal::can::Io::kOk;
      if (ok && std::find(p.back.begin(), p.back.end(), f.id) != p.back.end()) ++got;
    }
    wall.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  const double all_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();
  ::getrusage(RUSAGE_SELF, &r1);
  int st = 0;
  ::waitpid(child, &st, 0);
  ok = ok && WIFEXITED(st) && WEXITSTATUS(st) == 0;
  rusage rc{};
  ::getrusage(RUSAGE_CHILDREN, &rc);
  if (!ok || wall.empty()) {
    std::fprintf(stderr, "can_hil rtt: the round trip failed after %zu periods\n", wall.size());
    return 1;
  }
  std::vector<double> s = wall;
  std::sort(s.begin(), s.end());
  const double n = static_cast<double>(s.size());
  double sum = 0;
  for (double v : s) sum += v;
  auto rank = [&](double q) { return s[std::min(s.size() - 1, static_cast<std::size_t>(q * n))]; };
  char b[1024];
  std::snprintf(b, sizeof b,
                "rtt_system %s\nrtt_if %s\nrtt_periods %ld\nrtt_frames_out %zu\nrtt_frames_back %zu\n"
                "rtt_wall_mean_us %.3f\nrtt_wall_p50_us %.3f\nrtt_wall_p99_us %.3f\nrtt_wall_max_us %.3f\n"
                "rtt_x_realtime %.4f\n"
                "rtt_plant_user_us %.3f\nrtt_plant_sys_us %.3f\nrtt_node_user_us %.3f\nrtt_node_sys_us %.3f\n"
                "rtt_plant_vcsw %.3f\nrtt_node_vcsw %.3f\nrtt_plant_syscalls %.3f\nrtt_spin %d\n",
                sys.c_str(), ifname.c_str(), periods, p.out.size(), p.back.size(), sum / n, rank(0.5), rank(0.99),
                s.back(), 1e-6 * static_cast<double>(sync_period_us(node)) * n / all_s,
                (us_of(r1.ru_utime) - us_of(r0.ru_utime)) / n, (us_of(r1.ru_stime) - us_of(r0.ru_stime)) / n,
                us_of(rc.ru_utime) / n, us_of(rc.ru_stime) / n,
                static_cast<double>(r1.ru_nvcsw - r0.ru_nvcsw) / n, static_cast<double>(rc.ru_nvcsw) / n,
                static_cast<double>(port.syscalls()) / n, wait == hal::linux_can::SocketCan::Wait::kSpin ? 1 : 0);
  std::fputs(b, stdout);
  if (!out.empty()) std::ofstream(out) << b;
  return 0;
}

hal::linux_can::SocketCan::Wait choose_wait(const std::string& option, bool realtime, int cpus) {
  using W = hal::linux_can::SocketCan::Wait;
  if (realtime || option == "block" || cpus < 2) return W::kBlock;
  return W::kSpin;  // auto or spin
}

hal::linux_can::SocketCan::Wait lockstep_scheduling(bool realtime, const std::string& wait_option, Side side) {
  using W = hal::linux_can::SocketCan::Wait;
  if (realtime) return W::kBlock;
  sched_param sp{};
  sp.sched_priority = 0;
  if (sched_setscheduler(0, SCHED_BATCH, &sp) != 0) std::perror("can_hil: SCHED_BATCH");
  // The CPUs this process may run on (both sides of a run start from the same set: neither
  // is pinned before the other is started).
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return W::kBlock;
  const W w = choose_wait(wait_option, false, CPU_COUNT(&set));
  if (w == W::kBlock) {
    if (wait_option == "spin") std::fprintf(stderr, "can_hil: --wait spin needs 2 CPUs, this process has %d: blocking\n", CPU_COUNT(&set));
    return w;
  }
  int nth = side == Side::kPlant ? 0 : 1, cpu = -1;
  for (int c = 0; c < CPU_SETSIZE && cpu < 0; ++c)
    if (CPU_ISSET(static_cast<std::size_t>(c), &set) && nth-- == 0) cpu = c;
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(static_cast<std::size_t>(cpu), &one);
  if (sched_setaffinity(0, sizeof one, &one) != 0) {
    std::perror("can_hil: sched_setaffinity (receive waits block)");
    return W::kBlock;
  }
  return w;
}

std::uint32_t sync_period_us(hal::can::Node n) {
  return hal::can::find_message(hal::can::make_id(n, hal::can::kMsgSync))->cycle_us;  // every node has a SYNC
}

}  // namespace sim::can
