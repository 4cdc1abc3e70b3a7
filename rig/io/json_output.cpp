#include "rig/io/json_output.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace imurig::io {

namespace {

Cell cell_of(const nlohmann::ordered_json& v) {
  if (v.is_null()) return std::monostate{};
  if (v.is_number_integer()) return v.get<std::int64_t>();
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return std::string(v.get<bool>() ? "true" : "false");
  return v.dump();  // nested array or object: compact JSON text in one cell
}

void add_keys(const nlohmann::ordered_json& object, std::vector<std::string>& keys) {
  for (const auto& [key, value] : object.items()) {
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
  }
}

}  // namespace

ResultTable table_from_json(const nlohmann::ordered_json& records) {
  if (!records.is_array() && !records.is_object()) {
    ResultTable t({{"value"}});
    t.add_row({cell_of(records)});
    return t;
  }
  const nlohmann::ordered_json rows =
      records.is_array() ? records : nlohmann::ordered_json::array({records});
  std::vector<std::string> keys;
  for (const auto& row : rows) {
    if (row.is_object()) add_keys(row, keys);
  }
  if (keys.empty()) keys.push_back("value");
  std::vector<Column> columns;
  for (const std::string& k : keys) columns.push_back({k});
  ResultTable t(columns);
  for (const auto& row : rows) {
    std::vector<Cell> cells;
    for (const std::string& k : keys) {
      if (!row.is_object()) {
        cells.push_back(k == "value" ? cell_of(row) : Cell{});
      } else {
        cells.push_back(row.contains(k) ? cell_of(row.at(k)) : Cell{});
      }
    }
    t.add_row(std::move(cells));
  }
  return t;
}

void write_json_result(std::ostream& out, const nlohmann::ordered_json& records,
                       OutputFormat format) {
  switch (format) {
    case OutputFormat::kJson:
      out << records.dump(2) << '\n';
      return;
    case OutputFormat::kJsonLines:
      if (records.is_array()) {
        for (const auto& r : records) out << r.dump() << '\n';
      } else {
        out << records.dump() << '\n';
      }
      return;
    case OutputFormat::kCsv:
    case OutputFormat::kTable:
      table_from_json(records).write(out, format);
      return;
  }
}

}  // namespace imurig::io
