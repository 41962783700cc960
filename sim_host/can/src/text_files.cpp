#include "sim/can/text_files.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/atomic_file.hpp"

namespace sim::can {

void KvFile::parse(std::istream& in) {
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("headline ", 0) == 0) {
      headline = line.substr(9);
    } else if (line.rfind("ok ", 0) == 0) {
      ok = line.substr(3) == "1";
    } else if (line.rfind("text ", 0) == 0) {
      const std::size_t sp = line.find(' ', 5);
      if (sp != std::string::npos) text[line.substr(5, sp - 5)] = line.substr(sp + 1);
    } else {
      std::istringstream ls(line);
      std::string k;
      std::string v;
      // "ok", "headline" and "text" name the lines above, never a number: a value under
      // such a name (e.g. "ok\t1") would read back as that line.
      if (ls >> k >> v && k != "ok" && k != "headline" && k != "text") values[k] = std::strtod(v.c_str(), nullptr);
    }
  }
}

bool KvFile::load(const std::string& path) {
  std::ifstream f(path);
  if (!f) return false;
  parse(f);
  return true;
}

namespace {
// Every character below `first_kept` (and DEL) becomes `with`.
std::string replace_below(const std::string& s, unsigned char first_kept, char with) {
  std::string o = s;
  for (char& ch : o)
    if (static_cast<unsigned char>(ch) < first_kept || ch == 0x7F) ch = with;
  return o;
}
// Text on one line: control characters become spaces.
std::string one_line(const std::string& s) { return replace_below(s, 0x20, ' '); }
}  // namespace

std::string KvFile::key_word(const std::string& k) { return replace_below(k, 0x21, '_'); }

std::string KvFile::serialize() const {
  std::ostringstream o;
  o.precision(17);
  o << "ok " << (ok ? 1 : 0) << "\nheadline " << one_line(headline) << '\n';
  char num[32];
  for (const auto& [k, v] : values) {
    std::snprintf(num, sizeof num, "%.17g", v);
    o << key_word(k) << ' ' << num << '\n';
  }
  for (const auto& [k, v] : text) o << "text " << key_word(k) << ' ' << one_line(v) << '\n';
  return o.str();
}

void KvFile::save(const std::string& path) const { (void)write_file_atomic(path, serialize()); }

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

int Table::col(const std::string& c) const {
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (cols[i] == c) return static_cast<int>(i);
  return -1;
}

bool parse_table(std::istream& in, const std::string& name, Table& t, std::string* err, std::string* note) {
  std::string line;
  if (!std::getline(in, line)) {
    if (err) *err = name + " is empty";
    return false;
  }
  t.cols = split(line);
  std::size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    const bool terminated = !in.eof();
    std::vector<std::string> r = split(line);
    if (r.size() != t.cols.size() || !terminated) {
      if (in.peek() == std::istream::traits_type::eof()) {
        if (note) *note += (note->empty() ? "" : "; ") + name + ": incomplete last row (line " + std::to_string(lineno) + ", " +
                           std::to_string(r.size()) + " of " + std::to_string(t.cols.size()) + " columns) dropped";
        break;
      }
      if (err) *err = name + " line " + std::to_string(lineno) + ": " + std::to_string(r.size()) + " columns, the header has " +
                      std::to_string(t.cols.size());
      return false;
    }
    t.rows.push_back(std::move(r));
  }
  return true;
}

bool load_table(const std::string& path, Table& t, std::string* err, std::string* note) {
  std::ifstream f(path);
  const std::string name = std::filesystem::path(path).filename().string();
  if (!f) {
    if (err) *err = "no " + name;
    return false;
  }
  return parse_table(f, name, t, err, note);
}

}  // namespace sim::can
