#include "io/csv.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "io/files.h"

namespace fassmc {
namespace {

// The fields of a line between separators (one after a trailing separator too).
std::vector<std::string> SplitFields(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, sep)) out.push_back(field);
  if (!line.empty() && line.back() == sep) out.emplace_back();
  return out;
}

// The file's text with a UTF-8 byte-order mark dropped and every line ended
// by LF (CR LF and a bare CR end lines as LF does).
std::string UnifiedText(const std::string& path) {
  std::string text = ReadTextFile(path, "CSV file", kMaxCsvBytes);
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
  std::string unified;
  unified.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\r') {
      unified += '\n';
      if (i + 1 < text.size() && text[i + 1] == '\n') ++i;
    } else {
      unified += text[i];
    }
  }
  return unified;
}

// The separator the header uses: ',' where it has one, else ';', else a tab,
// else ','.
char SeparatorOf(const std::string& header) {
  return header.find(',') != std::string::npos    ? ','
         : header.find(';') != std::string::npos  ? ';'
         : header.find('\t') != std::string::npos ? '\t'
                                                  : ',';
}

// The header, line `row`: the separator and the column names, at most
// kMaxCsvColumns, each given and none twice.
void ReadHeader(const std::string& line, int row, CsvTable* t) {
  const std::string& path = t->file;
  t->header_line = row;
  t->separator = SeparatorOf(line);
  for (const auto& f : SplitFields(line, t->separator)) t->header.push_back(Trim(f));
  if (t->header.size() > kMaxCsvColumns) {
    throw ConfigError(path + ": row " + std::to_string(row) + ": " + std::to_string(t->header.size()) +
                      " columns, more than the limit of " + std::to_string(kMaxCsvColumns));
  }
  for (size_t i = 0; i < t->header.size(); ++i) {
    if (t->header[i].empty()) {
      throw ConfigError(path + ": row " + std::to_string(row) + ": column " + std::to_string(i + 1) + " has no name");
    }
    for (size_t j = 0; j < i; ++j) {
      if (t->header[j] == t->header[i]) {
        throw ConfigError(path + ": row " + std::to_string(row) + ": column \"" + t->header[i] + "\" appears twice (columns " +
                          std::to_string(j + 1) + " and " + std::to_string(i + 1) + ")");
      }
    }
  }
}

// A data row, line `row`: one finite number per column, at most kMaxCsvRows
// rows.
void ReadDataRow(const std::string& line, int row, CsvTable* t) {
  const std::string& path = t->file;
  if (t->rows.size() == kMaxCsvRows) {
    throw ConfigError(path + ": row " + std::to_string(row) + ": more than the limit of " +
                      std::to_string(kMaxCsvRows) + " data rows");
  }
  const auto fields = SplitFields(line, t->separator);
  if (fields.size() != t->header.size()) {
    std::ostringstream os;
    os << path << ": row " << row << ": expected " << t->header.size() << " fields, got " << fields.size();
    throw ConfigError(os.str());
  }
  std::vector<double> values(fields.size());
  for (size_t i = 0; i < fields.size(); ++i) {
    const std::string f = Trim(fields[i]);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(f.c_str(), &end);
    if (f.empty() || end != f.c_str() + f.size() || !std::isfinite(v)) {
      std::ostringstream os;
      os << path << ": row " << row << ", column " << t->header[i] << ": expected a finite number, got \"" << f << "\"";
      throw ConfigError(os.str());
    }
    values[i] = v;
  }
  t->rows.push_back(std::move(values));
  t->lines.push_back(row);
}

}  // namespace

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

int CsvTable::Column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  throw ConfigError(file + ": row " + std::to_string(header_line) + " (the header): missing column \"" + name + "\"");
}

bool CsvTable::HasColumn(const std::string& name) const {
  for (const auto& h : header) {
    if (h == name) return true;
  }
  return false;
}

CsvTable ReadCsv(const std::string& path) {
  std::istringstream in(UnifiedText(path));
  CsvTable t;
  t.file = path;
  std::string line;
  int row = 0;
  // Blank lines and comments (#) are skipped; the first other line is the header.
  while (std::getline(in, line)) {
    if (row == std::numeric_limits<int>::max()) throw ConfigError(path + ": more lines than an int counts");
    ++row;
    const std::string trimmed = Trim(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    if (t.header.empty()) {
      ReadHeader(line, row, &t);
    } else {
      ReadDataRow(line, row, &t);
    }
  }
  if (t.header.empty()) throw ConfigError(path + ": empty file (expected a header row of column names)");
  return t;
}

std::string CsvHeaderLine(const std::vector<std::string>& header) {
  std::string out;
  for (size_t i = 0; i < header.size(); ++i) {
    if (i) out += ',';
    out += header[i];
  }
  return out + '\n';
}

void AppendCsvRow(const double* values, size_t n, std::string* out) {
  for (size_t i = 0; i < n; ++i) {
    if (i) *out += ',';
    *out += FormatExact(values[i]);
  }
  *out += '\n';
}

std::string FormatCsv(const std::vector<std::string>& header,
                      const std::vector<std::vector<double>>& rows) {
  std::string out;
  out.reserve((rows.size() + 1) * header.size() * 24);
  out += CsvHeaderLine(header);
  for (const auto& r : rows) AppendCsvRow(r.data(), r.size(), &out);
  return out;
}

}  // namespace fassmc
