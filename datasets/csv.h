#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ratvision::datasets {

/// One data row of a CSV file, with its 1-based line number for messages.
struct CsvRow {
  size_t line = 0;
  std::vector<std::string> fields;
};

/// Reads a comma-separated file. A UTF-8 byte order mark and blank lines are
/// skipped; a first line whose first field is not a number is taken as a
/// header and skipped.
std::vector<CsvRow> readCsv(const std::filesystem::path& path);

/// Parses field `column` of `row` as a number; throws an input error naming
/// file, line and column when it is missing or not a number.
double csvNumber(const std::filesystem::path& path, const CsvRow& row, size_t column);

/// As csvNumber, but the value must be a non-negative integer below `limit`.
size_t csvIndex(const std::filesystem::path& path, const CsvRow& row, size_t column,
                size_t limit, const char* what);

/// As csvNumber, but the value must be 1 (true) or 0 (false); `what` names
/// the flag in the message.
bool csvFlag(const std::filesystem::path& path, const CsvRow& row, size_t column, const char* what);

/// Throws an input error naming file and line when the row has more than
/// max_columns fields; layout names them for the message ("query,ref[,hard]").
void csvMaxColumns(const std::filesystem::path& path, const CsvRow& row, size_t max_columns,
                   const char* layout);

}  // namespace ratvision::datasets
