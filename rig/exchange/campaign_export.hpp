// `rig export campaign`: a campaign as a directory (docs/exchange.md):
//   manifest.json   {"format": "imurig-campaign-export", "version": 1, "campaign": {...},
//                    "sequence": {"file", "sha256"}, "runs": [one entry per run attempt with its
//                    directory, status and files (name, bytes, sha256, rows)], "files": [...]}
//   sequence.toml   the campaign's exact sequence text (its SHA-256 is the stored one)
//   runs.csv        one row per run attempt
//   run-<campaign_run_number>-a<attempt>/   each attempt as `rig export run` writes it
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "db/store.hpp"

namespace imurig::exchange {

inline constexpr int kCampaignExportVersion = 1;

/// Writes the campaign into `dir` (which must exist); returns the manifest as written.
nlohmann::json export_campaign(db::Store& store, const db::CampaignRecord& campaign,
                               const std::filesystem::path& dir);

/// The campaign named by `spec`: its numeric id, a uuid prefix (≥ 4 characters) or its exact
/// name (the newest when several share it); "last" is the newest campaign. Throws
/// std::runtime_error naming `spec` when none matches.
db::CampaignRecord resolve_campaign(db::Store& store, const std::string& spec);

}  // namespace imurig::exchange
