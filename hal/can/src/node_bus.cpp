#include "hal/can/node_bus.hpp"

namespace hal::can {
namespace {

/// flush() sends 0 in every command field not staged in the period: 0 must pass the codec's
/// range and N/A check of every command signal, so every frame it sends is one encode()
/// accepts.
constexpr bool zero_is_valid_command() {
  for (const MessageDef& m : kMessages) {
    if (msg_of(m.id) < kMsgCommand0 || msg_of(m.id) >= kMsgStatus) continue;
    for (int i = 0; i < m.n_signals; ++i) {
      if (i == m.counter) continue;
      const SignalDef& s = m.signals[i];
      if ((s.na && na_raw(s) == 0) || s.min_raw > 0 || s.max_raw < 0) return false;
    }
  }
  return true;
}
static_assert(zero_is_valid_command(), "hal/can: 0 must be a valid value of every command signal");

/// stage() checks a command value against [min_raw, max_raw] alone: that is check_value()
/// only if the N/A raw value of every command signal lies outside the range (below it: it
/// is the field's most negative value), and the range is not empty.
constexpr bool command_range_is_check() {
  for (const MessageDef& m : kMessages) {
    if (msg_of(m.id) < kMsgCommand0 || msg_of(m.id) >= kMsgStatus) continue;
    for (int i = 0; i < m.n_signals; ++i) {
      const SignalDef& s = m.signals[i];
      if (s.min_raw > s.max_raw || (s.na && na_raw(s) >= s.min_raw && na_raw(s) <= s.max_raw)) return false;
    }
  }
  return true;
}
static_assert(command_range_is_check(), "hal/can: a command signal's N/A value must lie outside its range");

/// The command signals of every node are at most `limit` (NodeBus::kCmdFields).
constexpr bool command_fields_fit(int limit) {
  for (unsigned node = 0; node < 64U; ++node) {
    int n = 0;
    for (const MessageDef& m : kMessages)
      if (node_of(m.id) == node && msg_of(m.id) >= kMsgCommand0 && msg_of(m.id) < kMsgStatus) n += m.n_signals;
    if (n > limit) return false;
  }
  return true;
}

}  // namespace

using hal::can::Decoded;
using hal::can::Error;
using hal::can::Frame;

NodeBus::NodeBus(Port& port, const NodeBusConfig& cfg)
    : port_(port), cfg_(cfg), dec_(cfg.node, hal::can::kRxSync | hal::can::kRxSensor) {
  static_assert(command_fields_fit(kCmdFields), "hal/can: a node has more command signals than NodeBus::kCmdFields");
  // This node's messages, once: the period's work runs over them, not over the whole table.
  int n_fields = 0;
  for (const hal::can::MessageDef& m : hal::can::kMessages) {
    if (hal::can::node_of(m.id) != static_cast<std::uint8_t>(cfg_.node)) continue;
    const std::uint8_t msg = hal::can::msg_of(m.id);
    if (hal::can::group_of(m.id) == hal::can::kRxCommand && n_cmd_ < kCmdSlots) {
      const std::uint8_t c = static_cast<std::uint8_t>((msg - hal::can::kMsgCommand0) & 0x07);
      cmd_msg_[c] = msg;
      cmd_n_sig_[c] = m.n_signals;
      cmd_field_base_[c] = static_cast<std::uint8_t>(n_fields);
      for (int i = 0; i < m.n_signals; ++i, ++n_fields) {  // fits: command_fields_fit()
        const hal::can::SignalDef& sd = m.signals[i];
        CmdField& f = cmd_field_[n_fields];
        f.min_raw = sd.min_raw;
        f.span = static_cast<std::uint32_t>(sd.max_raw) - static_cast<std::uint32_t>(sd.min_raw);
        f.start = sd.start;
        f.length = sd.length;
      }
      cmd_frame_[c].id = m.id;
      cmd_frame_[c].dlc = m.dlc;
      cmd_ctr_start_[c] = m.signals[m.counter].start;
      cmd_slot_[n_cmd_++] = c;
    }
    if (hal::can::group_of(m.id) == hal::can::kRxSensor && n_sens_ < kSlots) sens_msgs_[n_sens_++] = msg & 0x0F;
  }
}

void NodeBus::on_frame(const Frame& f) {
  Decoded& d = scratch_;
  const hal::can::Result r = dec_.decode(f, d);
  if (r.msg == nullptr) return;  // unknown id / bad frame type: counted, ignored
  const std::uint8_t m = hal::can::msg_of(f.id);
  if (m == hal::can::kMsgSync) return;  // SYNC handled by wait()
  SensorSlot& s = slots_[m & 0x0F];
  if (r.ok()) {
    // The newest accepted frame of the period is its candidate: the codec accepts only a
    // counter one past the last, so a later accepted frame is a newer one.
    s.rx = d;
    s.rx_frame = f;
    s.got_ok = true;
    s.conflict = false;
    return;
  }
  if (r.error == Error::kStaleCounter && s.got_ok && d.counter == s.rx.counter) {
    // Same counter as this period's candidate: a byte-identical copy is a duplicate
    // (harmless); a different frame with that counter (e.g. one replayed 16 periods later,
    // the 4-bit counter having wrapped) leaves no way to tell which is current.
    bool same = f.dlc == s.rx_frame.dlc;
    for (int i = 0; i < 8 && same; ++i) same = f.data[i] == s.rx_frame.data[i];
    if (same) return;
    s.conflict = true;
    ++conflicts_;
  }
  s.got_bad = true;
  s.last_error = r.error;
}

void NodeBus::tick_slots(bool synced, std::uint32_t k) {
  const std::uint8_t ctr = static_cast<std::uint8_t>(k % hal::can::kCounterModulo);
  for (int i = 0; i < n_sens_; ++i) {
    SensorSlot& s = slots_[sens_msgs_[i]];
    const bool fresh = synced && s.got_ok && !s.conflict && s.rx.counter == ctr;
    if (fresh) {
      s.d = s.rx;
      s.status = hal::Status::kOk;
      s.age = 0;
      s.ever = true;
    } else {
      if (down_ || (!synced && (s.ever || s.got_ok))) {
        s.status = hal::Status::kFault;  // interface down, or no SYNC: the bus delivers no period
      } else if (s.conflict || s.got_bad) {
        s.status = hal::Status::kInvalid;
      } else if (s.got_ok) {
        s.status = hal::Status::kStale;  // accepted, but of another period (late)
        ++late_;
      } else if (s.ever) {
        s.status = hal::Status::kStale;
      } else {
        s.status = hal::Status::kNoData;
      }
      if (s.ever) ++s.age;
    }
    s.got_ok = false;
    s.got_bad = false;
    s.conflict = false;
  }
}

bool NodeBus::wait(std::uint32_t& period) {
  // Every timeout is measured on the port's monotonic clock from the last accepted SYNC,
  // whatever else arrives meanwhile (sensor frames, error frames, pings, rejected SYNCs).
  const std::uint64_t timeout = static_cast<std::uint64_t>(cfg_.tick_timeout_us > 0 ? cfg_.tick_timeout_us : 1);
  const std::uint64_t idle = static_cast<std::uint64_t>(cfg_.idle_exit_us > 0 ? cfg_.idle_exit_us : 1);
  constexpr std::uint64_t kSliceUs = 1000;  // longest single receive, so the link state is polled
  if (!clock_set_) {
    clock_set_ = true;
    last_sync_us_ = port_.now_us();
    next_free_us_ = last_sync_us_ + timeout;
  }
  for (;;) {
    const std::uint64_t now = port_.now_us();
    if (now >= last_sync_us_ + idle) return false;
    if (now >= next_free_us_) {
      if (!started_) {
        next_free_us_ = now + timeout;  // nothing to free-run from before the first SYNC
      } else {
        // The node's own timer: free-run ticks every tick_timeout after the last SYNC.
        next_free_us_ += timeout;
        if (next_free_us_ <= now) next_free_us_ = now + timeout;
        if (!port_.link_up()) down_ = true;
        ++period_;
        ++free_run_;
        tick_slots(false, period_);
        period = period_;
        return true;
      }
    }
    const std::uint64_t until = next_free_us_ < last_sync_us_ + idle ? next_free_us_ : last_sync_us_ + idle;
    const std::uint64_t left = until - now;
    const int budget = static_cast<int>(left < kSliceUs ? left : kSliceUs);
    Frame f;
    const Io io = port_.recv(f, budget);
    if (io == Io::kOk) {
      down_ = false;
      if ((f.flags & hal::can::kFlagErr) != 0U) {
        ++error_frames_;
        continue;
      }
      if (hal::can::msg_of(f.id) != hal::can::kMsgSync || hal::can::node_of(f.id) != static_cast<std::uint8_t>(cfg_.node)) {
        on_frame(f);
        continue;
      }
      if (f.dlc == 4U && static_cast<std::uint32_t>(hal::can::get_raw(f.data, 0, 28, false)) == kBootPing) {
        if (!started_)
          send_status(true, 1U /*startup*/, static_cast<std::uint8_t>(hal::Status::kNoData), 0U, 0U, 0U, true);
        continue;
      }
      Decoded& d = scratch_;
      const hal::can::Result r = dec_.decode(f, d);
      // The SYNC is checked by its 28-bit period (its 4-bit counter wraps every 16 periods):
      // only a period after the last accepted one is a tick.
      const bool counter_only = r.error == Error::kStaleCounter || r.error == Error::kSkippedCounter;
      if (!r.ok() && !counter_only) {
        ++sync_rejects_;
        continue;
      }
      const std::uint32_t k = static_cast<std::uint32_t>(d.raw[0]);
      if (k == kEndOfRun) return false;
      const std::uint32_t ahead = (k - last_sync_k_) & 0x0FFFFFFFU;
      if (started_ && (ahead == 0U || ahead >= 0x08000000U)) {
        ++sync_rejects_;  // repeated or replayed SYNC
        continue;
      }
      if (!started_) {  // boot-up answers are not part of the run: restart the STATUS sequence
        status_ctr_ = 0;
        last_reason_ = 0xFF;
      }
      period_ = k;
      last_sync_k_ = k;
      started_ = true;
      last_sync_us_ = port_.now_us();
      next_free_us_ = last_sync_us_ + timeout;
      tick_slots(true, k);
      period = period_;
      return true;
    }
    if (io == Io::kDown) down_ = true;
    if (io == Io::kDown || io == Io::kError) {
      // the socket reports the error once; poll the link state while it is down
      port_.sleep_us(budget);
      if (port_.link_up()) down_ = false;
    }
  }
}

hal::Status NodeBus::stage(std::uint8_t msg, int sig, std::int32_t raw) {
  const unsigned c = static_cast<unsigned>(msg - hal::can::kMsgCommand0) & 0x07U;
  if (cmd_msg_[c] != msg || sig < 0 || sig >= cmd_n_sig_[c]) return hal::Status::kFault;
  const CmdField& f = cmd_field_[cmd_field_base_[c] + sig];
  // min_raw <= raw <= max_raw, the codec's check_value() of a command signal (node_bus.cpp).
  if (static_cast<std::uint32_t>(raw) - static_cast<std::uint32_t>(f.min_raw) > f.span) {
    ++cmd_reject_;
    return hal::Status::kInvalid;  // never staged: the safe (zero) value stays
  }
  hal::can::put_field(cmd_words_[c], f.start, f.length, raw);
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
  // Every command message of this node goes out every period: the staged values, zero (the
  // safe value) in every field not staged or refused by stage(). The values were checked
  // when staged, so the payload words are the frame: only the counter goes in here.
  hal::Status worst = hal::Status::kOk;
  const std::int32_t ctr = static_cast<std::int32_t>(period % hal::can::kCounterModulo);
  for (int i = 0; i < n_cmd_; ++i) {
    const std::uint8_t c = cmd_slot_[i];
    hal::can::Words& w = cmd_words_[c];
    hal::can::put_field(w, cmd_ctr_start_[c], 4U, ctr);  // the counter is 4 bits (codec.cpp table_ok)
    Frame& f = cmd_frame_[c];
    hal::can::store_words(w, f.data);
    w = hal::can::Words{};
    const hal::Status s = send(f);
    if (s != hal::Status::kOk) worst = s;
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

}  // namespace hal::can
