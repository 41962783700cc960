// SocketCAN port (host only): an AF_CAN raw socket bound to one interface, with kernel
// filters (only this node's ids reach user space), error frames enabled, non-blocking I/O
// with explicit timeouts (poll, or busy-polling the socket), and interface down/up detection
// and control.
#pragma once

#include <cstdint>
#include <string>

#include "hal/can/frame.hpp"
#include "hal/can/port.hpp"

namespace hal::linux_can {

struct Filter {
  std::uint32_t id;
  std::uint32_t mask;
};

using hal::can::Io;

class SocketCan final : public hal::can::Port {
 public:
  static constexpr int kMaxFilters = 32;
  static constexpr int kRxBatch = 16;
  SocketCan() = default;
  SocketCan(const SocketCan&) = delete;
  SocketCan& operator=(const SocketCan&) = delete;
  ~SocketCan();

  /// Open and bind. `filters` (base-frame ids only; extended/RTR frames are filtered out by
  /// the kernel) may be empty = everything, at most kMaxFilters. Error frames (CAN_ERR_MASK)
  /// are always received and returned as frames with kFlagErr. Returns false with a message
  /// in error() for an invalid name, too many filters, or any socket option the kernel
  /// refuses (a socket whose filter did not take would receive every frame on the bus).
  bool open(const std::string& ifname, const Filter* filters, int n_filters, bool receive_own = false);
  void close();
  bool is_open() const { return fd_ >= 0; }

  /// Send one frame, waiting up to timeout_us for buffer space (ENOBUFS).
  Io send(const hal::can::Frame& f, int timeout_us) override;
  /// Send n frames in order in one sendmmsg(2) (up to kTxBatch per call): one system call for
  /// what send() needs n for. Where the kernel takes only a part (ENOBUFS), waits up to
  /// timeout_us for buffer space once and sends the rest; *sent = the frames sent, in order,
  /// the result that of the first frame not sent (kOk when all were).
  Io send_many(const hal::can::Frame* f, int n, int timeout_us, int* sent) override;
  static constexpr int kTxBatch = 16;
  /// Receive one frame within timeout_us (0 = poll once). ts_ns: kernel receive time.
  /// Frames are read from the kernel up to kRxBatch at a time and handed out in order.
  Io recv(hal::can::Frame& f, int timeout_us, std::uint64_t* ts_ns = nullptr) override;

  /// How recv waits when nothing is queued. kBlock sleeps in poll(2) until the kernel wakes
  /// the process. kSpin first reads the socket again and again without sleeping (recvmmsg
  /// with MSG_DONTWAIT) for up to kSpinUs: a frame that comes within it needs no wake-up
  /// (scheduler, and in a VM an inter-processor interrupt) between its arrival and its read,
  /// at the cost of a CPU kept busy meanwhile. After kSpinUs it sleeps in poll(2) like kBlock,
  /// so a peer that is slow (or has lost its CPU to another process) gets the CPU back.
  /// Only for a process that has a CPU to itself. Same frames and results either way.
  enum class Wait { kBlock, kSpin };
  /// How long a kSpin wait spins before it sleeps [us]. Under TCG a lockstep period is 300-750
  /// us with spinning waits on an idle host, so a peer with a CPU of its own answers within it
  /// (measured: at most 0.03 sleeps per period); a peer that is stopped, slow or lost its CPU
  /// costs at most this much spinning per wait.
  static constexpr int kSpinUs = 2000;
  void set_wait(Wait w) { wait_ = w; }
  Wait wait() const { return wait_; }

  /// Interface flags through SIOCGIFFLAGS.
  bool link_up() const override;
  std::uint64_t now_us() const override;
  /// Sleep `us` microseconds on CLOCK_MONOTONIC (any length; resumed after a signal).
  void sleep_us(int us) override;
  const std::string& ifname() const { return ifname_; }
  int last_errno() const { return errno_; }
  const std::string& error() const { return error_; }
  std::uint32_t error_frames() const { return error_frames_; }
  std::uint32_t tx_dropped() const { return tx_dropped_; }
  /// write / recvmmsg / poll calls made for frame I/O so far (the profile's system calls;
  /// under Wait::kSpin every empty read of a wait counts).
  std::uint64_t syscalls() const { return syscalls_; }

  /// Whether `ifname` can name a Linux network interface (hal/linux/ifname.hpp). Every entry point
  /// below refuses any other name (false, reason in `err`) instead of truncating it to
  /// IFNAMSIZ - 1 bytes and acting on whatever interface the truncated name names.
  static bool valid_ifname(const std::string& ifname, std::string* err = nullptr);
  /// Interface control (needs CAP_NET_ADMIN): bring `ifname` up or down (SIOCSIFFLAGS).
  static bool set_link(const std::string& ifname, bool up, std::string* err = nullptr);
  /// Whether an interface of that name exists and is a CAN device (ARPHRD_CAN).
  static bool is_can_interface(const std::string& ifname);
  /// Create a vcan interface through rtnetlink (RTM_NEWLINK, kind "vcan"), like
  /// `ip link add dev NAME type vcan`; needs CAP_NET_ADMIN and the vcan module. Used in the
  /// VM guest, whose busybox `ip` cannot add links.
  static bool create_vcan(const std::string& ifname, std::string* err = nullptr);

 private:
  /// Read what the kernel has queued (up to kRxBatch, never waiting) into the buffer: the
  /// number of frames buffered, or -1 with errno set.
  int fill();
  /// Wait::kSpin's busy part: fill() until frames (> 0), `us` elapsed (0) or an error (-1,
  /// errno_).
  int spin_fill(int us);
  int fd_ = -1;
  Wait wait_ = Wait::kBlock;
  hal::can::Frame rx_[kRxBatch] = {};
  std::uint64_t rx_ts_[kRxBatch] = {};
  int rx_n_ = 0, rx_pos_ = 0;
  std::string ifname_;
  std::string error_;
  int errno_ = 0;
  std::uint32_t error_frames_ = 0;
  std::uint32_t tx_dropped_ = 0;
  std::uint64_t syscalls_ = 0;
};

}  // namespace hal::linux_can
