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
inline constexpr int kTimedOut = 124;   ///< killed after the timeout (as timeout(1) reports)
inline constexpr int kNotStarted = -1;  ///< no child: spawn() failed, nothing was waited for or killed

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

/// Waits for the child `pid` at most timeout_s seconds, then kills it (SIGKILL) and reaps it.
/// Returns its exit status, 128 + signal when it was killed by a signal, kTimedOut after the
/// timeout, or kNotStarted for a pid that is not a child (<= 0): waitpid(-1) and kill(-1)
/// would reap or signal every process the caller may signal, so they are never called.
inline int wait_for(pid_t pid, double timeout_s) {
  if (pid <= 0) return kNotStarted;
  const auto t0 = std::chrono::steady_clock::now();
  for (;;) {
    int st = 0;
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
    if (r < 0 && errno != EINTR) return kNotStarted;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      kill(pid, SIGKILL);
      waitpid(pid, &st, 0);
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
