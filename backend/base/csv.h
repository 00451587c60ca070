// Minimal CSV writing and reading (RFC 4180 quoting) for tables and logs.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

namespace s2c {

std::string csv_escape(const std::string& field);
std::string csv_line(const std::vector<std::string>& fields);
// Parses CSV text into rows of fields (handles quotes, embedded commas/newlines).
std::vector<std::vector<std::string>> csv_parse(const std::string& text);

// Appends rows to a CSV file, writing the header when the file is new. Each
// row is flushed, so an interrupted run keeps every completed row.
class CsvAppender {
 public:
  CsvAppender(const std::string& path, const std::vector<std::string>& header);
  ~CsvAppender();
  CsvAppender(const CsvAppender&) = delete;
  CsvAppender& operator=(const CsvAppender&) = delete;
  void row(const std::vector<std::string>& fields);

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
};

}  // namespace s2c
