// Flash/RAM image of the robot node in the target's controller scalar:
// RobotNode<BENCH_SCALAR> in both modes (fixed point fw::RobotFixed on the Cortex-M3,
// float on the Cortex-M4F), on in-memory encoders/DACs, linked on the realistic MCU budget
// (1 MiB flash, 192 KiB RAM) with the no-heap check. Its <name>.size.txt is the flash/RAM
// figure in docs/fixed_point.md. Exits 0 after 200 periods per mode without a failed step.
#include <cstdint>

#include "board/semihosting.hpp"
#include "fw/app/robot_node.hpp"

#ifndef BENCH_SCALAR
#define BENCH_SCALAR fw::RobotFixed
#endif

namespace {
using S = BENCH_SCALAR;
struct Enc final : hal::Encoder {
  std::int32_t value = 0;
  hal::Sample<std::int32_t> read() override {
    hal::Sample<std::int32_t> s;
    s.value = value;
    s.status = hal::Status::kOk;
    return s;
  }
};
struct Dac final : hal::MotorDac {
  std::int32_t value = 0;
  hal::Status write(std::int32_t v) override {
    value = v;
    return hal::Status::kOk;
  }
};
Enc g_e1, g_e2;
Dac g_d1, g_d2;

bool run(fw::app::RobotMode mode, std::int32_t c1, std::int32_t c2) {
  fw::app::RobotNodeConfig<S> cfg;
  cfg.mode = mode;
  fw::app::RobotNode<S> node(g_e1, g_e2, g_d1, g_d2, cfg);
  for (std::int32_t k = 0; k < 200; ++k) {
    typename fw::app::RobotNode<S>::Measurement m;
    m.counts[0] = c1 + k / 8;
    m.counts[1] = c2 - k / 16;
    typename fw::app::RobotNode<S>::Command cmd{};
    if (!node.step(m, cmd)) return false;
    node.write(cmd);
  }
  return true;
}
}  // namespace

int main() {
  // q(0) of the two thesis runs in encoder counts (4096 per revolution).
  const bool ok = run(fw::app::RobotMode::kVelocityField, 0, 683) && run(fw::app::RobotMode::kNavigation, 670, -1601);
  board::semihost_write(ok ? "robot node image: ok\n" : "robot node image: FAILED\n");
  board::semihost_exit(ok ? 0 : 1);
}
