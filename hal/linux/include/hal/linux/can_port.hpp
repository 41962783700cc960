// What the node side of the CAN link (NodeBus) needs of a CAN port: frame I/O with
// timeouts, the link state, and the monotonic clock its timeouts are measured on.
// SocketCan (socketcan.hpp) is the real one; unit tests drive NodeBus through a scripted port
// with a simulated clock (tests/unit/can/node_bus_test.cpp).
#pragma once

#include <cstdint>

#include "hal/can/frame.hpp"

namespace hal::linux_can {

enum class Io : std::uint8_t {
  kOk = 0,
  kTimeout = 1,   ///< nothing within the timeout
  kDown = 2,      ///< interface down (ENETDOWN / !IFF_UP)
  kError = 3,     ///< other socket error (errno kept in last_errno())
};
const char* to_string(Io io);

class CanPort {
 public:
  /// Send one frame, waiting up to timeout_us for buffer space.
  virtual Io send(const hal::can::Frame& f, int timeout_us) = 0;
  /// Receive one frame within timeout_us (0 = poll once). ts_ns: receive time if known.
  virtual Io recv(hal::can::Frame& f, int timeout_us, std::uint64_t* ts_ns = nullptr) = 0;
  virtual bool link_up() const = 0;
  /// Monotonic time [us] (CLOCK_MONOTONIC for a socket).
  virtual std::uint64_t now_us() const = 0;
  /// Wait without receiving (used while the interface is down).
  virtual void sleep_us(int us) = 0;

 protected:
  ~CanPort() = default;
};

}  // namespace hal::linux_can
