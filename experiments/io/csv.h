// CSV with a header row of names, numbers only. Reading is strict: a missing
// column, a ragged row, a field that is not a finite number is a ConfigError
// naming the file, the row (1-based, the header is row 1) and the column.
#pragma once

#include <string>
#include <vector>

#include "io/json_archive.h"

namespace fassmc {

struct CsvTable {
  std::string file;
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;

  // Index of a column; ConfigError "FILE: missing column NAME" otherwise.
  int Column(const std::string& name) const;
  bool HasColumn(const std::string& name) const;
};

CsvTable ReadCsv(const std::string& path);

// Header and rows to text with 17 significant digits.
std::string FormatCsv(const std::vector<std::string>& header,
                      const std::vector<std::vector<double>>& rows);

}  // namespace fassmc
