// Live progress of a long run: simulated time, × real time and ETA, about once a second.
//
// The sink is named by the environment, so a runner decides where its children report:
//   SIM_PROGRESS=tty:PATH    redraw one line in place ("\r"), for a terminal (e.g. /dev/tty)
//   SIM_PROGRESS=lines:PATH  append one line per update, "hil-progress <text>", for a file or a
//                            serial console that another process reads (the VM's ttyS0, which
//                            run_vm.sh turns into its own progress line)
//   unset                    nothing: a run off a terminal prints only its result line
// update() costs a counter test per period and a clock read every 64 periods. Host only.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace sim {

/// "12.3 / 30.0 s simulated, 0.45x real time, ETA 0:37" (total <= 0: no total and no ETA).
inline std::string progress_text(const std::string& label, double t_s, double total_s, double wall_s) {
  char b[192];
  const double xrt = wall_s > 0.0 ? t_s / wall_s : 0.0;
  if (total_s > 0.0 && xrt > 0.0) {
    const long eta = std::lround(std::fmax(0.0, total_s - t_s) / xrt);
    std::snprintf(b, sizeof b, "%s: %.1f / %.1f s simulated, %.2gx real time, ETA %ld:%02ld", label.c_str(), t_s,
                  total_s, xrt, eta / 60, eta % 60);
  } else {
    std::snprintf(b, sizeof b, "%s: %.1f s simulated, %.2gx real time", label.c_str(), t_s, xrt);
  }
  return b;
}

class Progress {
 public:
  using Clock = std::chrono::steady_clock;

  /// label: what the line calls the run; dt: the period; total_s <= 0: unknown length.
  void begin(const std::string& label, double dt, double total_s) {
    end();
    label_ = label;
    dt_ = dt;
    total_s_ = total_s;
    const char* e = std::getenv("SIM_PROGRESS");
    if (e == nullptr) return;
    const std::string spec(e);
    const std::size_t c = spec.find(':');
    if (c == std::string::npos) return;
    const std::string kind = spec.substr(0, c), path = spec.substr(c + 1);
    if ((kind != "tty" && kind != "lines") || path.empty()) return;
    tty_ = kind == "tty";
    f_ = std::fopen(path.c_str(), "a");
    t0_ = Clock::now();
    next_ = t0_ + std::chrono::seconds(1);
  }
  void update(std::uint32_t k) {
    if (f_ == nullptr || (k & 63U) != 0U) return;
    const auto now = Clock::now();
    if (now < next_) return;
    next_ = now + std::chrono::seconds(1);
    const double wall = std::chrono::duration<double>(now - t0_).count();
    const std::string s = progress_text(label_, static_cast<double>(k) * dt_, total_s_, wall);
    if (tty_) std::fprintf(f_, "\r\033[K%s", s.c_str());
    else std::fprintf(f_, "hil-progress %s\n", s.c_str());
    std::fflush(f_);
    drawn_ = true;
  }
  /// Clears a redrawn line and closes the sink.
  void end() {
    if (f_ == nullptr) return;
    if (tty_ && drawn_) std::fprintf(f_, "\r\033[K");
    std::fclose(f_);
    f_ = nullptr;
    drawn_ = false;
  }
  ~Progress() { end(); }
  Progress() = default;
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

 private:
  std::FILE* f_ = nullptr;
  bool tty_ = false, drawn_ = false;
  std::string label_;
  double dt_ = 0.0, total_s_ = 0.0;
  Clock::time_point t0_, next_;
};

}  // namespace sim
