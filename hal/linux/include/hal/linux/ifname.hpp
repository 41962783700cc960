// What Linux accepts as a network interface name (the kernel's dev_valid_name): 1..15 bytes
// (IFNAMSIZ - 1), none of them '/', ':', whitespace or a control character, not "." or "..".
// Header-only and socket-free, so the command-line parsers refuse a bad --bus vcan:IF with
// the same rule the SocketCAN port applies before every ioctl and netlink request.
#pragma once

#include <net/if.h>

#include <string>

namespace hal::linux_can {

/// nullptr when `ifname` is a valid interface name, else what is wrong with it.
inline const char* ifname_problem(const std::string& ifname) {
  if (ifname.empty()) return "is empty";
  if (ifname.size() >= IFNAMSIZ) return "is longer than 15 bytes (IFNAMSIZ - 1)";
  if (ifname == "." || ifname == "..") return "is . or ..";
  for (const char c : ifname) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '/' || c == ':' || u <= 0x20U || u == 0x7FU) return "contains '/', ':', a space or a control character";
  }
  return nullptr;
}

}  // namespace hal::linux_can
