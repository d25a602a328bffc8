#pragma once
// Tables as eval prints them: markdown for people (the README's and docs' tables are pasted from
// it), CSV for spreadsheets and plotting scripts.

#include <ostream>
#include <string>
#include <vector>

namespace fieldline::cli {

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  ///< each as long as `columns`
};

/// `| a | b |` rows under a `|---|` rule.
void write_markdown(const Table& table, std::ostream& out);
/// RFC 4180: comma-separated, a header row, fields with a comma, quote or line break quoted with
/// their quotes doubled, CRLF-free (\n) line ends.
void write_csv(const Table& table, std::ostream& out);

/// A number with `digits` decimals, "-" when not finite (markdown).
std::string fixed(double value, int digits);
/// A number as JSON prints it after round_to(value, unit), empty when not finite (CSV).
std::string csv_number(double value, double unit);

}  // namespace fieldline::cli
