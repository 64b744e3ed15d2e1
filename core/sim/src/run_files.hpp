// A run's tables and its output folder: CSV tables of formatted cells, and the check that a
// folder can be written before a run starts. Private to the simulator.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace sightline::sim::detail {

// Makes the folder and checks it can be written, before a run starts (an Error naming it otherwise;
// nothing is left behind).
void check_output_folder(const std::filesystem::path& dir);

// A CSV table: a header, then rows of already formatted cells.
class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> columns);
  void row(const std::vector<std::string>& cells);  // must have one cell per column
  const std::string& text() const noexcept { return text_; }

 private:
  std::size_t columns_;
  std::string text_;
};

}  // namespace sightline::sim::detail
