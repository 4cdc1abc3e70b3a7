// What `rig report` is asked for: a run or a campaign, from one argument.
//  - "campaign:<id>"       the campaign with that database id;
//  - "campaign:<text>"     a campaign by uuid prefix (≥ 4 characters) or exact name;
//  - anything else         a run as analysis::resolve_run accepts it (run number, run uuid
//                          prefix, "last"), or else a campaign by uuid prefix or exact name.
// When a bare argument names both a run and a campaign (a run number equal to a campaign's name,
// a hex prefix of both a run and a campaign uuid), nothing is guessed: the error lists both and
// says to write "campaign:..." or a longer prefix. Several campaigns of one name are an error
// that lists their ids.
#pragma once

#include <string_view>
#include <variant>

#include "db/store.hpp"

namespace imurig::report {

using ReportTarget = std::variant<db::RunRecord, db::CampaignRecord>;

/// The campaign named by `spec` (without the "campaign:" prefix): an id when `by_id`, else a
/// uuid prefix or a name. nullopt when nothing matches; throws std::runtime_error when several do.
std::optional<db::CampaignRecord> find_campaign(db::Store& store, std::string_view spec,
                                                bool by_id);

/// Throws std::runtime_error for no match or an ambiguity (both listed).
ReportTarget resolve_report_target(db::Store& store, std::string_view spec);

}  // namespace imurig::report
