#include "sim/can/plant_bus.hpp"

#include <time.h>

#include <cmath>
#include <cstdio>

namespace sim::can {

using hal::can::Decoded;
using hal::can::Frame;
using hal::can::Io;

PlantBus::PlantBus(hal::can::Port& port, const PlantBusConfig& cfg, FaultInjector& faults, CanLog& log)
    : port_(port), cfg_(cfg), faults_(faults), log_(log),
      dec_(cfg.node, hal::can::kRxCommand | hal::can::kRxStatus) {}

std::uint64_t PlantBus::now_ns() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<std::uint64_t>(ts.tv_nsec);
}

void PlantBus::log(const Frame& f, std::uint64_t wall_ns) {
  bits_ += hal::can::worst_case_bits(f.dlc);
  if (cfg_.realtime) {
    log_.write(wall_ns / 1000ULL, f);
  } else {
    log_.write(sim_us_, f);
    ++sim_us_;
  }
}

void PlantBus::note_sent(const Frame& f, std::uint64_t wall_ns) {
  ++tx_;
  log(f, wall_ns);
}

bool PlantBus::send(const Frame& f) {
  if (port_.send(f, 5000) != Io::kOk) return false;
  note_sent(f, now_ns());
  return true;
}

void PlantBus::send_all(const std::vector<Frame>& frames) {
  const int n = static_cast<int>(frames.size());
  int i = 0;
  while (i < n) {
    int sent = 0;
    const Io io = port_.send_many(frames.data() + i, n - i, 5000, &sent);
    const std::uint64_t t = now_ns();
    for (int j = i; j < i + sent; ++j) note_sent(frames[static_cast<std::size_t>(j)], t);
    i += sent;
    if (io != Io::kOk) ++i;  // that frame is lost (as send() loses it); the next ones still go
  }
}

void PlantBus::on_rx(const Frame& f, std::uint32_t k, Decoded* cmd, bool* got, std::uint64_t ts, bool before_sync) {
  if ((f.flags & hal::can::kFlagErr) != 0U) return;
  ++rx_;
  log(f, ts != 0 ? ts : now_ns());
  Decoded d;
  const hal::can::Result r = dec_.decode(f, d);
  if (r.msg == nullptr) return;
  const std::uint8_t m = hal::can::msg_of(f.id);
  if ((m == hal::can::kMsgStatus || m == hal::can::kMsgTiming) && !r.ok() &&
      r.error != hal::can::Error::kSkippedCounter) {
    ++bad_status_;
    return;
  }
  if (m == hal::can::kMsgStatus) {
    ++status_frames_;
    view_.have_status = true;
    view_.safe = d.raw[0] != 0;
    view_.reason = static_cast<std::uint8_t>(d.raw[1]);
    view_.status_period = static_cast<std::uint32_t>(d.raw[4]);
    return;
  }
  if (m == hal::can::kMsgTiming) {
    view_.loop_max_us = static_cast<std::uint32_t>(d.raw[0]);
    view_.loop_mean_us = static_cast<std::uint32_t>(d.raw[1]);
    view_.loop_p99_us = static_cast<std::uint32_t>(d.raw[2]);
    view_.overruns = static_cast<std::uint32_t>(d.raw[3]);
    return;
  }
  if (r.error == hal::can::Error::kOutOfRange || r.error == hal::can::Error::kNotAvailable ||
      r.error == hal::can::Error::kWrongDlc) {
    ++bad_cmd_;
    return;
  }
  if (cmd == nullptr) return;
  if (before_sync || d.counter != (k % hal::can::kCounterModulo)) {
    ++late_;
    return;
  }
  for (std::size_t i = 0; i < cfg_.command_msgs.size(); ++i) {
    if (cfg_.command_msgs[i] == m && !got[i]) {
      cmd[i] = d;
      got[i] = true;
    }
  }
}

bool PlantBus::wait_boot() {
  // Ping (SYNC Period = boot) every 20 ms until the node answers with a STATUS; nothing of
  // the boot phase is logged, and late duplicate answers are drained, so can.log starts at
  // period 0 in every run.
  const std::uint64_t start = now_ns();
  const std::uint64_t end = start + static_cast<std::uint64_t>(cfg_.boot_timeout_us) * std::uint64_t{1000};
  const hal::can::MessageDef* m = hal::can::find_message(hal::can::make_id(cfg_.node, hal::can::kMsgSync));
  Frame ping;
  const std::int32_t raw[2] = {0x0FFFFFFE, 0};
  hal::can::encode(*m, raw, 0, ping);
  bool up = false;
  while (!up && now_ns() < end) {
    port_.send(ping, 5000);
    const std::uint64_t until = now_ns() + 20000000ULL;
    while (!up && now_ns() < until) {
      Frame f;
      if (port_.recv(f, 5000) == Io::kOk && hal::can::msg_of(f.id) == hal::can::kMsgStatus &&
          hal::can::node_of(f.id) == static_cast<std::uint8_t>(cfg_.node))
        up = true;
    }
  }
  if (!up) return false;
  const std::uint64_t drain = now_ns() + 100000000ULL;
  Frame f;
  while (now_ns() < drain) port_.recv(f, 10000);
  view_.have_status = true;
  t0_ns_ = now_ns();
  return true;
}

bool PlantBus::exchange(std::uint32_t k, const std::vector<Frame>& sensor, Decoded* cmd, bool* got,
                        const std::function<void()>* while_node_runs) {
  k_ = k;
  const std::size_t n_cmd = cfg_.command_msgs.size();
  for (std::size_t i = 0; i < n_cmd; ++i) got[i] = false;
  if (!cfg_.realtime) sim_us_ = static_cast<std::uint64_t>(std::llround(static_cast<double>(k) * cfg_.dt * 1e6));

  // interface down/up at the fault window's edges
  const bool want_down = faults_.link_down(k);
  if (want_down != link_is_down_) {
    std::string err;
    if (!hal::linux_can::SocketCan::set_link(cfg_.ifname, !want_down, &err))
      std::fprintf(stderr, "can_plant: cannot set %s %s: %s\n", cfg_.ifname.c_str(), want_down ? "down" : "up",
                   err.c_str());
    link_is_down_ = want_down;
  }
  std::uint64_t deadline, full_deadline = 0;
  bool short_wait = false;
  if (cfg_.realtime) {
    const std::uint64_t start = t0_ns_ + static_cast<std::uint64_t>(std::llround(static_cast<double>(k) * cfg_.dt * 1e9));
    timespec ts{static_cast<time_t>(start / 1000000000ULL), static_cast<long>(start % 1000000000ULL)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    deadline = start + static_cast<std::uint64_t>(std::llround(cfg_.dt * 1e9));
  } else {
    const std::uint64_t now = now_ns();
    full_deadline = now + static_cast<std::uint64_t>(cfg_.reply_timeout_us) * std::uint64_t{1000};
    short_wait = node_lost_ && !node_heard_ && cfg_.lost_reply_timeout_us < cfg_.reply_timeout_us;
    deadline = short_wait ? now + static_cast<std::uint64_t>(cfg_.lost_reply_timeout_us) * std::uint64_t{1000}
                          : full_deadline;
  }
  const std::uint64_t rx_before = rx_;
  if (link_is_down_) {
    // nothing passes; the node free-runs on its own tick timeout meanwhile
    if (while_node_runs != nullptr) (*while_node_runs)();
    port_.sleep_us(cfg_.down_period_us);
    Frame f;
    while (port_.recv(f, 0) == Io::kOk) {}
    ++missed_;
    return false;
  }
  // Whatever is queued now was sent before SYNC k, so it belongs to an earlier period: a
  // command frame read here is late whatever its 4-bit counter says (one in 16 carries the
  // counter of k; a plant behind its realtime schedule reads its queue periods late). STATUS
  // and TIMING are read as usual. They are taken off the socket now and handled (logged)
  // after SYNC k, where the receive loop below would have read them: can.log keeps the
  // order it had, whatever the timing.
  queued_.clear();
  for (Frame f;;) {
    std::uint64_t ts = 0;
    if (port_.recv(f, 0, &ts) != Io::kOk) break;
    queued_.emplace_back(f, ts);
  }
  faults_.apply(k, sensor, out_);
  Frame sync;
  {
    const hal::can::MessageDef* m = hal::can::find_message(hal::can::make_id(cfg_.node, hal::can::kMsgSync));
    const std::int32_t raw[2] = {static_cast<std::int32_t>(k & 0x0FFFFFFFU), 0};
    hal::can::encode(*m, raw, static_cast<std::uint8_t>(k % 16U), sync);
  }
  out_.push_back(sync);
  send_all(out_);
  for (const auto& [f, ts] : queued_) on_rx(f, k, cmd, got, ts, true);
  if (while_node_runs != nullptr) (*while_node_runs)();
  for (;;) {
    bool all = true;
    for (std::size_t i = 0; i < n_cmd; ++i) all = all && got[i];
    if (all) return true;
    if (short_wait && rx_ != rx_before) {  // the node is back (its boot-up STATUS): wait for it in full
      deadline = full_deadline;
      short_wait = false;
      node_heard_ = true;
    }
    const std::uint64_t now = now_ns();
    if (now >= deadline) {
      if (rx_ == rx_before) node_heard_ = false;  // silent for a whole period: short waits again
      break;
    }
    Frame f;
    std::uint64_t ts = 0;
    const std::uint64_t left_us = (deadline - now) / 1000ULL;
    const Io io = port_.recv(f, static_cast<int>(left_us > 100000 ? 100000 : (left_us == 0 ? 1 : left_us)), &ts);
    if (io == Io::kOk) on_rx(f, k, cmd, got, ts);
  }
  ++missed_;
  return false;
}

void PlantBus::finish(std::uint32_t k) {
  if (link_is_down_) hal::linux_can::SocketCan::set_link(cfg_.ifname, true, nullptr);
  const hal::can::MessageDef* m = hal::can::find_message(hal::can::make_id(cfg_.node, hal::can::kMsgSync));
  Frame f;
  const std::int32_t raw[2] = {0x0FFFFFFF, 0};
  hal::can::encode(*m, raw, static_cast<std::uint8_t>(k % 16U), f);
  if (!cfg_.realtime) sim_us_ = static_cast<std::uint64_t>(std::llround(static_cast<double>(k) * cfg_.dt * 1e6));
  send(f);
}

}  // namespace sim::can
