// Status carried by every HAL read/write. Values cross the HAL as integers in the protocol's
// units (hal/units.hpp) so that every backend (in-process, SocketCAN, board) delivers
// bit-identical numbers.
#pragma once

#include <cstdint>

namespace hal {

enum class Status : std::uint8_t {
  kOk = 0,       ///< fresh, valid value for this period
  kNoData = 1,   ///< nothing received yet / this period
  kStale = 2,    ///< last value is older than the freshness limit
  kInvalid = 3,  ///< received but rejected (range, DLC, counter, NaN)
  kFault = 4,    ///< device or bus fault (interface down, write failed)
};

inline const char* to_string(Status s) {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kNoData: return "no_data";
    case Status::kStale: return "stale";
    case Status::kInvalid: return "invalid";
    case Status::kFault: return "fault";
  }
  return "?";
}

/// A sample with its status and the number of control periods since it was last fresh.
template <typename T>
struct Sample {
  T value{};
  Status status = Status::kNoData;
  std::uint32_t age = 0;  ///< periods since the last fresh value (0 = this period)
  bool ok() const { return status == Status::kOk; }
};

}  // namespace hal
