// Minimal JSON writer for scenario.json / summary.json / timing.json (host only).
// Numbers are printed with %.17g (NaN/Inf become null, which is valid JSON).
#pragma once

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/atomic_file.hpp"

namespace sim {

class Json {
 public:
  Json& begin_object(const char* key = nullptr) { return open(key, '{'); }
  Json& end_object() { return close('}'); }
  Json& begin_array(const char* key = nullptr) { return open(key, '['); }
  Json& end_array() { return close(']'); }

  Json& kv(const char* key, double v) { prefix(key); number(v); return *this; }
  Json& kv(const char* key, int v) { prefix(key); out_ += std::to_string(v); return *this; }
  Json& kv(const char* key, long v) { prefix(key); out_ += std::to_string(v); return *this; }
  Json& kv(const char* key, long long v) { prefix(key); out_ += std::to_string(v); return *this; }
  Json& kv(const char* key, unsigned v) { prefix(key); out_ += std::to_string(v); return *this; }
  Json& kv(const char* key, unsigned long v) { prefix(key); out_ += std::to_string(v); return *this; }
  Json& kv(const char* key, unsigned long long v) { prefix(key); out_ += std::to_string(v); return *this; }
  Json& kv(const char* key, bool v) { prefix(key); out_ += v ? "true" : "false"; return *this; }
  Json& kv(const char* key, const std::string& v) { prefix(key); str(v); return *this; }
  Json& kv(const char* key, const char* v) { prefix(key); str(v); return *this; }
  Json& kv(const char* key, const std::vector<double>& v) {
    begin_array(key);
    for (double x : v) value(x);
    return end_array();
  }
  template <typename Vec>
  Json& kv_vec(const char* key, const Vec& v, int n) {
    begin_array(key);
    for (int i = 0; i < n; ++i) value(static_cast<double>(v[i]));
    return end_array();
  }
  /// std::array (indexed by size_t) as a JSON array.
  template <typename T, std::size_t N>
  Json& kv_vec(const char* key, const std::array<T, N>& v) {
    begin_array(key);
    for (const T& x : v) value(static_cast<double>(x));
    return end_array();
  }
  Json& value(double v) { prefix(nullptr); number(v); return *this; }
  Json& value(const std::string& v) { prefix(nullptr); str(v); return *this; }

  const std::string& text() const { return out_; }

  /// Whole or absent (sim::write_file_atomic); throws when the file cannot be written.
  void save(const std::string& path) const {
    std::string err;
    if (!write_file_atomic(path, out_ + "\n", &err)) throw std::runtime_error(err);
  }

 private:
  Json& open(const char* key, char c) {
    prefix(key);
    out_ += c;
    first_.push_back(true);
    return *this;
  }
  Json& close(char c) {
    first_.pop_back();
    out_ += '\n';
    out_.append(2 * first_.size(), ' ');
    out_ += c;
    return *this;
  }
  void prefix(const char* key) {
    if (!first_.empty()) {
      if (!first_.back()) out_ += ',';
      first_.back() = false;
      out_ += '\n';
      out_.append(2 * first_.size(), ' ');
    }
    if (key != nullptr) {
      str(key);
      out_ += ": ";
    }
  }
  void number(double v) {
    if (!std::isfinite(v)) {
      out_ += "null";
      return;
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    out_ += buf;
  }
  void str(const std::string& s) {
    out_ += '"';
    // RFC 8259: '"', '\\' and every control character below 0x20 must be escaped.
    for (char ch : s) {
      const auto u = static_cast<unsigned char>(ch);
      if (ch == '"' || ch == '\\') {
        out_ += '\\';
        out_ += ch;
      } else if (ch == '\n') {
        out_ += "\\n";
      } else if (ch == '\r') {
        out_ += "\\r";
      } else if (ch == '\t') {
        out_ += "\\t";
      } else if (u < 0x20) {
        static const char* hex = "0123456789abcdef";
        out_ += "\\u00";
        out_ += hex[u >> 4U];
        out_ += hex[u & 0xFU];
      } else {
        out_ += ch;
      }
    }
    out_ += '"';
  }
  std::string out_;
  std::vector<bool> first_;
};

}  // namespace sim
