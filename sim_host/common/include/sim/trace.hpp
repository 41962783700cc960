// CSV trace writer: a header row, then one row per control period, every value printed as
// the shortest decimal that reads back to the same double (std::to_chars), so a reader can
// re-integrate the plant from the logged states and inputs without loss. Every CSV of a run
// (trace.csv, plant.csv, node.csv) is written by put_number: an in-process trace and a CAN
// trace of the same run are the same text.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

namespace sim {

/// Room put_number needs: the longest shortest-round-trip double ("-2.2250738585072014e-308").
constexpr std::size_t kNumberChars = 32;

/// Writes v at p (no terminator) and returns the end: the shortest text that strtod reads back
/// as exactly v; nan, -nan, inf and -inf as printf writes them. About 8x faster than %.17g.
inline char* put_number(char* p, double v) {
  if (v != v) {
    const char* t = std::signbit(v) ? "-nan" : "nan";
    while (*t != 0) *p++ = *t++;
    return p;
  }
  return std::to_chars(p, p + kNumberChars, v).ptr;
}

/// One CSV row of numbers into `line` (reused buffer), newline included.
inline void csv_line(std::string& line, const std::vector<double>& values) {
  line.resize(values.size() * (kNumberChars + 1) + 1);
  char* p = line.data();
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) *p++ = ',';
    p = put_number(p, values[i]);
  }
  *p++ = '\n';
  line.resize(static_cast<std::size_t>(p - line.data()));
}

class TraceWriter {
 public:
  TraceWriter() = default;
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;
  ~TraceWriter() { close(); }

  void open(const std::string& path, const std::vector<std::string>& columns) {
    close();
    f_ = std::fopen(path.c_str(), "w");
    if (f_ == nullptr) throw std::runtime_error("cannot write " + path);
    columns_ = columns.size();
    for (std::size_t i = 0; i < columns.size(); ++i) {
      std::fprintf(f_, "%s%s", i ? "," : "", columns[i].c_str());
    }
    std::fputc('\n', f_);
  }

  /// One row; the number of values must equal the number of columns.
  void row(const std::vector<double>& values) {
    if (values.size() != columns_) throw std::logic_error("trace row has wrong column count");
    csv_line(line_, values);
    std::fwrite(line_.data(), 1, line_.size(), f_);
  }

  void close() {
    if (f_ != nullptr) std::fclose(f_);
    f_ = nullptr;
  }

 private:
  std::FILE* f_ = nullptr;
  std::size_t columns_ = 0;
  std::string line_;
};

}  // namespace sim
