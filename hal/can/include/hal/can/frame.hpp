// Classical CAN frame (11-bit ids, up to 8 data bytes) as seen by the codec, the SocketCAN
// port and the target. Plain struct, no OS header: hal/linux converts to struct can_frame.
#pragma once

#include <cstdint>

namespace hal::can {

enum FrameFlags : std::uint8_t {
  kFlagNone = 0,
  kFlagRtr = 1U << 0,   ///< remote transmission request
  kFlagErr = 1U << 1,   ///< error frame (SocketCAN CAN_ERR_FLAG); id holds the error class
  kFlagExt = 1U << 2,   ///< 29-bit id (never produced by this protocol; rejected)
};

struct Frame {
  std::uint32_t id = 0;     ///< 11-bit identifier (or error class when kFlagErr)
  std::uint8_t dlc = 0;     ///< 0..8
  std::uint8_t flags = 0;   ///< FrameFlags
  std::uint8_t data[8] = {0, 0, 0, 0, 0, 0, 0, 0};
};

inline bool operator==(const Frame& a, const Frame& b) {
  if (a.id != b.id || a.dlc != b.dlc || a.flags != b.flags) return false;
  for (int i = 0; i < 8; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

/// Worst-case bits on the wire of a classical base-format data frame with `dlc` bytes:
/// 44 + 8n frame bits + 3 interframe bits, plus one stuff bit per 4 bits of the 34 + 8n
/// stuffed bits (SOF .. CRC) after the first (the worst case of ISO 11898-1 stuffing).
constexpr std::uint32_t worst_case_bits(std::uint32_t dlc) {
  return 47U + 8U * dlc + (34U + 8U * dlc - 1U) / 4U;
}

}  // namespace hal::can
