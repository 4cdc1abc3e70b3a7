// `rig import`: a recording made elsewhere joins the database as a run (docs/exchange.md):
//  - FILE.bin (any case): a module recording file copied from the SD card. The exact bytes are
//    stored (RecordingSource::kImport, CRC-32 computed and checked by the store); the file must
//    decode (header and gyro samples) or it is refused before anything is stored, and decode
//    complete (firmware-protocol/recording_reader.hpp ReadReport::complete) unless
//    accept_damaged, which flags the run (damaged_run.hpp). Devices (module id, firmware,
//    BNO055 revision) come from its header. A recording `rig run` pulls is not imported: an
//    interrupted one is kept as PROTOCOL.md §7.5 intends.
//  - FILE.csv: the samples CSV layout (rig/io/recording_csv.hpp). The exact text is stored, marked
//    decode_summary {"format": "imurig-samples-csv"} so the pipeline parses it
//    (rig/analysis/recorded_samples.hpp); format_version 1 is that layout's version.
// Each import adds one run to a campaign of RigKind::kImport: a new one (named by `campaign`, or
// "import <file name>"), or the newest import campaign of that name when one exists. The truth
// has one of two layouts, told apart by its header:
//  - the exported truth.csv (truth_csv.hpp, method "import"): one sample per gyro sample at the
//    same time stamps; its summary (reference field b0) comes from the file's "# imurig-truth"
//    line; the pipeline computes every metric of the paper's study;
//  - an attitude series t_s,qw,qx,qy,qz[,moving] (attitude_truth.hpp, method "import-attitude",
//    BROAD's layout): on its own clock, scored by nearest timestamp with BROAD's metric
//    (rig/analysis/orientation_metrics.hpp names the stored metrics).
// Everything is read and checked before the first write, so a refused import stores nothing.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/store.hpp"
#include "rig/common/version.hpp"
#include "rig/exchange/damaged_run.hpp"
#include "rig/exchange/truth_csv.hpp"

namespace imurig::exchange {

struct ImportOptions {
  std::filesystem::path file;  // .bin or .csv
  std::string name;            // run name; empty: the file's stem
  std::string campaign;        // empty: a new campaign "import <file name>"
  db::RunKind kind = db::RunKind::kRotation;
  double rate_dps = 0.0;  // main table rate, informational (0: unknown / static)
  std::optional<std::filesystem::path> truth;
  std::string program_version = imurig::program_version();
  /// Store a .bin that the decoder does not mark complete (the run is flagged as damaged).
  bool accept_damaged = false;
};

/// Fewer gyro samples than this (or no time between them) are refused: nothing to analyse.
inline constexpr std::size_t kMinImportGyroSamples = 2;

struct ImportResult {
  db::RunRecord run;  // as stored (status recorded)
  db::CampaignId campaign = 0;
  bool new_campaign = false;
  std::optional<db::TruthId> truth;
  std::size_t gyro_samples = 0;
  /// The same bytes were stored already (find_stored_duplicate): `run` is that run, nothing new
  /// was stored except a truth it lacked.
  bool reused = false;
};

/// The file (and truth) read, decoded and checked: everything the store needs, nothing written.
struct PreparedImport {
  std::vector<std::uint8_t> bytes;
  std::string file_name;
  std::uint32_t crc32 = 0;
  int format_version = 1;
  nlohmann::json decode_summary = nlohmann::json::object();
  db::DeviceIdentity devices;
  std::size_t gyro_samples = 0;
  double record_s = 0.0;
  std::optional<TruthFile> truth;
  std::optional<std::string> damaged;  // what the decoder found lost (--accept-damaged)
};

/// Reads and checks (the `rig import` CLI calls it before opening the database, so a refused
/// import does not even create one). Throws std::runtime_error naming the file (and the line for
/// CSV) when it cannot be read, has an unknown extension, does not decode or parse, or the truth
/// does not match the gyro samples; std::invalid_argument for options (a static run with a truth, a
/// negative rate).
PreparedImport prepare_import(const ImportOptions& options);

/// A stored run whose recording has exactly these bytes (CRC-32 and size select the candidates,
/// the bytes decide), or nullopt.
std::optional<db::RunRecord> find_stored_duplicate(db::Store& store,
                                                   const PreparedImport& prepared);

/// An import campaign is never left `running` (a bare `rig resume` would take it for an
/// interrupted rig campaign): after each import it is `stopped`, and later imports still add to
/// it. No-op for other campaigns.
void settle_import_campaign(db::Store& store, db::CampaignId campaign);

/// Stores a prepared import: campaign (new or existing), run, recording, truth. A recording
/// already stored (find_stored_duplicate) is not stored again: that run is returned (reused).
ImportResult store_import(db::Store& store, const ImportOptions& options,
                          const PreparedImport& prepared);

/// prepare_import then store_import.
ImportResult import_recording(db::Store& store, const ImportOptions& options);

}  // namespace imurig::exchange
