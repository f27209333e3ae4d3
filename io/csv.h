// CSV with a header row of names, numbers only, separated by commas,
// semicolons or tabs (whichever the header uses, in that order of
// preference); blank lines and lines starting with `#` are skipped. Reading
// is strict: a missing column, a ragged row, a field that is not a finite
// number is a ConfigError naming the file, the row (the file's line, from 1)
// and the column.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/json_archive.h"

namespace fassmc {

struct CsvTable {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;  // the file's line of each row
  int header_line = 0;
  char separator = ',';

  // Index of a column; ConfigError "FILE: missing column NAME" otherwise.
  int Column(const std::string& name) const;
  bool HasColumn(const std::string& name) const;
};

// Bad input beyond these (the bound in the message): file size, header
// columns, data rows.
inline constexpr std::uintmax_t kMaxCsvBytes = std::uintmax_t{4} << 30;
inline constexpr size_t kMaxCsvColumns = 1000;
inline constexpr size_t kMaxCsvRows = 10000000;

CsvTable ReadCsv(const std::string& path);

// `s` without leading and trailing spaces, tabs and carriage returns.
std::string Trim(const std::string& s);

// The header line, and one row with 17 significant digits appended to *out.
std::string CsvHeaderLine(const std::vector<std::string>& header);
void AppendCsvRow(const double* values, size_t n, std::string* out);

// Header and rows to text with 17 significant digits.
std::string FormatCsv(const std::vector<std::string>& header,
                      const std::vector<std::vector<double>>& rows);

}  // namespace fassmc
