// Internal to the store (store*.cpp): the column lists of the SELECTs that read campaigns and
// runs, and the functions that turn such a row into a record, so every reader agrees.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include <nlohmann/json.hpp>

#include "db/records.hpp"
#include "db/sqlite.hpp"

namespace imurig::db::detail {

inline constexpr std::string_view kCampaignColumns =
    "id, uuid, name, operator, notes, rig_kind, sequence_path, sequence_text, sequence_sha256, "
    "failure_policy, rig_config, seed, program_version, status, status_reason, created_at, "
    "ended_at";

inline constexpr std::string_view kRunColumns =
    "id, uuid, run_number, campaign_id, campaign_run_number, attempt, name, kind, rate_dps, "
    "revolutions, record_s, plan, seed, status, exit_reason, turntable_id, turntable_firmware, "
    "module_serial, module_firmware, sensor_firmware, devices, created_at, started_at, ended_at";

CampaignRecord read_campaign(const Statement& st);
RunRecord read_run(const Statement& st);

/// Seeds are unsigned 64-bit; SQLite integers are signed: the bits are stored unchanged, so a
/// seed ≥ 2^63 reads as negative in plain sqlite3.
std::int64_t seed_to_sql(std::uint64_t seed);
std::optional<std::uint64_t> seed_from_sql(const std::optional<std::int64_t>& value);

/// Compact JSON text with sorted keys (nlohmann objects are ordered maps).
std::string json_text(const nlohmann::json& value);
nlohmann::json parse_json_column(const Statement& st, int column);

}  // namespace imurig::db::detail
