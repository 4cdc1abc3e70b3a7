// The host directory behind a simulated SD card (`rig run --sim --sd-dir`, `rig resume --sim`,
// `rig sim --sd-dir`, `rig module --sim-dir`; docs/robustness.md, "Data safety"). rig uses a
// directory as a card only when it
//  - does not exist (it is created), or is empty, or
//  - carries rig's marker file kSdCardMarker, or
//  - holds nothing but card files, i.e. files the simulated card itself names ("R0000001.IMR",
//    "R0000001.INF": the firmware's recording and summary files, recording_table.hpp); such a
//    directory is adopted (an older rig's card) and marked.
// Anything else — a file instead of a directory, a directory holding other files or folders —
// is an error naming the path, and nothing in it is touched. On a card rig removes only card
// files, never anything else that may have been put there.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string_view>

namespace imurig::sim {

inline constexpr std::string_view kSdCardMarker = ".imurig-sim-sd";

/// "R" + 7 digits + ".IMR" or ".INF": a name the simulated card gives its files.
bool is_card_file_name(std::string_view name);

enum class SdCardClaim { kCreated, kEmpty, kMarked, kAdopted };

/// Checks and marks `dir` as above; `option` names it in errors (e.g. "--sd-dir"). Throws
/// std::invalid_argument naming option, path and the first entry that is not the card's.
SdCardClaim claim_sd_card_dir(const std::filesystem::path& dir, std::string_view option);

/// Removes the card files of a claimed card (a fresh card for a simulated campaign); other
/// entries stay. Returns how many were removed.
std::size_t clear_sd_card(const std::filesystem::path& dir);

/// The default card of a command that keeps it between invocations: <temp>/<stem>-<uid>, per
/// user. Throws std::invalid_argument when it exists as a symbolic link or is not the user's.
std::filesystem::path default_sd_card_dir(std::string_view stem);

}  // namespace imurig::sim
