#include "rig/exchange/run_import.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <vector>

#include "firmware-protocol/crc32.hpp"
#include "rig/analysis/pipeline.hpp"
#include "rig/analysis/recorded_samples.hpp"
#include "rig/exchange/attitude_truth.hpp"
#include "rig/exchange/truth_csv.hpp"
#include "rig/io/recording_csv.hpp"
#include "rig/io/text_file.hpp"
#include "rig/module/recording_decoder.hpp"

namespace imurig::exchange {
namespace {

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open for reading");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(path.string() + ": read error");
  return bytes;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

double span_s(const std::vector<TriadSample>& s) {
  return s.size() < 2 ? 0.0 : ns_to_s(s.back().t_ns - s.front().t_ns);
}

// Devices from a recording header: the same text forms the campaign engine writes
// (campaign_engine.cpp check_devices), the module id as hex; an all-zero id is unknown.
db::DeviceIdentity header_devices(const fw::rec::RecordingHeader& h) {
  db::DeviceIdentity d;
  const bool known =
      std::any_of(h.module_id.begin(), h.module_id.end(), [](std::uint8_t b) { return b != 0; });
  if (known) {
    for (std::uint8_t b : h.module_id) d.module_serial += fmt::format("{:02x}", b);
  }
  if (h.firmware.major != 0 || h.firmware.minor != 0 || h.firmware.patch != 0) {
    d.module_firmware =
        fmt::format("{}.{}.{}", h.firmware.major, h.firmware.minor, h.firmware.patch);
  }
  if (h.sensor.sw_revision != 0 || h.sensor.bootloader_version != 0) {
    d.sensor_firmware =
        fmt::format("sw {:04x} bl {:02x}", h.sensor.sw_revision, h.sensor.bootloader_version);
  }
  d.details = {{"recording_id", h.recording_id},
               {"recording_name", std::string(h.name.view())},
               {"chip_id", h.sensor.chip_id}};
  return d;
}

// A module file the decoder does not mark complete (truncated, a block that fails its CRC,
// garbage after the final block, never closed) is refused unless the user accepts it.
void refuse_damaged(const ImportOptions& o, const fw::rec::ReadReport& report) {
  if (o.accept_damaged) return;
  throw std::runtime_error(o.file.string() + ": the recording is damaged (" +
                           module::describe(report) +
                           "); nothing stored. Import it anyway with --accept-damaged: the run "
                           "is then flagged as damaged wherever it is shown");
}

// One sample is no recording: no rate, no rest, no motion, nothing an estimator can start from.
void require_samples(const ImportOptions& o, const ImuRecording& imu) {
  if (imu.gyr.size() >= kMinImportGyroSamples && span_s(imu.gyr) > 0.0) return;
  throw std::runtime_error(o.file.string() + ": " + std::to_string(imu.gyr.size()) +
                           " gyro sample" + (imu.gyr.size() == 1 ? "" : "s") +
                           (imu.gyr.size() >= 2 ? " spanning no time" : "") +
                           "; a recording needs at least " + std::to_string(kMinImportGyroSamples) +
                           " gyro samples over a positive time span; nothing stored");
}

}  // namespace

PreparedImport prepare_import(const ImportOptions& o) {
  PreparedImport p;
  if (!(o.rate_dps >= 0.0) || !std::isfinite(o.rate_dps)) {
    throw std::invalid_argument("--rate " + std::to_string(o.rate_dps) +
                                ": must be a finite number >= 0");
  }
  if (o.kind == db::RunKind::kStatic && o.truth) {
    throw std::invalid_argument("--truth: a static run has no truth (Allan analysis only)");
  }
  const std::string file_name = o.file.filename().string();
  const std::string ext = lower(o.file.extension().string());
  if (ext != ".bin" && ext != ".csv") {
    throw std::runtime_error(o.file.string() +
                             ": unknown file type (expected a module recording .bin or a samples "
                             ".csv)");
  }
  p.bytes = read_bytes(o.file);
  const std::vector<std::uint8_t>& bytes = p.bytes;
  p.file_name = file_name;
  p.crc32 = fw::crc32(bytes);
  ImuRecording imu;
  if (ext == ".bin") {
    module::DecodedRecording d = module::decode_recording(bytes);
    if (!d.has_header() || d.imu.gyr.empty()) {
      throw std::runtime_error(o.file.string() +
                               ": not a module recording file that decodes to samples (" +
                               module::describe(d.report) + "); nothing stored");
    }
    if (!d.report.complete()) refuse_damaged(o, d.report);
    p.format_version = d.header.format_version;
    p.decode_summary = {{"format", "module-recording"},
                        {"report", module::describe(d.report)},
                        {"complete", d.report.complete()},
                        {"imu_records", d.report.imu_records},
                        {"mag_records", d.report.mag_records},
                        {"blocks_bad", d.report.blocks_bad},
                        {"dropped_imu_samples", d.report.dropped_imu_samples}};
    if (!d.report.complete()) {
      p.damaged = module::describe(d.report);
      p.decode_summary["damaged"] = true;  // imported with --accept-damaged
    }
    p.devices = header_devices(d.header);
    imu = std::move(d.imu);
  } else {
    const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    imu = io::parse_recording_csv(text, o.file.string());  // errors: file:line
    if (imu.gyr.empty()) {
      throw std::runtime_error(o.file.string() + ": no gyro samples; nothing stored");
    }
    p.format_version = 1;
    p.decode_summary = {{"format", std::string(analysis::kSamplesCsvFormat)},
                        {"version", 1},
                        {"gyr", imu.gyr.size()},
                        {"acc", imu.acc.size()},
                        {"mag", imu.mag.size()}};
  }
  require_samples(o, imu);
  // The stored bytes must give back exactly these samples (the pipeline decodes them again).
  {
    db::RecordingRecord check;
    check.file_name = o.file.string();
    check.decode_summary = p.decode_summary;
    check.bytes = bytes;
    (void)analysis::decode_stored_recording(check, o.file.string());
  }

  std::optional<TruthFile>& truth = p.truth;
  if (o.truth) {
    const std::string tname = o.truth->string();
    const std::string text = io::read_text_file(*o.truth);
    if (is_attitude_truth_header(text)) {
      truth = read_attitude_truth(*o.truth, imu.gyr);
      p.gyro_samples = imu.gyr.size();
      p.record_s = span_s(imu.gyr);
      return p;
    }
    truth = parse_truth_csv(text, tname);
    if (truth->series.size() != imu.gyr.size()) {
      throw std::runtime_error(tname + ": " + std::to_string(truth->series.size()) +
                               " truth rows, but the recording has " +
                               std::to_string(imu.gyr.size()) +
                               " gyro samples (one truth row per gyro sample is needed)");
    }
    for (std::size_t i = 0; i < imu.gyr.size(); ++i) {
      if (truth->series[i].t_ns != imu.gyr[i].t_ns) {
        std::string a, b;
        io::append_time_s(a, truth->series[i].t_ns);
        io::append_time_s(b, imu.gyr[i].t_ns);
        throw std::runtime_error(tname + ": truth row " + std::to_string(i + 1) + " at t_s " + a +
                                 " is not at the recording's gyro sample time " + b);
      }
    }
    if (truth->meta.contains("summary") && !truth->meta.at("summary").is_object()) {
      throw std::runtime_error(tname + ": imurig-truth 'summary' is not an object");
    }
  }

  p.gyro_samples = imu.gyr.size();
  p.record_s = span_s(imu.gyr);
  return p;
}

namespace import_detail {

db::TruthId store_import_truth(db::Store& store, db::RunId run_id, const ImportOptions& o,
                               const TruthFile& truth) {
  nlohmann::json summary =
      truth.meta.contains("summary") ? truth.meta.at("summary") : nlohmann::json::object();
  summary["imported_from"] = o.truth->filename().string();
  if (truth.meta.contains("method")) summary["original_method"] = truth.meta.at("method");
  db::NewTruth t;
  const bool attitude = truth.meta.value("method", "") == analysis::kAttitudeTruthMethod;
  t.method = attitude ? std::string(analysis::kAttitudeTruthMethod) : "import";
  if (attitude) summary.erase("original_method");
  if (truth.meta.contains("flags") && truth.meta.at("flags").is_array()) {
    for (const auto& f : truth.meta.at("flags")) {
      if (f.is_string()) t.flags.push_back(f.get<std::string>());
    }
  }
  t.series = truth.series;
  if (truth.meta.contains("max_deviation_deg") && truth.meta.at("max_deviation_deg").is_number()) {
    t.max_deviation_deg = truth.meta.at("max_deviation_deg").get<double>();
  }
  t.summary = summary;
  t.program_version = o.program_version;
  return store.store_truth(run_id, t);
}

}  // namespace import_detail

std::optional<db::RunRecord> find_stored_duplicate(db::Store& store, const PreparedImport& p) {
  for (const db::RunId id :
       store.runs_with_recording(p.crc32, static_cast<std::int64_t>(p.bytes.size()))) {
    const std::optional<db::RecordingRecord> rec = store.load_recording(id);
    if (rec && rec->bytes == p.bytes) return store.run(id);
  }
  return std::nullopt;
}

void settle_import_campaign(db::Store& store, db::CampaignId campaign) {
  const std::optional<db::CampaignRecord> c = store.campaign(campaign);
  if (!c || c->rig_kind != db::RigKind::kImport || c->status != db::CampaignStatus::kRunning) {
    return;
  }
  store.set_campaign_status(campaign, db::CampaignStatus::kStopped,
                            "import campaign: its runs come from rig import, nothing to resume");
}

ImportResult store_import(db::Store& store, const ImportOptions& o, const PreparedImport& p) {
  if (std::optional<db::RunRecord> same = find_stored_duplicate(store, p)) {
    // The same bytes are stored already (a repeated import, or one a kill interrupted): that
    // run is reused, never a second copy (docs/robustness.md).
    ImportResult out;
    out.reused = true;
    out.gyro_samples = p.gyro_samples;
    out.campaign = same->campaign_id;
    if (p.truth && !store.load_truth(same->id)) {
      out.truth = import_detail::store_import_truth(store, same->id, o, *p.truth);
    } else if (const auto t = store.load_truth(same->id)) {
      out.truth = t->id;
    }
    out.run = *store.run(same->id);
    settle_import_campaign(store, out.campaign);
    return out;
  }
  const std::string& file_name = p.file_name;
  const std::optional<TruthFile>& truth = p.truth;
  db::NewRecording rec;
  rec.source = db::RecordingSource::kImport;
  rec.file_name = p.file_name;
  rec.bytes = p.bytes;
  // No expected_crc32c: a card file comes without the module's listing, so the decoder's block
  // checks (sequence, recording id, CRC) decide whether it is whole.
  rec.format_version = p.format_version;
  rec.decode_summary = p.decode_summary;
  db::NewRun run;
  run.name = o.name.empty() ? o.file.stem().string() : o.name;
  run.kind = o.kind;
  run.rate_dps = o.kind == db::RunKind::kStatic ? 0.0 : o.rate_dps;
  run.record_s = p.record_s;
  run.plan = {{"imported_from", file_name}};
  // Shown wherever the run is (rig query, rig report): the recording did not decode complete.
  if (p.damaged) run.plan[std::string(kDamagedRecordingKey)] = *p.damaged;

  ImportResult out;
  out.gyro_samples = p.gyro_samples;
  const std::string campaign_name = o.campaign.empty() ? "import " + file_name : o.campaign;
  std::optional<db::CampaignRecord> existing;
  if (!o.campaign.empty()) {
    for (const db::CampaignRecord& c : store.campaigns()) {  // newest first
      if (c.name == o.campaign) {
        if (c.rig_kind != db::RigKind::kImport) {
          throw std::runtime_error("--campaign " + o.campaign +
                                   ": a campaign of that name exists and is not an import (" +
                                   std::string(db::to_string(c.rig_kind)) + ")");
        }
        existing = c;
        break;
      }
    }
  }
  db::RunId run_id = 0;
  if (existing) {
    out.campaign = existing->id;
    run_id = store.add_run(existing->id, run);
  } else {
    db::NewCampaign c;
    c.name = campaign_name;
    c.rig_kind = db::RigKind::kImport;
    c.sequence_path = o.file.string();
    c.notes = "imported with rig import";
    c.program_version = o.program_version;
    const db::CreatedCampaign created = store.create_campaign(c, std::span(&run, 1));
    out.campaign = created.id;
    out.new_campaign = true;
    run_id = created.run_ids.front();
  }
  store.mark_run_started(run_id, p.devices);
  store.store_recording(run_id, rec);
  if (truth) out.truth = import_detail::store_import_truth(store, run_id, o, *truth);
  out.run = *store.run(run_id);
  settle_import_campaign(store, out.campaign);
  return out;
}

ImportResult import_recording(db::Store& store, const ImportOptions& options) {
  return store_import(store, options, prepare_import(options));
}

}  // namespace imurig::exchange
