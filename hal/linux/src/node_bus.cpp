#include "hal/linux/node_bus.hpp"

#include <ctime>

namespace hal::linux_can {

using hal::can::Decoded;
using hal::can::Error;
using hal::can::Frame;

NodeBus::NodeBus(SocketCan& port, const NodeBusConfig& cfg)
    : port_(port), cfg_(cfg), dec_(cfg.node, hal::can::kRxSync | hal::can::kRxSensor) {
  for (auto& row : cmd_raw_)
    for (auto& v : row) v = 0;
}

void NodeBus::on_frame(const Frame& f) {
  Decoded d;
  const hal::can::Result r = dec_.decode(f, d);
  if (r.msg == nullptr) return;  // unknown id / bad frame type: counted, ignored
  const std::uint8_t m = hal::can::msg_of(f.id);
  if (m == hal::can::kMsgSync) return;  // SYNC handled by wait()
  SensorSlot& s = slots_[m & 0x0F];
  if (r.ok()) {
    if (!s.got_ok) s.d = d;  // the first accepted frame of the period wins (duplicates are stale)
    s.got_ok = true;
  } else {
    s.got_bad = true;
    s.last_error = r.error;
  }
}

void NodeBus::tick_slots() {
  for (auto& s : slots_) {
    if (s.got_ok) {
      s.status = hal::Status::kOk;
      s.age = 0;
      s.ever = true;
    } else if (down_) {
      s.status = hal::Status::kFault;
      ++s.age;
    } else if (s.got_bad) {
      s.status = hal::Status::kInvalid;
      ++s.age;
    } else if (s.ever) {
      s.status = hal::Status::kStale;
      ++s.age;
    } else {
      s.status = hal::Status::kNoData;
    }
    s.got_ok = false;
    s.got_bad = false;
  }
}

bool NodeBus::wait(std::uint32_t& period) {
  int waited = 0;
  const int slice = 1000;  // 1 ms polls so the down/up state is tracked
  for (;;) {
    Frame f;
    const int budget = cfg_.tick_timeout_us - waited;
    const Io io = port_.recv(f, budget < slice ? budget : slice);
    if (io == Io::kOk) {
      down_ = false;
      if ((f.flags & hal::can::kFlagErr) != 0U) continue;
      if (hal::can::msg_of(f.id) == hal::can::kMsgSync && hal::can::node_of(f.id) == static_cast<std::uint8_t>(cfg_.node)) {
        if (f.dlc == 4U && static_cast<std::uint32_t>(hal::can::get_raw(f.data, 0, 28, false)) == kBootPing) {
          if (!started_)
            send_status(true, 1U /*startup*/, static_cast<std::uint8_t>(hal::Status::kNoData), 0U, 0U, 0U, true);
          continue;
        }
        Decoded d;
        const hal::can::Result r = dec_.decode(f, d);
        if (!r.ok() && r.error != Error::kSkippedCounter) continue;  // a bad SYNC is no tick
        const std::uint32_t k = static_cast<std::uint32_t>(d.raw[0]);
        if (k == kEndOfRun) return false;
        if (!started_) {  // boot-up answers are not part of the run: restart the STATUS sequence
          status_ctr_ = 0;
          last_reason_ = 0xFF;
        }
        period_ = k;
        started_ = true;
        idle_us_ = 0;
        tick_slots();
        period = period_;
        return true;
      }
      on_frame(f);
      continue;
    }
    if (io == Io::kDown) down_ = true;
    if (io == Io::kDown || io == Io::kError) {
      // the socket reports the error once; poll the link state while it is down
      struct timespec ts{0, 1000000};
      nanosleep(&ts, nullptr);
      if (port_.link_up()) down_ = false;
    }
    waited += slice;
    if (waited >= cfg_.tick_timeout_us) {
      idle_us_ += static_cast<std::uint32_t>(waited);
      if (static_cast<int>(idle_us_) >= cfg_.idle_exit_us) return false;
      if (!started_) {
        waited = 0;
        continue;  // nothing to free-run from before the first SYNC
      }
      if (!port_.link_up()) down_ = true;
      ++period_;
      ++free_run_;
      tick_slots();
      period = period_;
      return true;
    }
  }
}

hal::Status NodeBus::stage(std::uint8_t msg, int sig, std::int32_t raw) {
  const int c = (msg - hal::can::kMsgCommand0) & 0x07;
  const hal::can::MessageDef* m = hal::can::find_message(hal::can::make_id(cfg_.node, msg));
  if (m == nullptr || sig < 0 || sig >= m->n_signals) return hal::Status::kFault;
  if (hal::can::check_value(m->signals[sig], raw) != Error::kOk) {
    ++cmd_reject_;
    return hal::Status::kInvalid;  // never staged: the safe (zero) value stays
  }
  cmd_raw_[c][sig] = raw;
  cmd_staged_[c] = true;
  return down_ ? hal::Status::kFault : hal::Status::kOk;
}

hal::Status NodeBus::send(const Frame& f) {
  const Io io = port_.send(f, 2000);
  if (io == Io::kOk) {
    ++sent_;
    return hal::Status::kOk;
  }
  ++send_fail_;
  if (io == Io::kDown) down_ = true;
  return hal::Status::kFault;
}

hal::Status NodeBus::flush(std::uint32_t period) {
  // Every command message of this node goes out every period: staged values, zero (the safe
  // value) for anything not staged or refused by stage().
  hal::Status worst = hal::Status::kOk;
  for (const hal::can::MessageDef& m : hal::can::kMessages) {
    if (hal::can::node_of(m.id) != static_cast<std::uint8_t>(cfg_.node) || hal::can::group_of(m.id) != hal::can::kRxCommand)
      continue;
    const int c = (hal::can::msg_of(m.id) - hal::can::kMsgCommand0) & 0x07;
    Frame f;
    const hal::can::Result r = hal::can::encode(m, cmd_raw_[c], static_cast<std::uint8_t>(period % 16U), f);
    if (!r.ok()) {  // cannot happen (stage() checked); never send it
      ++cmd_reject_;
      worst = hal::Status::kInvalid;
    } else {
      const hal::Status s = send(f);
      if (s != hal::Status::kOk) worst = s;
    }
    cmd_staged_[c] = false;
    for (auto& v : cmd_raw_[c]) v = 0;
  }
  return worst;
}

void NodeBus::send_status(bool safe, std::uint8_t reason, std::uint8_t sensor, std::uint8_t actuator,
                          std::uint32_t period, std::uint32_t safe_periods, bool force) {
  const bool changed = safe != last_safe_ || reason != last_reason_;
  if (!force && !changed && (period % cfg_.status_every) != 0U) return;
  last_safe_ = safe;
  last_reason_ = reason;
  const hal::can::MessageDef* m = hal::can::find_message(hal::can::make_id(cfg_.node, hal::can::kMsgStatus));
  if (m == nullptr) return;
  const std::int32_t raw[7] = {safe ? 1 : 0, reason, sensor, actuator,
                               static_cast<std::int32_t>(period & 0x0FFFFFFFU),
                               static_cast<std::int32_t>(safe_periods > 0xFFFFU ? 0xFFFFU : safe_periods), 0};
  Frame f;
  if (hal::can::encode(*m, raw, status_ctr_++, f).ok()) (void)send(f);
}

void NodeBus::send_timing(std::uint32_t max_us, std::uint32_t mean_us, std::uint32_t p99_us, std::uint32_t overruns,
                          std::uint32_t period) {
  if ((period % cfg_.timing_every) != 0U) return;
  const hal::can::MessageDef* m = hal::can::find_message(hal::can::make_id(cfg_.node, hal::can::kMsgTiming));
  if (m == nullptr) return;
  auto sat = [](std::uint32_t v, std::uint32_t lim) { return static_cast<std::int32_t>(v > lim ? lim : v); };
  const std::int32_t raw[5] = {sat(max_us, 0xFFFF), sat(mean_us, 0xFFFF), sat(p99_us, 0xFFFF), sat(overruns, 0xFFF), 0};
  Frame f;
  if (hal::can::encode(*m, raw, timing_ctr_++, f).ok()) (void)send(f);
}

}  // namespace hal::linux_can
