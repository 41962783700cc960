#pragma once
#include <string>
namespace sim::can {
/// The DBC file of the protocol table (hal/can/lonkar.dbc).
std::string dbc_text();
}  // namespace sim::can
