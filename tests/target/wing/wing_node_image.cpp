// Flash image of the wing node (float; the fixed-point variant wing_fixed_node_image on the
// Cortex-M3 uses fw::WingFixed) on the realistic MCU budget (1 MiB flash, 192 KiB RAM),
// with the no-heap symbol check: WingNode<float> run by fw::app::ControlLoop on board SysTick.
// Devices: the pitch sensor reads a decaying 9 rad/s pitch oscillation (a rotation recurrence
// in float, 0.1 rad initial amplitude, -0.5 1/s decay: the flutter-mode frequency range of
// wing-u20), the flap servo is a first-order lag (50 1/s) on the node's command. The image
// sizes the node; the closed loop against the real plant is the host's (hil wing-u20).
// Exits 0 if 2000 periods ran without a safe state and every command stayed inside the travel.
#include <cstdint>
#include <new>

#include "board/clocks.hpp"
#include "board/semihosting.hpp"
#include "fw/app/loop.hpp"
#include "fw/app/wing_node.hpp"

#ifndef WING_IMAGE_SCALAR
#define WING_IMAGE_SCALAR float  // wing_fixed_node_image (mps2-an385): fw::WingFixed
#endif

namespace {

std::int32_t round_lsb(float x, float per_lsb) {
  const float c = x / per_lsb;
  return static_cast<std::int32_t>(c >= 0.0f ? c + 0.5f : c - 0.5f);
}

struct Pitch final : hal::PitchSensor {
  // (c, s) rotated by 9 rad/s * 1 ms and damped by exp(-0.5 * 1 ms) each period
  float c = 0.1f, s = 0.0f;
  void advance() {
    const float ca = 0.99995950f, sa = 0.00899988f, decay = 0.99950012f;
    const float c2 = (ca * c - sa * s) * decay;
    s = (sa * c + ca * s) * decay;
    c = c2;
  }
  hal::Sample<std::int32_t> read() override {
    hal::Sample<std::int32_t> r;
    r.value = round_lsb(c, 1e-6f);
    r.status = hal::Status::kOk;
    return r;
  }
};

struct Flap final : hal::FlapActuator {
  float beta = 0.0f, rate = 0.0f, cmd = 0.0f;
  std::int32_t max_cmd = 0;
  void advance() {
    rate = 50.0f * (cmd - beta);
    beta += rate * 1e-3f;
  }
  hal::Status command(std::int32_t angle_urad) override {
    const std::int32_t a = angle_urad < 0 ? -angle_urad : angle_urad;
    if (a > max_cmd) max_cmd = a;
    cmd = static_cast<float>(angle_urad) * 1e-6f;
    return hal::Status::kOk;
  }
  hal::Sample<hal::FlapState> read() override {
    hal::Sample<hal::FlapState> r;
    r.value.angle_urad = round_lsb(beta, 1e-6f);
    r.value.rate_10urad_s = round_lsb(rate, 1e-5f);
    r.status = hal::Status::kOk;
    return r;
  }
};

Pitch g_pitch;
Flap g_flap;

}  // namespace

int main() {
  board::SysTickClock clk;
  fw::wing::FlutterParams p;
  p.ab.U = 20.0;
  p.ab.dt = 1e-3;
  // the node (5.4 kB) in static storage, not on main's stack (placement: no heap)
  using Node = fw::app::WingNode<WING_IMAGE_SCALAR>;
  alignas(Node) static unsigned char storage[sizeof(Node)];
  auto& node = *new (storage) Node(g_pitch, g_flap, p, WING_IMAGE_SCALAR(1e-3));
  fw::app::LoopConfig lc;
  lc.step_budget_ns = 0xFFFFFFFFu;  // QEMU virtual time is not a deadline here
  fw::app::ControlLoop<Node> loop(node, clk, lc);
  for (std::uint32_t k = 0; k < 2000; ++k) {
    loop.run_once(k);
    g_pitch.advance();
    g_flap.advance();
  }
  const bool ok = loop.safe_periods() == 0U && g_flap.max_cmd > 0 &&
                  g_flap.max_cmd <= round_lsb(static_cast<float>(p.travel), 1e-6f);
  board::semihost_write(ok ? "wing node image: ok\n" : "wing node image: FAILED\n");
  board::semihost_exit(ok ? 0 : 1);
}
