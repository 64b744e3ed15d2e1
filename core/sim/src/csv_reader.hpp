// Reading the CSV files of a recorded flight (telemetry, PX4's ulog2csv output, waypoints): a
// header row, then rows of cells; every error names the file, the line and the column. Private to
// the simulator.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sightline::sim::detail {

class CsvFile {
 public:
  std::size_t rows() const noexcept { return cells_.size(); }
  // The index of a column; a missing one is an Error naming the file and listing its columns.
  std::size_t column(std::string_view name) const;
  std::optional<std::size_t> find(std::string_view name) const;
  bool has(std::string_view name) const { return find(name).has_value(); }
  // The cell as a finite number (an Error "file:line: column 'x': ..." otherwise).
  double number(std::size_t row, std::size_t column) const;
  int line(std::size_t row) const { return lines_[row]; }
  const std::string& name() const noexcept { return name_; }
  const std::vector<std::string>& header() const noexcept { return header_; }

 private:
  friend CsvFile read_csv(const std::filesystem::path& path, const std::string& what);
  std::string name_;  // "<what> <path>"
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> cells_;
  std::vector<int> lines_;
};

// Reads the whole file; `what` names it in errors ("telemetry"). Blank lines are skipped; a row
// with another number of cells than the header is an Error.
CsvFile read_csv(const std::filesystem::path& path, const std::string& what);

}  // namespace sightline::sim::detail
