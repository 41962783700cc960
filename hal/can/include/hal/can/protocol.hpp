// The CAN protocol of the project: one table for firmware (target + host nodes), the plant
// simulator and the DBC generator. hal/can/lonkar.dbc is generated from this table
// (`can_hil dbc`) and a test checks the committed file equals the generated one.
//
//   id = node << 5 | msg          (11-bit base frames, classical CAN, 1 Mbit/s)
//   node: 1 robot, 2 wing, 3 uuv, 7 fixture (test system of the CAN machinery)
//   msg : 0x00        SYNC    plant -> node  period index; the lockstep tick (CANopen-style)
//         0x01..0x0F  sensor  plant -> node  one period's measurements (SensorMsg)
//         0x10..0x17  command node  -> plant actuator commands (ActuatorMsg)
//         0x18        STATUS  node  -> plant safe state + reason (fw::app::LoopReport)
//         0x19        TIMING  node  -> plant loop time max/mean/p99 + overruns (fw::timing::Stats)
//
// Every message ends with a 4-bit rolling counter (top nibble of its last byte). Sensor,
// SYNC and command frames of period k all carry k mod 16; STATUS and TIMING count their own
// transmissions. Signals are little-endian scaled integers in the units of hal/units.hpp.
// Ranges: each measured/commanded signal's accepted raw range is at most half of its field
// (one spare bit), so an out-of-range value is representable on the wire and the codec can
// reject it; the most negative raw value of such a signal is reserved "not available" (a
// NaN never travels as a number).
#pragma once

#include <cstdint>

#include "hal/can/signal.hpp"
#include "hal/robot_msgs.hpp"
#include "hal/uuv_msgs.hpp"
#include "hal/wing_msgs.hpp"

namespace hal::can {

enum class Node : std::uint8_t { kRobot = 1, kWing = 2, kUuv = 3, kFixture = 7 };

enum Msg : std::uint8_t {
  kMsgSync = 0x00,
  kMsgSensor0 = 0x01,
  kMsgCommand0 = 0x10,
  kMsgStatus = 0x18,
  kMsgTiming = 0x19,
};

constexpr std::uint16_t make_id(Node n, std::uint8_t msg) {
  return static_cast<std::uint16_t>((static_cast<unsigned>(n) << 5U) | (msg & 0x1FU));
}
constexpr std::uint8_t node_of(std::uint32_t id) { return static_cast<std::uint8_t>((id >> 5U) & 0x3FU); }
constexpr std::uint8_t msg_of(std::uint32_t id) { return static_cast<std::uint8_t>(id & 0x1FU); }

namespace detail {
constexpr std::int32_t half_range(std::uint8_t len) { return static_cast<std::int32_t>((1LL << (len - 2U)) - 1LL); }
/// Signed measurement/command: field of `len` bits, accepted |raw| < 2^(len-2), min raw = N/A.
constexpr SignalDef meas(const char* name, std::uint8_t start, std::uint8_t len, double scale, const char* unit) {
  return SignalDef{name, start, len, true, scale, 0.0, -half_range(len), half_range(len), unit, true};
}
constexpr SignalDef meas_lim(const char* name, std::uint8_t start, std::uint8_t len, double scale, std::int32_t lim,
                             const char* unit) {
  return SignalDef{name, start, len, true, scale, 0.0, -lim, lim, unit, true};
}
constexpr SignalDef flag(const char* name, std::uint8_t start) {
  return SignalDef{name, start, 1, false, 1.0, 0.0, 0, 1, "", false};
}
constexpr SignalDef uns(const char* name, std::uint8_t start, std::uint8_t len, double scale, std::int32_t max,
                        const char* unit) {
  return SignalDef{name, start, len, false, scale, 0.0, 0, max, unit, false};
}
constexpr SignalDef counter(std::uint8_t start) { return SignalDef{"Counter", start, 4, false, 1.0, 0.0, 0, 15, "", false}; }
}  // namespace detail

// ---- common messages (every node) ------------------------------------------------------
inline constexpr SignalDef kSyncSignals[] = {
    detail::uns("Period", 0, 28, 1.0, 0x0FFFFFFF, "period"),
    detail::counter(28),
};
inline constexpr SignalDef kStatusSignals[] = {
    detail::flag("Safe", 0),
    detail::uns("Reason", 1, 7, 1.0, 6, ""),          // fw::app::SafeReason
    detail::uns("SensorStatus", 8, 4, 1.0, 4, ""),    // hal::Status
    detail::uns("ActuatorStatus", 12, 4, 1.0, 4, ""), // hal::Status
    detail::uns("Period", 16, 28, 1.0, 0x0FFFFFFF, "period"),
    detail::uns("SafePeriods", 44, 16, 1.0, 0xFFFF, "period"),
    detail::counter(60),
};
inline constexpr SignalDef kTimingSignals[] = {
    detail::uns("LoopMax", 0, 16, 1e-6, 0xFFFF, "s"),
    detail::uns("LoopMean", 16, 16, 1e-6, 0xFFFF, "s"),
    detail::uns("LoopP99", 32, 16, 1e-6, 0xFFFF, "s"),
    detail::uns("Overruns", 48, 12, 1.0, 0xFFF, ""),
    detail::counter(60),
};

// ---- robot arm (node 1): 2 encoders, 2 joint torques, 1 kHz ----------------------------
inline constexpr SignalDef kRobotEncSignals[] = {
    detail::meas("Enc1", 0, 27, 1.0, "counts"),
    detail::meas("Enc2", 27, 27, 1.0, "counts"),
    detail::uns("Status1", 54, 3, 1.0, 4, ""),  // hal::Status of encoder 1 (RobotSensorMsg::encoder_status)
    detail::uns("Status2", 57, 3, 1.0, 4, ""),
    detail::counter(60),
};
inline constexpr SignalDef kRobotTorqueSignals[] = {
    detail::meas_lim("Tau1", 0, 24, 1e-3, 100000, "Nm"),  // |tau| <= 100 N.m (node limits 40 / 20)
    detail::meas_lim("Tau2", 24, 24, 1e-3, 100000, "Nm"),
    detail::counter(52),
};

// ---- wing section (node 2): pitch, flap angle/rate, flap command -----------------------
inline constexpr SignalDef kWingPitchSignals[] = {
    detail::meas("Pitch", 0, 28, 1e-6, "rad"),
    detail::flag("Valid", 28),
    detail::counter(36),
};
inline constexpr SignalDef kWingFlapSignals[] = {
    detail::meas("FlapAngle", 0, 28, 1e-6, "rad"),
    detail::meas("FlapRate", 28, 28, 1e-5, "rad/s"),
    detail::flag("Valid", 56),
    detail::counter(60),
};
inline constexpr SignalDef kWingFlapCmdSignals[] = {
    detail::meas("FlapCmd", 0, 28, 1e-6, "rad"),
    detail::counter(28),
};

// ---- underwater vehicle (node 3): navigation solution (6 frames), thrust + 3 torques -----
// At the UUV's loop rate (hal::kUuvPeriodUs = 2.5 ms, 400 Hz; docs/can.md "Bus load" for why
// not 1 kHz). 13 values at the units of hal/units.hpp need 342 bits: four frames pair one
// Q1.30 quaternion component (32 bit) with a 25-bit position or rate; v and (wx, wy,
// validity) take one frame each. Ranges (one spare bit each; hal/uuv_msgs.hpp kUuvNav*MaxRaw,
// the navigation sensor's range in-process too): |p| < 83.9 m, |v| < 2.62 m/s,
// |w| < 83.9 rad/s (uuv-track: 0.17 m/s and 34 rad/s; float / offset-start runs 63 rad/s).
inline constexpr SignalDef kUuvNavVSignals[] = {
    detail::meas("Vx", 0, 20, 1e-5, "m/s"),
    detail::meas("Vy", 20, 20, 1e-5, "m/s"),
    detail::meas("Vz", 40, 20, 1e-5, "m/s"),
    detail::counter(60),
};
inline constexpr SignalDef kUuvNavWSignals[] = {
    detail::meas("Wx", 0, 25, 1e-5, "rad/s"),
    detail::meas("Wy", 25, 25, 1e-5, "rad/s"),
    detail::uns("Valid", 50, 4, 1.0, 15, ""),  // hal::UuvNavValid bits
    detail::counter(60),
};
#define HAL_CAN_UUV_Q(NAME, QN, PN, LEN, SCALE, UNIT)                            \
  inline constexpr SignalDef NAME[] = {                                          \
      detail::meas_lim(QN, 0, 32, 1.0 / 1073741824.0, 1073741824, ""),           \
      detail::meas(PN, 32, LEN, SCALE, UNIT),                                    \
      detail::counter(60),                                                       \
  };
HAL_CAN_UUV_Q(kUuvNavQ0Signals, "Q0", "Px", 25, 1e-5, "m")
HAL_CAN_UUV_Q(kUuvNavQ1Signals, "Q1", "Py", 25, 1e-5, "m")
HAL_CAN_UUV_Q(kUuvNavQ2Signals, "Q2", "Pz", 25, 1e-5, "m")
HAL_CAN_UUV_Q(kUuvNavQ3Signals, "Q3", "Wz", 25, 1e-5, "rad/s")
#undef HAL_CAN_UUV_Q
inline constexpr SignalDef kUuvThrustSignals[] = {
    detail::meas_lim("Thrust", 0, 16, 0.1, 20000, "N"),            // |u1| <= 2000 N
    detail::meas_lim("TorqueX", 16, 26, 1e-2, 20000000, "Nm"),     // |u2| <= 2e5 N.m (plant limit)
    detail::counter(44),
};
inline constexpr SignalDef kUuvTorqueSignals[] = {
    detail::meas_lim("TorqueY", 0, 26, 1e-2, 20000000, "Nm"),
    detail::meas_lim("TorqueZ", 26, 26, 1e-2, 20000000, "Nm"),
    detail::counter(60),
};

// ---- fixture (node 7): 1-DOF inertia, one encoder, one torque (tests of the machinery) --
inline constexpr SignalDef kFixEncSignals[] = {
    detail::meas("Pos", 0, 28, 1.0, "counts"),
    detail::flag("Valid", 28),
    detail::counter(36),
};
inline constexpr SignalDef kFixTorqueSignals[] = {
    detail::meas("Tau", 0, 24, 1e-3, "Nm"),
    detail::counter(28),
};

#define HAL_CAN_N(a) static_cast<std::uint8_t>(sizeof(a) / sizeof((a)[0]))
#define HAL_CAN_COMMON(NODE, PFX, DBCNODE, PLANT, CYCLE_US)                                                   \
  MessageDef{make_id(NODE, kMsgSync), PFX "_SYNC", 4, CYCLE_US, PLANT, DBCNODE, kSyncSignals,                \
             HAL_CAN_N(kSyncSignals), 1, "lockstep tick: period index, sent after the sensor frames"},       \
      MessageDef{make_id(NODE, kMsgStatus), PFX "_STATUS", 8, 10000, DBCNODE, PLANT, kStatusSignals,          \
                 HAL_CAN_N(kStatusSignals), 6, "node safe state and reason; every 10 ms and on change"},      \
      MessageDef{make_id(NODE, kMsgTiming), PFX "_TIMING", 8, 100000, DBCNODE, PLANT, kTimingSignals,         \
                 HAL_CAN_N(kTimingSignals), 4, "loop time (read..write) max/mean/p99, overruns; every 100 ms"}

inline constexpr MessageDef kMessages[] = {
    HAL_CAN_COMMON(Node::kRobot, "ROBOT", "ROBOT_NODE", "ROBOT_PLANT", hal::kRobotPeriodUs),
    MessageDef{make_id(Node::kRobot, kMsgSensor0), "ROBOT_ENC", 8, hal::kRobotPeriodUs, "ROBOT_PLANT", "ROBOT_NODE",
               kRobotEncSignals, HAL_CAN_N(kRobotEncSignals), 4, "joint encoders, counts (4096/rev)"},
    MessageDef{make_id(Node::kRobot, kMsgCommand0), "ROBOT_TORQUE", 7, hal::kRobotPeriodUs, "ROBOT_NODE", "ROBOT_PLANT",
               kRobotTorqueSignals, HAL_CAN_N(kRobotTorqueSignals), 2, "joint torque commands, mN.m"},

    HAL_CAN_COMMON(Node::kWing, "WING", "WING_NODE", "WING_PLANT", hal::kWingPeriodUs),
    MessageDef{make_id(Node::kWing, kMsgSensor0), "WING_PITCH", 5, hal::kWingPeriodUs, "WING_PLANT", "WING_NODE",
               kWingPitchSignals, HAL_CAN_N(kWingPitchSignals), 2, "pitch angle, urad"},
    MessageDef{make_id(Node::kWing, kMsgSensor0 + 1), "WING_FLAP", 8, hal::kWingPeriodUs, "WING_PLANT", "WING_NODE",
               kWingFlapSignals, HAL_CAN_N(kWingFlapSignals), 3, "flap servo angle (urad) and rate (10 urad/s)"},
    MessageDef{make_id(Node::kWing, kMsgCommand0), "WING_FLAP_CMD", 4, hal::kWingPeriodUs, "WING_NODE", "WING_PLANT",
               kWingFlapCmdSignals, HAL_CAN_N(kWingFlapCmdSignals), 1, "flap angle command, urad"},

    HAL_CAN_COMMON(Node::kUuv, "UUV", "UUV_NODE", "UUV_PLANT", hal::kUuvPeriodUs),
    MessageDef{make_id(Node::kUuv, kMsgSensor0), "UUV_NAV_V", 8, hal::kUuvPeriodUs, "UUV_PLANT", "UUV_NODE", kUuvNavVSignals,
               HAL_CAN_N(kUuvNavVSignals), 3, "body linear velocity, 1e-5 m/s"},
    MessageDef{make_id(Node::kUuv, kMsgSensor0 + 1), "UUV_NAV_W", 8, hal::kUuvPeriodUs, "UUV_PLANT", "UUV_NODE", kUuvNavWSignals,
               HAL_CAN_N(kUuvNavWSignals), 3, "body angular velocity x, y (1e-5 rad/s) + validity bits"},
    MessageDef{make_id(Node::kUuv, kMsgSensor0 + 2), "UUV_NAV_Q0", 8, hal::kUuvPeriodUs, "UUV_PLANT", "UUV_NODE", kUuvNavQ0Signals,
               HAL_CAN_N(kUuvNavQ0Signals), 2, "attitude q0 (Q1.30) + position x (10 um)"},
    MessageDef{make_id(Node::kUuv, kMsgSensor0 + 3), "UUV_NAV_Q1", 8, hal::kUuvPeriodUs, "UUV_PLANT", "UUV_NODE", kUuvNavQ1Signals,
               HAL_CAN_N(kUuvNavQ1Signals), 2, "attitude q1 (Q1.30) + position y (10 um)"},
    MessageDef{make_id(Node::kUuv, kMsgSensor0 + 4), "UUV_NAV_Q2", 8, hal::kUuvPeriodUs, "UUV_PLANT", "UUV_NODE", kUuvNavQ2Signals,
               HAL_CAN_N(kUuvNavQ2Signals), 2, "attitude q2 (Q1.30) + position z (10 um)"},
    MessageDef{make_id(Node::kUuv, kMsgSensor0 + 5), "UUV_NAV_Q3", 8, hal::kUuvPeriodUs, "UUV_PLANT", "UUV_NODE", kUuvNavQ3Signals,
               HAL_CAN_N(kUuvNavQ3Signals), 2, "attitude q3 (Q1.30) + angular velocity z (1e-5 rad/s)"},
    MessageDef{make_id(Node::kUuv, kMsgCommand0), "UUV_THRUST", 6, hal::kUuvPeriodUs, "UUV_NODE", "UUV_PLANT", kUuvThrustSignals,
               HAL_CAN_N(kUuvThrustSignals), 2, "thrust u1 (0.1 N) + torque x (10 mN.m)"},
    MessageDef{make_id(Node::kUuv, kMsgCommand0 + 1), "UUV_TORQUE", 8, hal::kUuvPeriodUs, "UUV_NODE", "UUV_PLANT", kUuvTorqueSignals,
               HAL_CAN_N(kUuvTorqueSignals), 2, "torques y, z (10 mN.m)"},

    HAL_CAN_COMMON(Node::kFixture, "FIX", "FIX_NODE", "FIX_PLANT", 1000),
    MessageDef{make_id(Node::kFixture, kMsgSensor0), "FIX_ENC", 5, 1000, "FIX_PLANT", "FIX_NODE", kFixEncSignals,
               HAL_CAN_N(kFixEncSignals), 2, "fixture encoder, counts"},
    MessageDef{make_id(Node::kFixture, kMsgCommand0), "FIX_TORQUE", 4, 1000, "FIX_NODE", "FIX_PLANT",
               kFixTorqueSignals, HAL_CAN_N(kFixTorqueSignals), 1, "fixture torque command, mN.m"},
};
#undef HAL_CAN_COMMON

inline constexpr int kNumMessages = HAL_CAN_N(kMessages);
#undef HAL_CAN_N

namespace detail {
/// Every id of the table is below 256 (nodes 1..7): the table's index of each id is one
/// byte of a constant 256-entry map (kNoMessage: no message has that id), so a lookup is one
/// load instead of a scan of the table.
constexpr std::uint32_t kIdMapSize = 256U;
constexpr std::uint8_t kNoMessage = 0xFFU;
struct IdMap {
  std::uint8_t index[kIdMapSize];
};
constexpr bool ids_fit_map() {
  if (kNumMessages >= kNoMessage) return false;
  for (const MessageDef& m : kMessages)
    if (m.id >= kIdMapSize) return false;
  return true;
}
static_assert(ids_fit_map(), "hal/can: the id map needs every id < 256 and at most 254 messages");
/// encode() packs each signal with put_field(), which takes 1..32 bits (a raw value is an int32).
constexpr bool signals_fit_words() {
  for (const MessageDef& m : kMessages)
    for (int i = 0; i < m.n_signals; ++i)
      if (m.signals[i].length < 1U || m.signals[i].length > 32U) return false;
  return true;
}
static_assert(signals_fit_words(), "hal/can: every signal must be 1..32 bits long");
constexpr IdMap make_id_map() {
  IdMap t{};
  for (std::uint32_t i = 0; i < kIdMapSize; ++i) t.index[i] = kNoMessage;
  for (int i = kNumMessages - 1; i >= 0; --i) t.index[kMessages[i].id] = static_cast<std::uint8_t>(i);  // first wins
  return t;
}
inline constexpr IdMap kIdMap = make_id_map();
}  // namespace detail

/// The message with this id, or nullptr.
inline const MessageDef* find_message(std::uint32_t id) {
  if (id >= detail::kIdMapSize) return nullptr;
  const std::uint8_t i = detail::kIdMap.index[id];
  return i == detail::kNoMessage ? nullptr : &kMessages[i];
}

inline int message_index(const MessageDef* m) { return static_cast<int>(m - kMessages); }

// ---- bindings by name ------------------------------------------------------------------
// A HAL device names the message and signal it reads or writes; these constexpr lookups turn
// the names into the table's message number and signal index at compile time, so a binding
// to a name the table does not have fails to compile (static_assert in the users).
namespace detail {
constexpr bool same_name(const char* a, const char* b) {
  while (*a != '\0' && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}
}  // namespace detail

/// One signal of one message: the message number (msg_of(id)) and the signal's index.
struct SignalRef {
  std::uint8_t msg = 0xFF;
  int sig = -1;
  constexpr bool valid() const { return msg != 0xFF && sig >= 0; }
};

/// Index in kMessages of the message named `msg` (e.g. "ROBOT_ENC"), or -1. Indices, not
/// pointers: GCC cannot evaluate a pointer comparison into the table as a constant expression
/// under -fsanitize=undefined.
constexpr int message_named(const char* msg) {
  for (int i = 0; i < static_cast<int>(sizeof(kMessages) / sizeof(kMessages[0])); ++i) {
    if (detail::same_name(kMessages[i].name, msg)) return i;
  }
  return -1;
}
/// Signal `sig` of message `msg` by name; !valid() if either is not in the table.
constexpr SignalRef signal_named(const char* msg, const char* sig) {
  const int m = message_named(msg);
  if (m < 0) return SignalRef{};
  for (int i = 0; i < kMessages[m].n_signals; ++i) {
    if (detail::same_name(kMessages[m].signals[i].name, sig)) return SignalRef{msg_of(kMessages[m].id), i};
  }
  return SignalRef{};
}

}  // namespace hal::can
