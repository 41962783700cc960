// CSV trace writer: a header row, then one row per control period, every value printed
// with %.17g so a reader can re-integrate the plant from the logged states and inputs
// without loss.
#pragma once

#include <cstdio>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

namespace sim {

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
    for (std::size_t i = 0; i < values.size(); ++i) {
      std::fprintf(f_, "%s%.17g", i ? "," : "", values[i]);
    }
    std::fputc('\n', f_);
  }

  void close() {
    if (f_ != nullptr) std::fclose(f_);
    f_ = nullptr;
  }

 private:
  std::FILE* f_ = nullptr;
  std::size_t columns_ = 0;
};

}  // namespace sim
