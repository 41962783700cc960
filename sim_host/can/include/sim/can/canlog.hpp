// can.log writer in candump `-l` format: "(sssssssssss.uuuuuu) IFACE III#HEXDATA" per frame,
// replayable with canplayer. In lockstep the timestamps are simulated time (period k at
// k*dt, frames within a period 1 µs apart in bus order), so two runs give identical files.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "hal/can/frame.hpp"

namespace sim::can {

class CanLog {
 public:
  CanLog() = default;
  CanLog(const CanLog&) = delete;
  CanLog& operator=(const CanLog&) = delete;
  ~CanLog() { close(); }

  bool open(const std::string& path, const std::string& ifname) {
    close();
    f_ = std::fopen(path.c_str(), "w");
    if_ = ifname;
    return f_ != nullptr;
  }
  void close() {
    if (f_ != nullptr) std::fclose(f_);
    f_ = nullptr;
  }
  /// Frame at time t_us (simulated or wall, microseconds).
  void write(std::uint64_t t_us, const hal::can::Frame& fr) {
    if (f_ == nullptr) return;
    std::fprintf(f_, "(%010llu.%06llu) %s %03X#", static_cast<unsigned long long>(t_us / 1000000ULL),
                 static_cast<unsigned long long>(t_us % 1000000ULL), if_.c_str(), fr.id & 0x7FFU);
    for (int i = 0; i < fr.dlc && i < 8; ++i) std::fprintf(f_, "%02X", fr.data[i]);
    std::fputc('\n', f_);
    ++frames_;
  }
  std::uint64_t frames() const { return frames_; }

 private:
  std::FILE* f_ = nullptr;
  std::string if_;
  std::uint64_t frames_ = 0;
};

}  // namespace sim::can
