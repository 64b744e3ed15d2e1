#include "run_files.hpp"

#include <system_error>

#include "sightline/io.hpp"
#include "sightline/types.hpp"

namespace sightline::sim::detail {

void check_output_folder(const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error)
    throw Error("output folder " + dir.string() + " cannot be created: " + error.message());
  const std::filesystem::path probe = dir / ".sightline-write-check";
  try {
    write_file_atomically(probe, std::string_view("ok"));
  } catch (const Error&) {
    throw Error("output folder " + dir.string() + " is not writable");
  }
  std::filesystem::remove(probe, error);
}

CsvTable::CsvTable(std::vector<std::string> columns) : columns_(columns.size()) { row(columns); }

void CsvTable::row(const std::vector<std::string>& cells) {
  if (cells.size() != columns_)
    throw Error("CsvTable: a row has " + std::to_string(cells.size()) + " cells for " +
                std::to_string(columns_) + " columns");
  for (std::size_t i = 0; i < cells.size(); ++i) {
    text_ += cells[i];
    text_ += i + 1 < cells.size() ? ',' : '\n';
  }
}

}  // namespace sightline::sim::detail
