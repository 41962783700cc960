// Flash image of the robot node (float) on the realistic MCU budget (1 MiB flash, 192 KiB RAM),
// with the no-heap symbol check: RobotNode<float> in both modes, run by fw::app::ControlLoop on
// board SysTick, on devices that close the loop through a small float model of the arm held
// in the image (encoders quantised to 4096 counts, torques in mN·m). Exits 0 if 2000 periods
// per mode ran without a safe state and the NF run approached the goal.
#include <cstdint>

#include "board/clocks.hpp"
#include "board/semihosting.hpp"
#include "fw/app/loop.hpp"
#include "fw/app/robot_node.hpp"
#include "fw/control/robot/two_link_model.hpp"

namespace {

struct Arm {
  fw::Vec2<float> q = fw::Vec2<float>::Zero();
  fw::Vec2<float> qd = fw::Vec2<float>::Zero();
  fw::Vec2<float> tau = fw::Vec2<float>::Zero();
  fw::robot::Theta<float> th;
  Arm() { th << 1.851374f, 0.46872f, 0.2516f, 6.8f, 3.8f; }
  std::int32_t counts(int i) const {
    const float c = q(i) * (4096.0f / 6.2831853f);
    return static_cast<std::int32_t>(c >= 0.0f ? c + 0.5f : c - 0.5f);
  }
  void advance() {
    for (int s = 0; s < 10; ++s) {  // semi-implicit Euler, 0.1 ms
      fw::Vec2<float> a;
      if (!fw::robot::forward_dynamics(th, q, qd, tau, a)) return;
      qd += a * 1e-4f;
      q += qd * 1e-4f;
    }
  }
};

Arm g_arm;

struct Enc final : hal::Encoder {
  explicit Enc(int i) : i_(i) {}
  hal::Sample<std::int32_t> read() override {
    hal::Sample<std::int32_t> s;
    s.value = g_arm.counts(i_);
    s.status = hal::Status::kOk;
    return s;
  }
  int i_;
};

struct Dac final : hal::MotorDac {
  explicit Dac(int i) : i_(i) {}
  hal::Status write(std::int32_t t) override {
    g_arm.tau(i_) = static_cast<float>(t) * 1e-3f;
    return hal::Status::kOk;
  }
  int i_;
};

Enc g_e1(0), g_e2(1);
Dac g_d1(0), g_d2(1);

bool run_mode(fw::app::RobotMode mode, float q1, float q2, board::SysTickClock& clk) {
  g_arm.q << q1, q2;
  g_arm.qd.setZero();
  g_arm.tau.setZero();
  fw::app::RobotNodeConfig<float> cfg;
  cfg.mode = mode;
  fw::app::RobotNode<float> node(g_e1, g_e2, g_d1, g_d2, cfg);
  fw::app::LoopConfig lc;
  lc.step_budget_ns = 0xFFFFFFFFu;  // QEMU virtual time is not a deadline here
  fw::app::ControlLoop<fw::app::RobotNode<float>> loop(node, clk, lc);
  for (std::uint32_t k = 0; k < 2000; ++k) {
    loop.run_once(k);
    g_arm.advance();
  }
  if (loop.safe_periods() != 0U) return false;
  if (mode == fw::app::RobotMode::kNavigation) {
    const fw::Vec2<float> x = node.internals().x;
    const float ex = x(0) - cfg.nf.world.goal1, ey = x(1) - cfg.nf.world.goal2;
    if (ex * ex + ey * ey > 1e-4f) return false;  // within 10 mm of x* after 2 s
  }
  return true;
}

}  // namespace

int main() {
  board::SysTickClock clk;
  const float deg = 3.14159265f / 180.0f;
  const bool vfc = run_mode(fw::app::RobotMode::kVelocityField, 0.0f, 60.0f * deg, clk);
  const bool nf = run_mode(fw::app::RobotMode::kNavigation, 58.84f * deg, -140.72f * deg, clk);
  board::semihost_write(vfc ? "robot node image: vfc ok\n" : "robot node image: vfc FAILED\n");
  board::semihost_write(nf ? "robot node image: nf ok\n" : "robot node image: nf FAILED\n");
  board::semihost_exit(vfc && nf ? 0 : 1);
}
