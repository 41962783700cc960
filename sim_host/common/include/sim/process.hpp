// Child processes for the host runners: started from an argument vector (never through a
// shell, so no file name or fault spec is ever parsed as a command), each wait bounded.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>
#include <vector>

namespace sim::process {

/// wait_for() results that are not an exit status.
inline constexpr int kTimedOut = 124;     ///< stopped after the timeout (as timeout(1) reports)
inline constexpr int kNotStarted = -1;    ///< no child: spawn() failed, nothing was waited for or killed
inline constexpr int kInterrupted = 130;  ///< stopped because this process got SIGINT/SIGTERM/SIGHUP

/// Grace period between SIGTERM and SIGKILL when a child is stopped: long enough for a VM
/// runner's trap to kill its QEMU, for a plant to bring its interface back up and write its
/// outputs.
inline constexpr double kStopGraceS = 10.0;

namespace detail {
inline volatile sig_atomic_t g_stop_signal = 0;
inline void on_stop_signal(int sig) { g_stop_signal = sig; }
}  // namespace detail

/// SIGINT, SIGTERM and SIGHUP no longer end this process: they set a flag that the period
/// loops (stop_requested) and wait_for poll, so every run ends through its normal exit path
/// with complete outputs, no child left and no interface left down. No SA_RESTART: a
/// blocking call returns EINTR and its loop looks at the flag.
inline void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = detail::on_stop_signal;
  sigemptyset(&sa.sa_mask);
  for (const int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &sa, nullptr);
}
/// The signal that asked this process to stop, or 0.
inline int stop_requested() { return detail::g_stop_signal; }

/// Starts argv[0] (looked up on PATH when it has no '/') with argv. stdout_path / stderr_path,
/// when not empty, receive the child's stdout / stderr (truncated). Returns the child's pid,
/// or -1 with `err` set when the fork failed; an exec failure is the child's exit status 127.
inline pid_t spawn(const std::vector<std::string>& argv, const std::string& stdout_path = {},
                   const std::string& stderr_path = {}, std::string* err = nullptr) {
  if (argv.empty()) {
    if (err) *err = "spawn: empty argument vector";
    return -1;
  }
  std::vector<std::string> copy = argv;
  std::vector<char*> cargv;
  for (auto& s : copy) cargv.push_back(s.data());
  cargv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    if (err) *err = std::string("fork: ") + std::strerror(errno);
    return -1;
  }
  if (pid == 0) {
    for (const int sig : {SIGINT, SIGTERM, SIGHUP}) signal(sig, SIG_DFL);  // the child installs its own
    auto redirect = [](const std::string& path, int fd) {
      if (path.empty()) return;
      const int f = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (f < 0 || dup2(f, fd) < 0) _exit(126);
      close(f);
    };
    redirect(stdout_path, STDOUT_FILENO);
    redirect(stderr_path, STDERR_FILENO);
    execvp(cargv[0], cargv.data());
    _exit(127);
  }
  return pid;
}

/// Stops the child `pid`: SIGTERM, then SIGKILL when it has not exited after grace_s; reaps it.
inline void stop_child(pid_t pid, double grace_s = kStopGraceS) {
  if (pid <= 0) return;
  kill(pid, SIGTERM);
  const auto t0 = std::chrono::steady_clock::now();
  int st = 0;
  for (;;) {
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid || (r < 0 && errno != EINTR)) return;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > grace_s) break;
    timespec ts{0, 2000000};
    nanosleep(&ts, nullptr);
  }
  kill(pid, SIGKILL);
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
}

/// Waits for the child `pid` at most timeout_s seconds, then stops it (stop_child: SIGTERM,
/// SIGKILL after the grace period). A stop signal to this process (install_stop_handlers)
/// stops the child the same way at once. Returns its exit status, 128 + signal when a
/// signal ended it, kTimedOut after the timeout, kInterrupted after a stop signal, or
/// kNotStarted for a pid that is not a child (<= 0): waitpid(-1) and kill(-1) would reap or
/// signal every process the caller may signal, so they are never called.
inline int wait_for(pid_t pid, double timeout_s, double grace_s = kStopGraceS) {
  if (pid <= 0) return kNotStarted;
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    int st = 0;
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
    if (r < 0 && errno != EINTR) return kNotStarted;
    if (stop_requested() != 0) {
      stop_child(pid, grace_s);
      return kInterrupted;
    }
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      stop_child(pid, grace_s);
      return kTimedOut;
    }
    timespec ts{0, 2000000};
    nanosleep(&ts, nullptr);
  }
}

/// spawn() + wait_for(): the exit status, kTimedOut, or kNotStarted (err says why).
inline int run(const std::vector<std::string>& argv, double timeout_s, const std::string& stdout_path = {},
               const std::string& stderr_path = {}, std::string* err = nullptr) {
  const pid_t pid = spawn(argv, stdout_path, stderr_path, err);
  return wait_for(pid, timeout_s);
}

}  // namespace sim::process
