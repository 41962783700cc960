// Whole-or-absent output files: the text goes to PATH.tmp, which is renamed to PATH only after
// every byte was written and the file closed without error. A crashed or killed writer leaves
// no half-written PATH behind (at worst a stale PATH.tmp). Host only.
#pragma once

#include <cstdio>
#include <string>

namespace sim {

/// Writes `body` to `path` atomically; false (and *err says why) when any step failed, in
/// which case `path` is untouched and the temporary file is removed.
inline bool write_file_atomic(const std::string& path, const std::string& body, std::string* err = nullptr) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (f == nullptr) {
    if (err != nullptr) *err = "cannot open " + tmp;
    return false;
  }
  const bool written = std::fwrite(body.data(), 1, body.size(), f) == body.size() && std::ferror(f) == 0;
  if (std::fclose(f) != 0 || !written) {
    std::remove(tmp.c_str());
    if (err != nullptr) *err = "writing " + tmp + " failed";
    return false;
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    if (err != nullptr) *err = "cannot rename " + tmp + " to " + path;
    return false;
  }
  return true;
}

}  // namespace sim
