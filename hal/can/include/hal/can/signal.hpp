// Message and signal descriptors of the protocol (one table, hal/can/protocol.hpp) and the
// little-endian ("Intel", DBC `@1`) bit packing used by every message.
#pragma once

#include <cstdint>

#include "hal/can/frame.hpp"

namespace hal::can {

/// One signal: raw integer at bits [start, start+length) of the payload (little-endian bit
/// numbering, DBC `@1`). physical = raw * scale + offset, in `unit`. The raw range accepted
/// by the codec is [min_raw, max_raw]; for a signed signal with `na` set, the most negative
/// raw value is reserved as "not available" (a NaN / missing value never travels as a
/// number): the codec rejects it as kNotAvailable.
struct SignalDef {
  const char* name;
  std::uint8_t start;
  std::uint8_t length;
  bool is_signed;
  double scale;
  double offset;
  std::int32_t min_raw;
  std::int32_t max_raw;
  const char* unit;
  bool na;  ///< most negative raw value = not available
};

constexpr int kMaxSignals = 8;

struct MessageDef {
  std::uint16_t id;          ///< node << 5 | msg
  const char* name;
  std::uint8_t dlc;
  std::uint32_t cycle_us;    ///< nominal period (0 = event only)
  const char* sender;        ///< DBC node
  const char* receiver;      ///< DBC node
  const SignalDef* signals;  ///< signals[counter] is the rolling counter
  std::uint8_t n_signals;
  std::uint8_t counter;      ///< index of the 4-bit rolling counter signal
  const char* comment;
};

constexpr std::uint32_t kCounterModulo = 16U;

/// Raw field of `length` bits starting at `start` (sign-extended if signed).
inline std::int32_t get_raw(const std::uint8_t* data, std::uint8_t start, std::uint8_t length, bool is_signed) {
  std::uint64_t w = 0U;
  for (int i = 7; i >= 0; --i) w = (w << 8U) | data[i];
  const std::uint64_t mask = length >= 64U ? ~0ULL : ((1ULL << length) - 1ULL);
  std::uint64_t v = (w >> start) & mask;
  if (is_signed && length < 64U && ((v >> (length - 1U)) & 1ULL) != 0U) v |= ~mask;
  return static_cast<std::int32_t>(static_cast<std::int64_t>(v));
}

inline void set_raw(std::uint8_t* data, std::uint8_t start, std::uint8_t length, std::int32_t raw) {
  std::uint64_t w = 0U;
  for (int i = 7; i >= 0; --i) w = (w << 8U) | data[i];
  const std::uint64_t mask = length >= 64U ? ~0ULL : ((1ULL << length) - 1ULL);
  const std::uint64_t v = static_cast<std::uint64_t>(static_cast<std::int64_t>(raw)) & mask;
  w = (w & ~(mask << start)) | (v << start);
  for (int i = 0; i < 8; ++i) data[i] = static_cast<std::uint8_t>((w >> (8U * static_cast<unsigned>(i))) & 0xFFU);
}

inline std::int32_t get_raw(const Frame& f, const SignalDef& s) { return get_raw(f.data, s.start, s.length, s.is_signed); }
inline void set_raw(Frame& f, const SignalDef& s, std::int32_t raw) { set_raw(f.data, s.start, s.length, raw); }

/// The reserved "not available" raw value of a signed signal with na = true.
constexpr std::int32_t na_raw(const SignalDef& s) {
  return static_cast<std::int32_t>(-(static_cast<std::int64_t>(1) << (s.length - 1U)));
}

}  // namespace hal::can
