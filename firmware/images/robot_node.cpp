// Flash image of the robot arm node (Barrett WAM joints 1 and 4): ROBOT_ENC frames in,
// ROBOT_TORQUE frames out, over SLCAN on UART0 (fw/images/node_image.hpp). The node
// (fw::app::RobotNode) in the board's scalar: float on the Cortex-M4F (mps2-an386), the
// robot's fixed-point format on the Cortex-M3 (mps2-an385, no FPU). The controller is chosen
// at build time (FW_ROBOT_MODE_NF: adaptive navigation-function control, else adaptive
// velocity-field control); everything else is the firmware's configuration
// (fw/app/robot_config.hpp): the 1 kHz period, the velocity filter, the torque limits, the
// thesis gains.
#include "board/clocks.hpp"
#include "board/cmsdk_uart.hpp"
#include "board/semihosting.hpp"
#include "board/slcan_port.hpp"
#include "fw/app/can_bindings.hpp"
#include "fw/app/loop.hpp"
#include "fw/app/robot_config.hpp"
#include "fw/app/robot_node.hpp"
#include "fw/core/fixed_formats.hpp"
#include "node_image.hpp"

namespace {

#if defined(FW_IMAGE_FIXED)
using S = fw::RobotFixed;
#else
using S = float;
#endif
namespace rc = fw::app::robot_config;
#if defined(FW_ROBOT_MODE_NF)
constexpr const rc::Scenario& kScenario = rc::kNf;
#else
constexpr const rc::Scenario& kScenario = rc::kVfc;
#endif
using Node = fw::app::RobotNode<S>;

fw::app::RobotNodeConfig<S> node_config() {
  fw::app::RobotNodeConfig<S> c;  // the firmware's configuration (fw/app/robot_config.hpp)
  c.mode = kScenario.mode;
  return c;
}

// 1 kHz: STATUS every 10 periods, TIMING every 100 (the DBC's cycle times).
constexpr fw::image::ImageConfig kImage = fw::image::image_config(hal::can::Node::kRobot, kScenario.name, rc::kPeriodUs);

// Static storage, constructed in this order before main (one translation unit).
fw::image::Link g_link(kImage);  // SysTick, UART0, the SLCAN port, the NodeBus
fw::app::RobotCanDevices g_dev(g_link.bus);
Node g_node(g_dev.enc1, g_dev.enc2, g_dev.dac1, g_dev.dac2, node_config());
fw::app::ControlLoop<Node> g_loop(g_node, g_link.clock, fw::image::loop_config(kImage, g_link.pil), &g_link.bus);

}  // namespace

int main() {
  board::semihost_exit(fw::image::serve(kImage, g_link, g_loop));
}
