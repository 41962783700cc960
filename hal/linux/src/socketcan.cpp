#include "hal/linux/socketcan.hpp"

#include "hal/linux/ifname.hpp"

#include <net/if.h>  // before the linux/ headers (libc-compat)
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <linux/if_arp.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>

#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace hal::linux_can {

using hal::can::Io;

bool SocketCan::valid_ifname(const std::string& ifname, std::string* err) {
  const char* why = ifname_problem(ifname);
  if (why == nullptr) return true;
  if (err) *err = "interface name '" + ifname + "' " + why;
  return false;
}

namespace {
// Copies a name valid_ifname() accepted into ifr_name (NUL-terminated, never truncated).
void set_ifr_name(ifreq& ifr, const std::string& ifname) {
  std::memcpy(ifr.ifr_name, ifname.c_str(), ifname.size() + 1);
}

bool set_option(int fd, int level, int name, const void* v, socklen_t len, const char* what, std::string& error,
                int& err_no) {
  if (::setsockopt(fd, level, name, v, len) == 0) return true;
  err_no = errno;
  error = std::string("setsockopt(") + what + "): " + std::strerror(err_no);
  return false;
}
}  // namespace

SocketCan::~SocketCan() { close(); }

void SocketCan::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  rx_n_ = rx_pos_ = 0;
}

bool SocketCan::open(const std::string& ifname, const Filter* filters, int n_filters, bool receive_own) {
  close();
  ifname_ = ifname;
  if (!valid_ifname(ifname, &error_)) {
    errno_ = EINVAL;
    return false;
  }
  if (n_filters < 0 || n_filters > kMaxFilters) {
    errno_ = EINVAL;
    error_ = "open " + ifname + ": " + std::to_string(n_filters) + " filters (0.." + std::to_string(kMaxFilters) + ")";
    return false;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    errno_ = errno;
    error_ = std::string("socket(PF_CAN): ") + std::strerror(errno_);
    return false;
  }
  const unsigned idx = if_nametoindex(ifname.c_str());
  if (idx == 0U) {
    errno_ = errno;
    error_ = "no interface " + ifname + ": " + std::strerror(errno_);
    ::close(fd);
    return false;
  }
  bool ok = true;
  if (n_filters > 0) {
    can_filter f[kMaxFilters];
    for (int i = 0; i < n_filters; ++i) {
      f[i].can_id = filters[i].id & CAN_SFF_MASK;
      // match base frames only, data frames only
      f[i].can_mask = (filters[i].mask & CAN_SFF_MASK) | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    ok = set_option(fd, SOL_CAN_RAW, CAN_RAW_FILTER, f,
                    static_cast<socklen_t>(sizeof(can_filter) * static_cast<unsigned>(n_filters)), "CAN_RAW_FILTER",
                    error_, errno_);
  }
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  ok = ok && set_option(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask, "CAN_RAW_ERR_FILTER", error_,
                        errno_);
  const int own = receive_own ? 1 : 0;
  ok = ok && set_option(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own, "CAN_RAW_RECV_OWN_MSGS", error_,
                        errno_);
  const int on = 1;
  ok = ok && set_option(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on, "SO_TIMESTAMPNS", error_, errno_);
  if (!ok) {
    ::close(fd);
    return false;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(idx);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    errno_ = errno;
    error_ = "bind " + ifname + ": " + std::strerror(errno_);
    ::close(fd);
    return false;
  }
  fd_ = fd;
  return true;
}

namespace {
/// The errno of a read or write whose interface went down or away (Io::kDown).
bool interface_gone(int e) { return e == ENETDOWN || e == ENXIO; }

int wait_fd(int fd, short ev, int timeout_us) {
  pollfd p{fd, ev, 0};
  const int ms = timeout_us <= 0 ? 0 : (timeout_us + 999) / 1000;
  int r;
  do {
    r = ::poll(&p, 1, ms);
  } while (r < 0 && errno == EINTR);
  if (r > 0 && (p.revents & POLLERR) != 0) return -2;
  return r;
}
}  // namespace

namespace {
/// The can_frame of one frame to send (base-frame id, RTR flag, DLC at most 8).
can_frame can_frame_of(const hal::can::Frame& f) {
  can_frame cf{};
  cf.can_id = f.id & CAN_SFF_MASK;
  if ((f.flags & hal::can::kFlagRtr) != 0U) cf.can_id |= CAN_RTR_FLAG;
  cf.can_dlc = f.dlc > 8U ? 8U : f.dlc;
  std::memcpy(cf.data, f.data, 8);
  return cf;
}
}  // namespace

Io SocketCan::send(const hal::can::Frame& f, int timeout_us) {
  if (fd_ < 0) return Io::kError;
  const can_frame cf = can_frame_of(f);
  for (int attempt = 0; attempt < 2; ++attempt) {
    ++syscalls_;
    const ssize_t n = ::write(fd_, &cf, sizeof cf);
    if (n == static_cast<ssize_t>(sizeof cf)) return Io::kOk;
    errno_ = errno;
    if (interface_gone(errno_)) return Io::kDown;
    if (errno_ != ENOBUFS && errno_ != EAGAIN) return Io::kError;
    ++syscalls_;
    if (attempt == 0 && wait_fd(fd_, POLLOUT, timeout_us) <= 0) break;
  }
  ++tx_dropped_;
  return Io::kTimeout;
}

Io SocketCan::send_many(const hal::can::Frame* f, int n, int timeout_us, int* sent) {
  *sent = 0;
  if (fd_ < 0) return Io::kError;
  bool waited = false;
  while (*sent < n) {
    const int m = n - *sent < kTxBatch ? n - *sent : kTxBatch;
    can_frame cf[kTxBatch];
    iovec iov[kTxBatch];
    mmsghdr mm[kTxBatch];
    for (int i = 0; i < m; ++i) {
      cf[i] = can_frame_of(f[*sent + i]);
      iov[i] = iovec{&cf[i], sizeof cf[i]};
      mm[i] = mmsghdr{};
      mm[i].msg_hdr.msg_iov = &iov[i];
      mm[i].msg_hdr.msg_iovlen = 1;
    }
    ++syscalls_;
    const int k = ::sendmmsg(fd_, mm, static_cast<unsigned>(m), 0);
    if (k > 0) {
      *sent += k;
      continue;
    }
    errno_ = k < 0 ? errno : EAGAIN;  // (0 frames taken without an error: wait for space)
    if (errno_ == EINTR) continue;
    if (interface_gone(errno_)) return Io::kDown;
    if (errno_ != ENOBUFS && errno_ != EAGAIN) return Io::kError;
    ++syscalls_;
    if (waited || wait_fd(fd_, POLLOUT, timeout_us) <= 0) {
      tx_dropped_ += static_cast<std::uint32_t>(n - *sent);
      return Io::kTimeout;
    }
    waited = true;
  }
  return Io::kOk;
}

namespace {
/// The frame of one received can_frame (error frames flagged and counted by the caller).
hal::can::Frame frame_of(const can_frame& cf) {
  hal::can::Frame f{};
  if ((cf.can_id & CAN_ERR_FLAG) != 0U) {
    f.flags = hal::can::kFlagErr;
    f.id = cf.can_id & CAN_ERR_MASK;
  } else {
    f.id = cf.can_id & ((cf.can_id & CAN_EFF_FLAG) != 0U ? CAN_EFF_MASK : CAN_SFF_MASK);
    if ((cf.can_id & CAN_EFF_FLAG) != 0U) f.flags |= hal::can::kFlagExt;
    if ((cf.can_id & CAN_RTR_FLAG) != 0U) f.flags |= hal::can::kFlagRtr;
  }
  f.dlc = cf.can_dlc > 8U ? 8U : cf.can_dlc;
  std::memcpy(f.data, cf.data, 8);
  return f;
}

std::uint64_t timestamp_of(msghdr& msg) {
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ULL + static_cast<std::uint64_t>(ts.tv_nsec);
    }
  }
  return 0;
}
}  // namespace

int SocketCan::fill() {
  can_frame cf[kRxBatch];
  iovec iov[kRxBatch];
  alignas(cmsghdr) char ctrl[kRxBatch][CMSG_SPACE(sizeof(timespec))];
  mmsghdr mm[kRxBatch];
  for (int i = 0; i < kRxBatch; ++i) {
    iov[i] = iovec{&cf[i], sizeof cf[i]};
    mm[i] = mmsghdr{};
    mm[i].msg_hdr.msg_iov = &iov[i];
    mm[i].msg_hdr.msg_iovlen = 1;
    mm[i].msg_hdr.msg_control = ctrl[i];
    mm[i].msg_hdr.msg_controllen = sizeof ctrl[i];
  }
  int n;
  do {
    ++syscalls_;
    n = ::recvmmsg(fd_, mm, kRxBatch, MSG_DONTWAIT, nullptr);
  } while (n < 0 && errno == EINTR);
  if (n < 0) return -1;
  rx_n_ = rx_pos_ = 0;
  for (int i = 0; i < n; ++i) {
    if (mm[i].msg_len != sizeof(can_frame)) continue;  // not a classical frame: ignore
    rx_[rx_n_] = frame_of(cf[i]);
    if ((rx_[rx_n_].flags & hal::can::kFlagErr) != 0U) ++error_frames_;
    rx_ts_[rx_n_] = timestamp_of(mm[i].msg_hdr);
    ++rx_n_;
  }
  return rx_n_;
}

int SocketCan::spin_fill(int us) {
  const std::uint64_t end = now_us() + static_cast<std::uint64_t>(us);
  for (;;) {
    const int n = fill();
    if (n > 0) return n;
    if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK) {
      errno_ = errno;
      return -1;
    }
    if (now_us() >= end) return 0;  // n == 0 (only frames that are not classical) reads on too
  }
}

Io SocketCan::recv(hal::can::Frame& f, int timeout_us, std::uint64_t* ts_ns) {
  if (fd_ < 0) return Io::kError;
  // Frames are read from the kernel in batches (recvmmsg, up to kRxBatch per call) and handed
  // out one per call in arrival order. With nothing buffered and a timeout, the wait comes
  // first (poll returns at once when frames are queued), so a period's frames cost one poll
  // and one recvmmsg however many there are.
  bool waited = timeout_us <= 0;
  for (;;) {
    if (rx_pos_ < rx_n_) {
      f = rx_[rx_pos_];
      if (ts_ns != nullptr) *ts_ns = rx_ts_[rx_pos_];
      ++rx_pos_;
      return Io::kOk;
    }
    if (waited) {
      const int n = fill();
      if (n > 0) continue;
      if (n == 0) {  // only frames that are not classical frames: read on
        if (timeout_us <= 0) return Io::kTimeout;
        waited = false;
        continue;
      }
      errno_ = errno;
      if (interface_gone(errno_)) return Io::kDown;
      if (errno_ != EAGAIN && errno_ != EWOULDBLOCK) return Io::kError;
      if (timeout_us <= 0) return Io::kTimeout;
    }
    if (wait_ == Wait::kSpin) {
      const int spun = kSpinUs < timeout_us ? kSpinUs : timeout_us;
      const int n = spin_fill(spun);
      if (n > 0) continue;  // frames buffered: handed out at the top
      if (n < 0) return interface_gone(errno_) ? Io::kDown : Io::kError;
      if (spun == timeout_us) return Io::kTimeout;
      timeout_us -= spun;  // the rest of the wait sleeps
    }
    ++syscalls_;
    const int w = wait_fd(fd_, POLLIN, timeout_us);
    if (w == 0) return Io::kTimeout;
    if (w == -2) {  // pending socket error (ENETDOWN after the link went down)
      int err = 0;
      socklen_t len = sizeof err;
      getsockopt(fd_, SOL_SOCKET, SO_ERROR, &err, &len);
      errno_ = err;
      return err == ENETDOWN ? Io::kDown : Io::kError;
    }
    if (w < 0) return Io::kError;
    waited = true;
    timeout_us = 0;  // data ready: read what is there, never wait twice
  }
}

std::uint64_t SocketCan::now_us() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000ULL + static_cast<std::uint64_t>(ts.tv_nsec) / 1000ULL;
}

void SocketCan::sleep_us(int us) {
  if (us <= 0) return;
  // An absolute deadline: a signal that interrupts the sleep does not shorten it, and a
  // duration of a second or more never reaches tv_nsec (nanosleep refuses tv_nsec >= 1e9).
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  constexpr std::uint64_t kNsPerS = 1000000000U;
  const std::uint64_t add_ns = std::uint64_t{static_cast<unsigned>(us)} * std::uint64_t{1000U};
  const std::uint64_t end_ns =
      static_cast<std::uint64_t>(t.tv_sec) * kNsPerS + static_cast<std::uint64_t>(t.tv_nsec) + add_ns;
  const timespec until{static_cast<time_t>(end_ns / kNsPerS), static_cast<long>(end_ns % kNsPerS)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &until, nullptr) == EINTR) {}
}

bool SocketCan::link_up() const {
  if (!valid_ifname(ifname_)) return false;
  const int s = ::socket(AF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) return false;
  ifreq ifr{};
  set_ifr_name(ifr, ifname_);
  const bool ok = ::ioctl(s, SIOCGIFFLAGS, &ifr) == 0 && (ifr.ifr_flags & IFF_UP) != 0;
  ::close(s);
  return ok;
}

bool SocketCan::set_link(const std::string& ifname, bool up, std::string* err) {
  if (!valid_ifname(ifname, err)) return false;
  const int s = ::socket(AF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) {
    if (err) *err = std::strerror(errno);
    return false;
  }
  ifreq ifr{};
  set_ifr_name(ifr, ifname);
  bool ok = ::ioctl(s, SIOCGIFFLAGS, &ifr) == 0;
  if (ok) {
    if (up) ifr.ifr_flags = static_cast<short>(ifr.ifr_flags | IFF_UP);
    else ifr.ifr_flags = static_cast<short>(ifr.ifr_flags & ~IFF_UP);
    ok = ::ioctl(s, SIOCSIFFLAGS, &ifr) == 0;
  }
  if (!ok && err) *err = std::strerror(errno);
  ::close(s);
  return ok;
}

bool SocketCan::is_can_interface(const std::string& ifname) {
  if (!valid_ifname(ifname)) return false;
  const int s = ::socket(AF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (s < 0) return false;
  ifreq ifr{};
  set_ifr_name(ifr, ifname);
  const bool ok = ::ioctl(s, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family == ARPHRD_CAN;
  ::close(s);
  return ok;
}

bool SocketCan::create_vcan(const std::string& ifname, std::string* err) {
  // A valid name is at most 15 bytes, so the three attributes below need at most 48 of the
  // 256 bytes of `attrs`; add_attr still refuses anything that would not fit.
  if (!valid_ifname(ifname, err)) return false;
  const int s = ::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (s < 0) {
    if (err) *err = std::strerror(errno);
    return false;
  }
  struct {
    nlmsghdr nh;
    ifinfomsg ifi;
    char attrs[256];
  } req{};
  req.nh.nlmsg_len = NLMSG_LENGTH(sizeof(ifinfomsg));
  req.nh.nlmsg_type = RTM_NEWLINK;
  req.nh.nlmsg_flags = NLM_F_REQUEST | NLM_F_CREATE | NLM_F_EXCL | NLM_F_ACK;
  req.ifi.ifi_family = AF_UNSPEC;
  bool fits = true;
  auto add_attr = [&req, &fits](unsigned short type, const void* data, std::size_t len) -> rtattr* {
    if (NLMSG_ALIGN(req.nh.nlmsg_len) + RTA_SPACE(len) > sizeof req) {
      fits = false;
      return nullptr;
    }
    rtattr* a = reinterpret_cast<rtattr*>(reinterpret_cast<char*>(&req) + NLMSG_ALIGN(req.nh.nlmsg_len));
    a->rta_type = type;
    a->rta_len = static_cast<unsigned short>(RTA_LENGTH(len));
    if (len > 0) std::memcpy(RTA_DATA(a), data, len);
    req.nh.nlmsg_len = static_cast<unsigned>(NLMSG_ALIGN(req.nh.nlmsg_len) + RTA_ALIGN(a->rta_len));
    return a;
  };
  add_attr(IFLA_IFNAME, ifname.c_str(), ifname.size() + 1);
  rtattr* info = add_attr(IFLA_LINKINFO, nullptr, 0);
  add_attr(IFLA_INFO_KIND, "vcan", 5);
  if (!fits || info == nullptr) {
    if (err) *err = "create_vcan " + ifname + ": request does not fit its buffer";
    ::close(s);
    return false;
  }
  info->rta_len = static_cast<unsigned short>(reinterpret_cast<char*>(&req) + req.nh.nlmsg_len - reinterpret_cast<char*>(info));
  sockaddr_nl sa{};
  sa.nl_family = AF_NETLINK;
  bool ok = ::sendto(s, &req, req.nh.nlmsg_len, 0, reinterpret_cast<sockaddr*>(&sa), sizeof sa) >= 0;
  if (ok) {
    char buf[1024];
    const ssize_t n = ::recv(s, buf, sizeof buf, 0);
    const nlmsghdr* h = reinterpret_cast<const nlmsghdr*>(buf);
    ok = n >= static_cast<ssize_t>(sizeof(nlmsghdr));
    if (ok && h->nlmsg_type == NLMSG_ERROR) {
      const nlmsgerr* e = static_cast<const nlmsgerr*>(NLMSG_DATA(h));
      if (e->error != 0) {
        ok = false;
        if (err) *err = std::strerror(-e->error);
      }
    }
  } else if (err) {
    *err = std::strerror(errno);
  }
  ::close(s);
  return ok && set_link(ifname, true, err);
}

}  // namespace hal::linux_can
