// Fixture system of the CAN machinery (node 7): a 1-DOF inertia with an encoder and a torque
// motor, and a PD position node on the HAL, run by fw::app::ControlLoop. Its pieces follow
// docs/architecture.md "Scenario structure" exactly like the three thesis systems, so the CAN
// path (vcan / VM, faults, can.log, traces) is tested independently of their progress.
#pragma once

#include <cmath>
#include <cstdint>

#include "fw/core/eigen.hpp"
#include "hal/devices.hpp"
#include "hal/status.hpp"

namespace sim::can::fixture {

// 1. messages
struct SensorMsg {
  std::int32_t counts = 0;  ///< 4096 counts/rev
  std::uint8_t valid = 1;
};
struct ActuatorMsg {
  std::int32_t torque_mNm = 0;
};

// 2. plant (double, RK4)
struct PlantParams {
  double J = 0.02, b = 0.05, tau_max = 2.0;
};

class Plant {
 public:
  using Params = PlantParams;
  explicit Plant(const Params& p = Params{}) : p_(p) {}
  SensorMsg sense() const {
    SensorMsg m;
    m.counts = static_cast<std::int32_t>(std::lround(th_ * 4096.0 / (2.0 * M_PI)));
    return m;
  }
  void actuate(const ActuatorMsg& a) {
    tau_ = std::fmax(-p_.tau_max, std::fmin(p_.tau_max, a.torque_mNm * 1e-3));
  }
  void advance(double dt) {
    const int n = 4;
    const double h = dt / n;
    for (int i = 0; i < n; ++i) {
      auto f = [&](double, double w) { return (tau_ - p_.b * w) / p_.J; };
      const double k1w = f(0, w_), k1t = w_;
      const double k2w = f(0, w_ + 0.5 * h * k1w), k2t = w_ + 0.5 * h * k1w;
      const double k3w = f(0, w_ + 0.5 * h * k2w), k3t = w_ + 0.5 * h * k2w;
      const double k4w = f(0, w_ + h * k3w), k4t = w_ + h * k3w;
      th_ += h / 6 * (k1t + 2 * k2t + 2 * k3t + k4t);
      w_ += h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w);
    }
  }
  double theta() const { return th_; }
  double omega() const { return w_; }
  double tau() const { return tau_; }

 private:
  Params p_;
  double th_ = 0, w_ = 0, tau_ = 0;
};

// 3. node (firmware style: HAL only, no heap, pure step)
template <typename S>
class Node {
 public:
  struct Measurement {
    std::int32_t counts = 0;
  };
  using Command = ActuatorMsg;
  struct Internals {
    S q = S(0), qd = S(0), ref = S(0), tau = S(0);
  };
  Node(hal::Encoder& enc, hal::MotorDac& dac, S dt) : enc_(enc), dac_(dac), dt_(dt) {}

  hal::Status read(Measurement& m) {
    const hal::Sample<std::int32_t> s = enc_.read();
    if (s.ok()) m.counts = s.value;
    return s.status;
  }
  bool step(const Measurement& m, Command& c) {
    const S q = S(m.counts) * S(2.0 * M_PI / 4096.0);
    const S qd = ready_ ? (q - q_prev_) / dt_ : S(0);
    q_prev_ = q;
    ready_ = true;
    ++k_;
    const S ref = S(k_) * dt_ >= S(0.05) ? S(1) : S(0);
    S tau = S(4) * (ref - q) - S(0.4) * qd;
    if (tau > S(1.5)) tau = S(1.5);
    if (tau < S(-1.5)) tau = S(-1.5);
    if (!(tau == tau)) return false;
    in_ = Internals{q, qd, ref, tau};
    const S v = tau * S(1000);
    c.torque_mNm = static_cast<std::int32_t>(v >= S(0) ? v + S(0.5) : v - S(0.5));
    return true;
  }
  Command safe_command() const { return Command{}; }
  hal::Status write(const Command& c) { return dac_.write(c.torque_mNm); }
  void on_recover(const Measurement& m) {
    q_prev_ = S(m.counts) * S(2.0 * M_PI / 4096.0);
  }
  const Internals& internals() const { return in_; }

 private:
  hal::Encoder& enc_;
  hal::MotorDac& dac_;
  S dt_;
  S q_prev_ = S(0);
  bool ready_ = false;
  std::uint32_t k_ = 0;
  Internals in_{};
};

// 4. in-process backends
class InprocEnc final : public hal::Encoder {
 public:
  void set(const SensorMsg& m) { m_ = m; }
  hal::Sample<std::int32_t> read() override {
    hal::Sample<std::int32_t> s;
    s.value = m_.counts;
    s.status = m_.valid ? hal::Status::kOk : hal::Status::kInvalid;
    return s;
  }

 private:
  SensorMsg m_{};
};
class InprocDac final : public hal::MotorDac {
 public:
  hal::Status write(std::int32_t v) override {
    cmd_.torque_mNm = v;
    return hal::Status::kOk;
  }
  const ActuatorMsg& cmd() const { return cmd_; }

 private:
  ActuatorMsg cmd_{};
};

}  // namespace sim::can::fixture
