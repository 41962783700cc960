// What both ends of the CAN link (NodeBus on the node, the plant's bus on the simulator) need
// of a CAN port: frame I/O with timeouts, the link state, and the monotonic clock their
// timeouts are measured on. Implementations: SocketCAN on Linux (hal/linux/socketcan.hpp),
// SLCAN over a board UART on target, the recorded frames of the target replay, and the
// scripted port of the unit tests (tests/unit/can/node_bus_test.cpp). Static storage only.
#pragma once

#include <cstdint>

#include "hal/can/frame.hpp"

namespace hal::can {

enum class Io : std::uint8_t {
  kOk = 0,
  kTimeout = 1,   ///< nothing within the timeout
  kDown = 2,      ///< interface down (ENETDOWN / !IFF_UP, or the serial link closed)
  kError = 3,     ///< other socket error (errno kept in last_errno())
};
inline const char* to_string(Io io) {
  switch (io) {
    case Io::kOk: return "ok";
    case Io::kTimeout: return "timeout";
    case Io::kDown: return "down";
    case Io::kError: return "error";
  }
  return "?";
}

class Port {
 public:
  /// Send one frame, waiting up to timeout_us for buffer space.
  virtual Io send(const hal::can::Frame& f, int timeout_us) = 0;
  /// Send n frames in order: *sent = how many went, the result that of the first frame that did
  /// not (kOk when all did). This default sends them one by one; a port that can hand several
  /// to its driver at once (SocketCAN: one sendmmsg) overrides it.
  virtual Io send_many(const hal::can::Frame* f, int n, int timeout_us, int* sent) {
    *sent = 0;
    while (*sent < n) {
      const Io io = send(f[*sent], timeout_us);
      if (io != Io::kOk) return io;
      ++*sent;
    }
    return Io::kOk;
  }
  /// Receive one frame within timeout_us (0 = poll once). ts_ns: receive time if known.
  virtual Io recv(hal::can::Frame& f, int timeout_us, std::uint64_t* ts_ns = nullptr) = 0;
  virtual bool link_up() const = 0;
  /// Monotonic time [us] (CLOCK_MONOTONIC for a socket, SysTick on target).
  virtual std::uint64_t now_us() const = 0;
  /// Wait without receiving (used while the interface is down).
  virtual void sleep_us(int us) = 0;

 protected:
  ~Port() = default;
};

}  // namespace hal::can
