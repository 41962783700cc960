// The text files the CAN runners exchange between processes: key/value result files
// (result.txt, node_result.txt, summary_can.txt) and the column-named CSV tables
// (plant.csv, node.csv). Readers parse from a stream, so the same code reads a file and a
// fuzzer's bytes (tests/unit/can/text_fuzz.cpp); writers produce a file whole or not at all.
#pragma once

#include <istream>
#include <map>
#include <string>
#include <vector>

namespace sim::can {

/// Key/value result files: `ok 0|1`, `headline TEXT`, `KEY NUMBER`, `text KEY TEXT`.
struct KvFile {
  std::string headline;
  bool ok = false;
  std::map<std::string, double> values;
  std::map<std::string, std::string> text;  ///< `text KEY VALUE...` lines (VM accelerator, reason)
  /// Reads every line of `in` (later lines win); a number that does not parse is 0.
  void parse(std::istream& in);
  /// parse() of the file at `path`; false when it cannot be opened.
  bool load(const std::string& path);
  /// The file's text: numbers with %.17g (exact), a key as one word (whitespace and control
  /// characters become '_'), control characters in any text become spaces, so no text can
  /// start a line of its own and forge a key.
  std::string serialize() const;
  /// A key as serialize() writes it: one word, whitespace and control characters as '_'.
  static std::string key_word(const std::string& k);
  /// serialize() written under a temporary name and renamed when complete.
  void save(const std::string& path) const;
};

/// Split one CSV line at commas (no quoting: the traces are numbers and plain names).
std::vector<std::string> split(const std::string& s);

/// A CSV table whose rows all have the header's width.
struct Table {
  std::vector<std::string> cols;
  std::vector<std::vector<std::string>> rows;
  /// Index of column `c`, or -1.
  int col(const std::string& c) const;
};

/// Reads a table from `in` (`name` for the messages). A process killed while writing leaves
/// a short (or unterminated) last row: it is dropped and reported in `note`. Any other row of
/// the wrong width makes the table unusable (false, reason in `err`).
bool parse_table(std::istream& in, const std::string& name, Table& t, std::string* err, std::string* note);
/// parse_table() of the file at `path` (false with "no FILE" when it cannot be opened).
bool load_table(const std::string& path, Table& t, std::string* err, std::string* note);

}  // namespace sim::can
