#include "datasets/csv.h"

#include <charconv>
#include <cmath>
#include <sstream>

#include "common/error.h"
#include "common/file_io.h"

namespace ratvision::datasets {
namespace {

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r");
  size_t e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

bool parseDouble(const std::string& s, double& out) {
  if (s.empty()) return false;
  const char* begin = s.data();
  if (*begin == '+') ++begin;
  auto [ptr, ec] = std::from_chars(begin, s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

std::string where(const std::filesystem::path& path, const CsvRow& row) {
  return path.string() + ":" + std::to_string(row.line);
}

}  // namespace

std::vector<CsvRow> readCsv(const std::filesystem::path& path) {
  std::istringstream in(readTextFile(path));
  std::vector<CsvRow> rows;
  std::string line;
  size_t line_no = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1 && line.starts_with("\xEF\xBB\xBF")) line.erase(0, 3);  // UTF-8 BOM
    if (trim(line).empty()) continue;
    CsvRow row{line_no, {}};
    size_t start = 0;
    while (true) {
      size_t comma = line.find(',', start);
      row.fields.push_back(trim(line.substr(start, comma - start)));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    double unused;
    if (first && !parseDouble(row.fields[0], unused)) {
      first = false;
      continue;  // header
    }
    first = false;
    rows.push_back(std::move(row));
  }
  return rows;
}

double csvNumber(const std::filesystem::path& path, const CsvRow& row, size_t column) {
  if (column >= row.fields.size()) {
    throwInput(where(path, row) + ": expected at least " + std::to_string(column + 1) +
               " columns, got " + std::to_string(row.fields.size()));
  }
  double value;
  if (!parseDouble(row.fields[column], value) || !std::isfinite(value)) {
    throwInput(where(path, row) + ": column " + std::to_string(column + 1) + " '" +
               abbreviate(row.fields[column]) + "' is not a number");
  }
  return value;
}

size_t csvIndex(const std::filesystem::path& path, const CsvRow& row, size_t column,
                size_t limit, const char* what) {
  double value = csvNumber(path, row, column);
  if (value < 0 || value != std::floor(value)) {
    throwInput(where(path, row) + ": " + what + " index '" + abbreviate(row.fields[column]) +
               "' must be a non-negative integer");
  }
  if (value >= static_cast<double>(limit)) {
    throwInput(where(path, row) + ": " + what + " index " + abbreviate(row.fields[column]) +
               " is beyond the sequence (" + std::to_string(limit) + " frames)");
  }
  return static_cast<size_t>(value);
}

bool csvFlag(const std::filesystem::path& path, const CsvRow& row, size_t column, const char* what) {
  // The text itself, so "1.0", "1e0" or "-0" are refused as the typos they are.
  const std::string& text = row.fields[column];
  if (text != "0" && text != "1") throwInput(where(path, row) + ": " + what + " '" + abbreviate(text) + "' must be 1 or 0");
  return text == "1";
}

void csvMaxColumns(const std::filesystem::path& path, const CsvRow& row, size_t max_columns,
                   const char* layout) {
  if (row.fields.size() > max_columns) {
    throwInput(where(path, row) + ": expected at most " + std::to_string(max_columns) + " columns (" +
               layout + "), got " + std::to_string(row.fields.size()));
  }
}

}  // namespace ratvision::datasets
