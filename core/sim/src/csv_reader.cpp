#include "csv_reader.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "sightline/types.hpp"

namespace sightline::sim::detail {
namespace {

std::string trimmed(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return std::string(s.substr(first, last - first + 1));
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(trimmed(std::string_view(line).substr(
        start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return cells;
}

}  // namespace

std::optional<std::size_t> CsvFile::find(std::string_view name) const {
  for (std::size_t i = 0; i < header_.size(); ++i)
    if (header_[i] == name) return i;
  return std::nullopt;
}

std::size_t CsvFile::column(std::string_view name) const {
  if (const auto i = find(name)) return *i;
  std::string columns;
  for (const std::string& h : header_) columns += (columns.empty() ? "" : ",") + h;
  throw Error(name_ + ": missing column '" + std::string(name) + "' (its columns: " + columns +
              ")");
}

double CsvFile::number(std::size_t row, std::size_t column) const {
  const std::string& cell = cells_[row][column];
  const std::string where =
      name_ + ":" + std::to_string(lines_[row]) + ": column '" + header_[column] + "'";
  if (cell.empty()) throw Error(where + ": empty");
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(cell.c_str(), &end);
  if (end != cell.c_str() + cell.size()) throw Error(where + ": not a number: '" + cell + "'");
  if (!std::isfinite(v) || (errno == ERANGE && std::abs(v) > 1))
    throw Error(where + ": not a finite number: '" + cell + "'");
  return v;
}

CsvFile read_csv(const std::filesystem::path& path, const std::string& what) {
  CsvFile csv;
  csv.name_ = what + " " + path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(csv.name_ + " cannot be read");
  std::string text;
  int line_number = 0;
  while (std::getline(in, text)) {
    ++line_number;
    if (trimmed(text).empty()) continue;
    std::vector<std::string> cells = split(text);
    if (csv.header_.empty()) {
      csv.header_ = std::move(cells);
      continue;
    }
    if (cells.size() != csv.header_.size())
      throw Error(csv.name_ + ":" + std::to_string(line_number) + ": " +
                  std::to_string(cells.size()) + " cells for " +
                  std::to_string(csv.header_.size()) + " columns");
    csv.cells_.push_back(std::move(cells));
    csv.lines_.push_back(line_number);
  }
  if (csv.header_.empty())
    throw Error(csv.name_ + " is empty (a CSV file with a header row is expected)");
  return csv;
}

}  // namespace sightline::sim::detail
