// libFuzzer target: any byte string as a sequence of frames into the firmware-node and plant
// decoders. Invariants: no crash/UB (ASan+UBSan), a frame is accepted only if it is a known
// message of the receiver with its DLC and every value in range, and re-encoding an accepted
// frame's values gives back the same payload bits.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "hal/can/codec.hpp"

using namespace hal::can;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Node nodes[] = {Node::kRobot, Node::kWing, Node::kUuv, Node::kFixture};
  Decoder node_dec(nodes[size % 4], kRxSync | kRxSensor);
  Decoder plant_dec(nodes[(size / 4) % 4], kRxCommand | kRxStatus);
  std::size_t i = 0;
  while (i + 11 <= size) {
    Frame f;
    f.id = (static_cast<std::uint32_t>(data[i]) | (static_cast<std::uint32_t>(data[i + 1]) << 8U)) & 0x7FFU;
    f.dlc = static_cast<std::uint8_t>(data[i + 2] % 9U);
    f.flags = static_cast<std::uint8_t>((data[i + 2] >> 4U) & 0x07U);
    std::memcpy(f.data, data + i + 3, 8);
    for (int side = 0; side < 2; ++side) {
      Decoded d;
      const Result r = (side == 0 ? node_dec : plant_dec).decode(f, d);
      if (r.ok()) {
        if (r.msg == nullptr || r.msg->id != f.id || r.msg->dlc != f.dlc) std::abort();
        for (int s = 0; s < r.msg->n_signals; ++s) {
          if (s == r.msg->counter) continue;
          if (check_value(r.msg->signals[s], d.raw[s]) != Error::kOk) std::abort();
        }
        Frame g;
        if (!encode(*r.msg, d.raw, d.counter, g).ok()) std::abort();
        // every bit covered by a signal must round-trip
        for (int s = 0; s < r.msg->n_signals; ++s) {
          if (get_raw(g, r.msg->signals[s]) != get_raw(f, r.msg->signals[s])) std::abort();
        }
      } else if (r.error == Error::kOk) {
        std::abort();
      }
    }
    i += 11;
  }
  return 0;
}
