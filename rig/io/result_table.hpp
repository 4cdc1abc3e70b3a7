// A table of results rendered as an aligned text table, CSV or JSON: the one output path of every
// `rig` command that prints results (`--format table|csv|json|jsonl`). JSON is an array of objects
// keyed by column name, numbers as numbers (shortest round-trip), missing values as null: stable
// for scripts. JSON lines (jsonl) is the same objects, one per line, for streaming tools (jq -c,
// pandas read_json(lines=True)).
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

namespace imurig::io {

enum class OutputFormat { kTable, kCsv, kJson, kJsonLines };

/// Parses "table", "csv", "json" or "jsonl"; throws std::invalid_argument naming the value
/// otherwise.
OutputFormat parse_output_format(std::string_view text);

/// One CSV field (RFC 4180): as is, or quoted with inner quotes doubled when it holds a comma,
/// quote or line break.
std::string csv_field(const std::string& s);

using Cell = std::variant<std::monostate, std::string, double, std::int64_t>;

struct Column {
  std::string name;
  int precision = 3;  // decimals of doubles in the text table (CSV and JSON keep every digit)
};

class ResultTable {
 public:
  explicit ResultTable(std::vector<Column> columns) : columns_(std::move(columns)) {}

  /// Appends a row; throws std::invalid_argument if it has the wrong number of cells.
  void add_row(std::vector<Cell> row);

  const std::vector<Column>& columns() const { return columns_; }
  const std::vector<std::vector<Cell>>& rows() const { return rows_; }

  void write(std::ostream& out, OutputFormat format) const;
  void write_table(std::ostream& out) const;
  void write_csv(std::ostream& out) const;
  void write_json(std::ostream& out) const;
  void write_json_lines(std::ostream& out) const;

 private:
  nlohmann::ordered_json row_object(const std::vector<Cell>& row) const;

  std::vector<Column> columns_;
  std::vector<std::vector<Cell>> rows_;
};

/// A double that may be missing (NaN becomes a missing cell).
Cell number_or_missing(double value);

}  // namespace imurig::io
