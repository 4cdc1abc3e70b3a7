// `--format` for commands whose result is naturally JSON (a record or a list of records: `rig
// module`, `rig ports`, `rig table`, `rig import`, `rig db`): JSON as it is, JSON lines (one
// record per line), and for table and CSV the same records flattened into an io::ResultTable
// (nested values as compact JSON text). docs/cli.md.
#pragma once

#include <ostream>

#include <nlohmann/json.hpp>

#include "rig/io/result_table.hpp"

namespace imurig::io {

/// An array of objects → one row per object, the columns the union of their keys in order of
/// first appearance (missing → empty). An object → one row, a column per key. A scalar → one
/// column "value".
ResultTable table_from_json(const nlohmann::ordered_json& records);

/// Writes `records` in `format`: json (indented), jsonl (an array's elements one per line, else
/// the value on one line), csv and table through table_from_json.
void write_json_result(std::ostream& out, const nlohmann::ordered_json& records,
                       OutputFormat format);

}  // namespace imurig::io
