// Flash image of the wing node: WING_PITCH and WING_FLAP frames in, one WING_FLAP_CMD frame
// out per period, over SLCAN on UART0 (fw/images/node_image.hpp). The node
// (fw::app::WingNode) in the board's scalar: float on the Cortex-M4F (mps2-an386), the wing's
// fixed-point format fw::WingFixed on the Cortex-M3 (mps2-an385, no FPU), configured from
// fw/app/wing_config.hpp, the definition the simulator's scenarios run too.
//
// The scenario is chosen at build time, because the controller is designed for one freestream
// U and the switch-on is part of the run, not of a frame on the bus: wing_node serves wing-u20
// (U = 20 m/s, loop closed from period 0); wing_lco_node (FW_WING_SCENARIO_U15_LCO) serves
// wing-u15-lco (U = 15 m/s, open loop until period 15000 = 15 s, then closed). The period
// index is the plant's SYNC counter, so the switch happens on the plant's period grid, as in
// the host node.
#include "board/clocks.hpp"
#include "board/cmsdk_uart.hpp"
#include "board/semihosting.hpp"
#include "board/slcan_port.hpp"
#include "fw/app/can_bindings.hpp"
#include "fw/app/loop.hpp"
#include "fw/app/wing_config.hpp"
#include "fw/app/wing_node.hpp"
#include "fw/core/fixed_formats.hpp"
#include "node_image.hpp"

namespace {

namespace wc = fw::app::wing_config;

#if defined(FW_IMAGE_FIXED)
using S = fw::WingFixed;
#else
using S = float;
#endif
#if defined(FW_WING_SCENARIO_U15_LCO)
constexpr const wc::Scenario& kScenario = wc::kU15Lco;
#else
constexpr const wc::Scenario& kScenario = wc::kU20;
#endif
using Node = fw::app::WingNode<S>;

// 1 kHz: STATUS every 10 periods, TIMING every 100.
constexpr fw::image::ImageConfig kImage = fw::image::image_config(hal::can::Node::kWing, kScenario.name, wc::kPeriodUs);

// Static storage, constructed in this order before main (one translation unit).
fw::image::Link g_link(kImage);  // SysTick, UART0, the SLCAN port, the NodeBus
fw::app::WingCanDevices g_dev(g_link.bus);
Node g_node(g_dev.pitch, g_dev.flap, wc::flutter_params(kScenario));
fw::app::ControlLoop<Node> g_loop(g_node, g_link.clock, fw::image::loop_config(kImage, g_link.pil), &g_link.bus);
const std::uint32_t g_control_on = wc::control_on_period(kScenario);

}  // namespace

int main() {
  board::semihost_exit(
      fw::image::serve(kImage, g_link, g_loop, [](std::uint32_t k) { g_node.set_control_enabled(k >= g_control_on); }));
}
