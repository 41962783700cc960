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

/// The payload as two little-endian 32-bit words: lo = bytes 0..3, hi = bytes 4..7. Every
/// signal of the table is at most 32 bits long, so a field is one word or the top of lo and
/// the bottom of hi, and its extraction or insertion needs no 64-bit shifts (which a
/// Cortex-M does in several instructions each).
struct Words {
  std::uint32_t lo = 0U;
  std::uint32_t hi = 0U;
};

inline Words load_words(const std::uint8_t* data) {
  Words w;
  w.lo = static_cast<std::uint32_t>(data[0]) | (static_cast<std::uint32_t>(data[1]) << 8U) |
         (static_cast<std::uint32_t>(data[2]) << 16U) | (static_cast<std::uint32_t>(data[3]) << 24U);
  w.hi = static_cast<std::uint32_t>(data[4]) | (static_cast<std::uint32_t>(data[5]) << 8U) |
         (static_cast<std::uint32_t>(data[6]) << 16U) | (static_cast<std::uint32_t>(data[7]) << 24U);
  return w;
}

inline void store_words(const Words& w, std::uint8_t* data) {
  for (int i = 0; i < 4; ++i) {
    data[i] = static_cast<std::uint8_t>((w.lo >> (8U * static_cast<unsigned>(i))) & 0xFFU);
    data[4 + i] = static_cast<std::uint8_t>((w.hi >> (8U * static_cast<unsigned>(i))) & 0xFFU);
  }
}

/// Raw field of `length` (1..64) bits starting at `start` (< 64) of the payload words,
/// sign-extended if signed, as its low 32 bits (the int32 of the field).
inline std::int32_t get_field(const Words& w, unsigned start, unsigned length, bool is_signed) {
  std::uint32_t v;
  if (start >= 32U) {
    v = w.hi >> (start - 32U);
  } else if (start == 0U) {
    v = w.lo;
  } else {
    v = (w.lo >> start) | (w.hi << (32U - start));
  }
  if (length >= 32U) return static_cast<std::int32_t>(v);  // a longer field's low 32 bits
  const std::uint32_t mask = (1U << length) - 1U;
  v &= mask;
  if (is_signed && ((v >> (length - 1U)) & 1U) != 0U) v |= ~mask;
  return static_cast<std::int32_t>(v);
}

/// Raw field of `length` bits starting at `start` (sign-extended if signed).
inline std::int32_t get_raw(const std::uint8_t* data, std::uint8_t start, std::uint8_t length, bool is_signed) {
  return get_field(load_words(data), start, length, is_signed);
}

/// Write the low `length` (1..32) bits of `raw` at bits [start, start + length) of the
/// payload words; bits past 64 are dropped, the other bits are kept.
inline void put_field(Words& w, unsigned start, unsigned length, std::int32_t raw) {
  const std::uint32_t mask = length >= 32U ? ~0U : (1U << length) - 1U;
  const std::uint32_t v = static_cast<std::uint32_t>(raw) & mask;
  if (start >= 32U) {
    const unsigned s = start - 32U;
    w.hi = (w.hi & ~(mask << s)) | (v << s);
    return;
  }
  w.lo = (w.lo & ~(mask << start)) | (v << start);
  if (start + length > 32U) {  // start > 0 here: the field's top goes into hi
    const unsigned r = 32U - start;
    w.hi = (w.hi & ~(mask >> r)) | (v >> r);
  }
}

inline void set_raw(std::uint8_t* data, std::uint8_t start, std::uint8_t length, std::int32_t raw) {
  if (length > 32U) {  // no signal of the table; the sign-extended raw fills the field
    std::uint64_t w = 0U;
    for (int i = 7; i >= 0; --i) w = (w << 8U) | data[i];
    const std::uint64_t mask = length >= 64U ? ~0ULL : ((1ULL << length) - 1ULL);
    const std::uint64_t v = static_cast<std::uint64_t>(static_cast<std::int64_t>(raw)) & mask;
    w = (w & ~(mask << start)) | (v << start);
    for (int i = 0; i < 8; ++i) data[i] = static_cast<std::uint8_t>((w >> (8U * static_cast<unsigned>(i))) & 0xFFU);
    return;
  }
  Words w = load_words(data);  // length 0: mask 0, nothing changes
  put_field(w, start, length, raw);
  store_words(w, data);
}

inline std::int32_t get_raw(const Frame& f, const SignalDef& s) { return get_raw(f.data, s.start, s.length, s.is_signed); }
inline void set_raw(Frame& f, const SignalDef& s, std::int32_t raw) { set_raw(f.data, s.start, s.length, raw); }

/// The reserved "not available" raw value of a signed signal with na = true.
constexpr std::int32_t na_raw(const SignalDef& s) {
  return static_cast<std::int32_t>(-(static_cast<std::int64_t>(1) << (s.length - 1U)));
}

}  // namespace hal::can
