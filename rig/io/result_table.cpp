#include "rig/io/result_table.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace imurig::io {
namespace {

std::string text_cell(const Cell& cell, int precision) {
  if (std::holds_alternative<std::string>(cell)) return std::get<std::string>(cell);
  if (std::holds_alternative<double>(cell)) {
    // Fixed notation with `precision` decimals, exactly rounded like printf's %.*f; to_chars
    // writes into the stack buffer without a format string to parse per cell.
    const double v = std::get<double>(cell);
    char buf[400];  // DBL_MAX in fixed notation with up to 60 decimals
    const std::to_chars_result r =
        std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, std::min(precision, 60));
    if (r.ec == std::errc()) return std::string(buf, r.ptr);
    return fmt::format("{:.{}f}", v, precision);
  }
  if (std::holds_alternative<std::int64_t>(cell))
    return std::to_string(std::get<std::int64_t>(cell));
  return "-";
}

// Appends one CSV field to `out` (no temporary strings: a listing of thousands of rows is
// written from one buffer).
void append_csv_cell(std::string& out, const Cell& cell) {
  char buf[32];
  if (std::holds_alternative<double>(cell)) {
    out.append(buf, std::to_chars(buf, buf + sizeof buf, std::get<double>(cell)).ptr);
    return;
  }
  if (std::holds_alternative<std::int64_t>(cell)) {
    out.append(buf, std::to_chars(buf, buf + sizeof buf, std::get<std::int64_t>(cell)).ptr);
    return;
  }
  if (!std::holds_alternative<std::string>(cell)) return;
  const std::string& s = std::get<std::string>(cell);
  if (s.find_first_of(",\"\n\r") == std::string::npos) {
    out += s;
    return;
  }
  out += '"';
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

bool right_aligned(const Cell& cell) {
  return !std::holds_alternative<std::string>(cell);
}

}  // namespace

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string quoted = "\"";
  for (char c : s) quoted += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

OutputFormat parse_output_format(std::string_view text) {
  if (text == "table") return OutputFormat::kTable;
  if (text == "csv") return OutputFormat::kCsv;
  if (text == "json") return OutputFormat::kJson;
  if (text == "jsonl") return OutputFormat::kJsonLines;
  throw std::invalid_argument("--format: '" + std::string(text) +
                              "' is not one of table, csv, json, jsonl");
}

Cell number_or_missing(double value) {
  if (std::isnan(value)) return std::monostate{};
  return value;
}

void ResultTable::add_row(std::vector<Cell> row) {
  if (row.size() != columns_.size()) {
    throw std::invalid_argument(fmt::format("result table row has {} cells, the table {} columns",
                                            row.size(), columns_.size()));
  }
  rows_.push_back(std::move(row));
}

void ResultTable::write(std::ostream& out, OutputFormat format) const {
  switch (format) {
    case OutputFormat::kTable:
      write_table(out);
      return;
    case OutputFormat::kCsv:
      write_csv(out);
      return;
    case OutputFormat::kJson:
      write_json(out);
      return;
    case OutputFormat::kJsonLines:
      write_json_lines(out);
      return;
  }
}

void ResultTable::write_table(std::ostream& out) const {
  const std::size_t columns = columns_.size();
  std::vector<std::size_t> width(columns);
  std::vector<std::string> texts;  // row-major, one allocation for the cells' handles
  texts.reserve(rows_.size() * columns);
  for (std::size_t c = 0; c < columns; ++c) width[c] = columns_[c].name.size();
  for (const auto& row : rows_) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      texts.push_back(text_cell(row[c], columns_[c].precision));
      width[c] = std::max(width[c], texts.back().size());
    }
  }
  // Padding by appends, not by a formatted string per cell: a long listing is mostly padding.
  auto append_padded = [](std::string& line, const std::string& text, std::size_t w, bool right) {
    const std::size_t pad = w > text.size() ? w - text.size() : 0;
    if (right) line.append(pad, ' ');
    line += text;
    if (!right) line.append(pad, ' ');
  };
  std::string header, rule;
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    const bool right = !rows_.empty() && right_aligned(rows_.front()[c]);
    if (c) header += "  ";
    append_padded(header, columns_[c].name, width[c], right);
    rule += (c ? "  " : "") + std::string(width[c], '-');
  }
  std::string text = header + '\n' + rule + '\n';
  std::size_t line_width = 0;
  for (std::size_t w : width) line_width += w + 2;
  text.reserve(text.size() + rows_.size() * (line_width + 1));
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    for (std::size_t c = 0; c < columns; ++c) {
      if (c) text += "  ";
      append_padded(text, texts[r * columns + c], width[c], right_aligned(rows_[r][c]));
    }
    while (text.back() == ' ') text.pop_back();  // the header line ends in '\n', never ' '
    text += '\n';
  }
  out.write(text.data(), static_cast<std::streamsize>(text.size()));  // one write (write_csv)
}

void ResultTable::write_csv(std::ostream& out) const {
  // One buffer and one write: per-field stream insertions cost as much as the query behind a
  // listing of thousands of rows (docs/results.md, Scale).
  std::string text;
  text.reserve(64 * (rows_.size() + 1) * std::max<std::size_t>(1, columns_.size()) / 4);
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    if (c) text += ',';
    text += columns_[c].name;
  }
  text += '\n';
  for (const auto& row : rows_) {
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c) text += ',';
      append_csv_cell(text, row[c]);
    }
    text += '\n';
  }
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

nlohmann::ordered_json ResultTable::row_object(const std::vector<Cell>& row) const {
  nlohmann::ordered_json object = nlohmann::ordered_json::object();
  for (std::size_t c = 0; c < row.size(); ++c) {
    const Cell& cell = row[c];
    if (std::holds_alternative<std::string>(cell)) {
      object[columns_[c].name] = std::get<std::string>(cell);
    } else if (std::holds_alternative<double>(cell)) {
      object[columns_[c].name] = std::get<double>(cell);
    } else if (std::holds_alternative<std::int64_t>(cell)) {
      object[columns_[c].name] = std::get<std::int64_t>(cell);
    } else {
      object[columns_[c].name] = nullptr;
    }
  }
  return object;
}

void ResultTable::write_json(std::ostream& out) const {
  nlohmann::ordered_json array = nlohmann::ordered_json::array();
  for (const auto& row : rows_) array.push_back(row_object(row));
  out << array.dump(2) << '\n';
}

void ResultTable::write_json_lines(std::ostream& out) const {
  for (const auto& row : rows_) out << row_object(row).dump() << '\n';
}

}  // namespace imurig::io
