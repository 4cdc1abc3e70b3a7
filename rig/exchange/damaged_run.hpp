// The flag of a run whose recording was imported damaged (`rig import --accept-damaged`,
// rig/exchange/run_import.hpp): the run plan's kDamagedRecordingKey holds the decoder's account of
// what was lost, and every place that shows the run shows it (rig query runs / run, rig report).
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "db/records.hpp"

namespace imurig::exchange {

inline constexpr std::string_view kDamagedRecordingKey = "damaged_recording";

/// What the decoder found lost, when the run's recording was imported damaged.
inline std::optional<std::string> damaged_recording(const db::RunRecord& run) {
  const std::string key(kDamagedRecordingKey);
  if (!run.plan.is_object() || !run.plan.contains(key) || !run.plan.at(key).is_string()) {
    return std::nullopt;
  }
  return run.plan.at(key).get<std::string>();
}

/// "DAMAGED RECORDING (…)", the label the run carries wherever it is shown.
inline std::string damaged_label(const std::string& what) {
  return "DAMAGED RECORDING (" + what + ")";
}

/// The run's exit reason with the damage label appended when there is one.
inline std::string reason_with_damage(const db::RunRecord& run) {
  const auto damaged = damaged_recording(run);
  if (!damaged) return run.exit_reason;
  return run.exit_reason.empty() ? damaged_label(*damaged)
                                 : run.exit_reason + "; " + damaged_label(*damaged);
}

/// The same in SQL over a runs row aliased `alias` (for queries that list runs).
inline std::string reason_with_damage_sql(std::string_view alias) {
  const std::string a(alias);
  const std::string extract =
      "json_extract(" + a + ".plan, '$." + std::string(kDamagedRecordingKey) + "')";
  return "CASE WHEN " + extract + " IS NULL THEN " + a + ".exit_reason WHEN " + a +
         ".exit_reason = '' THEN 'DAMAGED RECORDING (' || " + extract + " || ')' ELSE " + a +
         ".exit_reason || '; DAMAGED RECORDING (' || " + extract + " || ')' END";
}

}  // namespace imurig::exchange
