#include "table.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "fieldline/config/result_json.hpp"

namespace fieldline::cli {

void write_markdown(const Table& table, std::ostream& out) {
  const auto row = [&](const std::vector<std::string>& cells) {
    out << "|";
    for (const std::string& cell : cells) out << " " << cell << " |";
    out << "\n";
  };
  row(table.columns);
  out << "|";
  for (std::size_t i = 0; i < table.columns.size(); ++i) out << "---|";
  out << "\n";
  for (const auto& cells : table.rows) row(cells);
}

namespace {
std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}
}  // namespace

void write_csv(const Table& table, std::ostream& out) {
  const auto row = [&](const std::vector<std::string>& cells) {
    for (std::size_t i = 0; i < cells.size(); ++i) out << (i ? "," : "") << csv_field(cells[i]);
    out << "\n";
  };
  row(table.columns);
  for (const auto& cells : table.rows) row(cells);
}

std::string fixed(double value, int digits) {
  if (!std::isfinite(value)) return "-";
  std::ostringstream text;
  text << std::fixed << std::setprecision(digits) << value;
  return text.str();
}

std::string csv_number(double value, double unit) {
  if (!std::isfinite(value)) return "";
  // nlohmann's shortest round-trip form: 0.9412, not 0.94120000000000004.
  return nlohmann::json(config::round_to(value, unit)).dump();
}

}  // namespace fieldline::cli
