#include "sim/can/fault.hpp"

#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "hal/can/protocol.hpp"
#include "sim/cli.hpp"

namespace sim::can {

namespace {
// Windows are periods of a 32-bit period counter: K in [0, 2^32), L in [1, 2^32), K + L <= 2^32.
constexpr long long kPeriods = 1LL << 32;

Window parse_window(const std::string& k, const std::string& v) {
  Window w;
  const auto c = v.find(':');
  const std::string what = "fault " + k + "=K[:L]";
  w.start = cli::parse_integer(what + " (K)", v.substr(0, c), 0, kPeriods - 1);
  w.len = c == std::string::npos ? 10 : cli::parse_integer(what + " (L)", v.substr(c + 1), 1, kPeriods - 1);
  if (w.start + w.len > kPeriods)
    throw cli::BadArgument(what + " '" + v + "': the window ends past period 2^32");
  return w;
}

double parse_probability(const std::string& k, const std::string& v) {
  const double p = cli::parse_number("fault " + k, v);
  if (p < 0.0 || p > 1.0) throw cli::BadArgument("fault " + k + " '" + v + "': expected a probability in [0, 1]");
  return p;
}
}  // namespace

FaultSpec FaultSpec::parse(const std::string& spec) {
  FaultSpec s;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw cli::BadArgument("fault '" + item + "': expected key=value");
    const std::string k = item.substr(0, eq), v = item.substr(eq + 1);
    if (k == "drop") s.drop = parse_probability(k, v);
    else if (k == "dup") s.dup = parse_probability(k, v);
    else if (k == "burst") s.burst = parse_window(k, v);
    else if (k == "dlc") s.dlc = parse_window(k, v);
    else if (k == "unknown") s.unknown = parse_window(k, v);
    else if (k == "stale") s.stale = parse_window(k, v);
    else if (k == "range") s.range = parse_window(k, v);
    else if (k == "nan") s.nan = parse_window(k, v);
    else if (k == "ifdown") s.ifdown = parse_window(k, v);
    else if (k == "delay") s.delay = parse_window(k, v);
    else if (k == "replay") s.replay = parse_window(k, v);
    else if (k == "seed") s.seed = static_cast<std::uint64_t>(cli::parse_integer("fault seed", v, 0, 0x7FFFFFFFFFFFFFFFLL));
    else throw cli::BadArgument("unknown fault '" + k + "' (drop dup burst dlc unknown stale range nan ifdown delay replay seed)");
  }
  return s;
}

Window FaultSpec::window() const {
  for (const Window* w : {&burst, &dlc, &unknown, &stale, &range, &nan, &ifdown, &delay, &replay}) {
    if (w->on()) return *w;
  }
  return Window{};
}

std::string FaultSpec::describe() const {
  std::ostringstream o;
  if (drop > 0) o << "drop=" << drop << ' ';
  if (dup > 0) o << "dup=" << dup << ' ';
  const std::pair<const char*, const Window*> ws[] = {{"burst", &burst}, {"dlc", &dlc},     {"unknown", &unknown},
                                                      {"stale", &stale}, {"range", &range}, {"nan", &nan},
                                                      {"ifdown", &ifdown}, {"delay", &delay},   {"replay", &replay}};
  for (const auto& [n, w] : ws) {
    if (w->on()) o << n << '=' << w->start << ':' << w->len << ' ';
  }
  std::string r = o.str();
  if (!r.empty()) r.pop_back();
  return r.empty() ? "none" : r;
}

double FaultInjector::uniform() {
  // xorshift64*: deterministic for a seed, independent of libc
  rng_ ^= rng_ >> 12U;
  rng_ ^= rng_ << 25U;
  rng_ ^= rng_ >> 27U;
  const std::uint64_t r = rng_ * 2685821657736338717ULL;
  return static_cast<double>(r >> 11U) * (1.0 / 9007199254740992.0);
}

void FaultInjector::apply(std::uint32_t k, const std::vector<hal::can::Frame>& in, std::vector<hal::can::Frame>& out) {
  out.clear();
  // delay: last period's held-back frames go first (they follow SYNC k-1 on the bus)
  for (const hal::can::Frame& f : delayed_) out.push_back(f);
  delayed_.clear();
  const Past& past = hist_[k % 16U];
  const bool replay = spec_.replay.active(k) && past.k == static_cast<std::int64_t>(k) - 16;
  const bool stale = spec_.stale.active(k) && !prev_.empty();
  const std::vector<hal::can::Frame>& src = stale ? prev_ : in;
  if (stale) injected_ += static_cast<std::uint32_t>(src.size());
  for (hal::can::Frame f : src) {
    if (spec_.burst.active(k)) {
      ++injected_;
      continue;
    }
    if (spec_.drop > 0 && uniform() < spec_.drop) {
      ++injected_;
      continue;
    }
    if (spec_.unknown.active(k)) {
      hal::can::Frame u;
      u.id = (f.id & 0x7E0U) | 0x0FU;  // this node's range, no such message
      u.dlc = 8;
      out.push_back(u);
      ++injected_;
    }
    const hal::can::MessageDef* m = hal::can::find_message(f.id);
    if (m != nullptr && (spec_.range.active(k) || spec_.nan.active(k))) {
      const hal::can::SignalDef& s = m->signals[0];  // first measured signal of every sensor message
      hal::can::set_raw(f, s, spec_.nan.active(k) ? hal::can::na_raw(s) : s.max_raw + 1);
      ++injected_;
    }
    if (spec_.dlc.active(k)) {
      f.dlc = static_cast<std::uint8_t>(f.dlc > 0 ? f.dlc - 1 : 1);
      ++injected_;
    }
    if (replay) {
      for (const hal::can::Frame& old : past.frames) {
        if (old.id == f.id) {
          out.push_back(old);
          ++injected_;
        }
      }
    }
    if (spec_.delay.active(k)) {
      delayed_.push_back(f);
      ++injected_;
      continue;
    }
    out.push_back(f);
    if (spec_.dup > 0 && uniform() < spec_.dup) {
      out.push_back(f);
      ++injected_;
    }
  }
  if (!stale) prev_ = in;
  hist_[k % 16U].k = k;
  hist_[k % 16U].frames = in;
}

}  // namespace sim::can
