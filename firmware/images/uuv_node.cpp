// Flash image of the UUV node: the navigation solution in six frames (UUV_NAV_*) in,
// UUV_THRUST and UUV_TORQUE out per period, over SLCAN on UART0 (fw/images/node_image.hpp).
// The node (fw::app::UuvNode, RobustTracking on the soft-start sine (4.47)) in the board's
// scalar: float on the Cortex-M4F (mps2-an386), the UUV's fixed-point format fw::UuvFixed on
// the Cortex-M3 (mps2-an385, no FPU), configured from fw/app/uuv_config.hpp (scenario
// uuv-track: 400 Hz, thesis gains, the gain caps of that rate), the definition the
// simulator's scenario runs too.
#include "board/clocks.hpp"
#include "board/cmsdk_uart.hpp"
#include "board/semihosting.hpp"
#include "board/slcan_port.hpp"
#include "fw/app/can_bindings.hpp"
#include "fw/app/loop.hpp"
#include "fw/app/uuv_config.hpp"
#include "fw/app/uuv_node.hpp"
#include "fw/core/fixed_formats.hpp"
#include "node_image.hpp"

namespace {

namespace uc = fw::app::uuv_config;

#if defined(FW_IMAGE_FIXED)
using S = fw::UuvFixed;
#else
using S = float;
#endif
using Node = fw::app::UuvNode<S>;

// 400 Hz: STATUS every 4 periods, TIMING every 40.
constexpr fw::image::ImageConfig kImage = fw::image::image_config(hal::can::Node::kUuv, "uuv-track", uc::kPeriodUs);

// Static storage, constructed in this order before main (one translation unit). The node's one
// period is kDt (UuvNode's period_s: the controller's Params::dt and the reference time k kDt).
fw::image::Link g_link(kImage);  // SysTick, UART0, the SLCAN port, the NodeBus
fw::app::UuvCanDevices g_dev(g_link.bus);
Node g_node(g_dev.nav, g_dev.thrusters, uc::track_params<S>(), uc::kDt);
fw::app::ControlLoop<Node> g_loop(g_node, g_link.clock, fw::image::loop_config(kImage, g_link.pil), &g_link.bus);

}  // namespace

int main() {
  board::semihost_exit(fw::image::serve(kImage, g_link, g_loop));
}
