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
  /// The line is "(%010llu.%06llu) IF %03X#%02X..." exactly, formatted by hand into one buffer
  /// and written with one fwrite (a run logs every frame; printf per field cost more than the
  /// frame's own I/O in the VM).
  void write(std::uint64_t t_us, const hal::can::Frame& fr) {
    if (f_ == nullptr) return;
    static constexpr char kHex[] = "0123456789ABCDEF";
    char b[64 + kMaxIf];
    char* p = b;
    *p++ = '(';
    p = digits(p, t_us / 1000000ULL, 10);
    *p++ = '.';
    p = digits(p, t_us % 1000000ULL, 6);
    *p++ = ')';
    *p++ = ' ';
    for (std::size_t i = 0; i < if_.size() && i < kMaxIf; ++i) *p++ = if_[i];
    *p++ = ' ';
    const unsigned id = fr.id & 0x7FFU;
    *p++ = kHex[(id >> 8U) & 0xFU];
    *p++ = kHex[(id >> 4U) & 0xFU];
    *p++ = kHex[id & 0xFU];
    *p++ = '#';
    for (int i = 0; i < fr.dlc && i < 8; ++i) {
      *p++ = kHex[fr.data[i] >> 4U];
      *p++ = kHex[fr.data[i] & 0xFU];
    }
    *p++ = '\n';
    std::fwrite(b, 1, static_cast<std::size_t>(p - b), f_);
    ++frames_;
  }
  std::uint64_t frames() const { return frames_; }

 private:
  static constexpr std::size_t kMaxIf = 16;  ///< IFNAMSIZ: no interface name is longer
  /// v in decimal, zero-padded to at least `width` digits (as %0*llu).
  static char* digits(char* p, std::uint64_t v, int width) {
    char t[20];
    int n = 0;
    do {
      t[n++] = static_cast<char>('0' + v % 10U);
      v /= 10U;
    } while (v != 0U);
    for (int i = n; i < width; ++i) *p++ = '0';
    while (n > 0) *p++ = t[--n];
    return p;
  }
  std::FILE* f_ = nullptr;
  std::string if_;
  std::uint64_t frames_ = 0;
};

}  // namespace sim::can
