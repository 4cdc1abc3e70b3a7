#include "db/records.hpp"

#include <fmt/format.h>

#include <array>
#include <stdexcept>
#include <utility>

namespace imurig::db {
namespace {

// The text of each enumerator is what the schema's CHECK constraints accept.
template <class E, std::size_t N>
using Names = std::array<std::pair<E, std::string_view>, N>;

constexpr Names<RunStatus, 8> kRunStatus{{{RunStatus::kPending, "pending"},
                                          {RunStatus::kRunning, "running"},
                                          {RunStatus::kRecorded, "recorded"},
                                          {RunStatus::kAnalysed, "analysed"},
                                          {RunStatus::kComplete, "complete"},
                                          {RunStatus::kInterrupted, "interrupted"},
                                          {RunStatus::kFailed, "failed"},
                                          {RunStatus::kSkipped, "skipped"}}};
constexpr Names<CampaignStatus, 6> kCampaignStatus{{{CampaignStatus::kRunning, "running"},
                                                    {CampaignStatus::kPaused, "paused"},
                                                    {CampaignStatus::kComplete, "complete"},
                                                    {CampaignStatus::kStopped, "stopped"},
                                                    {CampaignStatus::kAborted, "aborted"},
                                                    {CampaignStatus::kFailed, "failed"}}};
constexpr Names<RigKind, 3> kRigKind{{{RigKind::kHardware, "hardware"},
                                      {RigKind::kSimulation, "simulation"},
                                      {RigKind::kImport, "import"}}};
constexpr Names<RunKind, 2> kRunKind{
    {{RunKind::kRotation, "rotation"}, {RunKind::kStatic, "static"}}};
constexpr Names<RecordingSource, 3> kRecordingSource{{{RecordingSource::kDownload, "download"},
                                                      {RecordingSource::kSimulation, "simulation"},
                                                      {RecordingSource::kImport, "import"}}};
constexpr Names<CalibrationStatus, 3> kCalibrationStatus{
    {{CalibrationStatus::kOk, "ok"},
     {CalibrationStatus::kWarning, "warning"},
     {CalibrationStatus::kRejected, "rejected"}}};

template <class E, std::size_t N>
std::string_view name_of(const Names<E, N>& names, E value) {
  for (const auto& [e, text] : names) {
    if (e == value) return text;
  }
  return "?";
}

template <class E, std::size_t N>
E parse(const Names<E, N>& names, std::string_view text, std::string_view what) {
  std::string accepted;
  for (const auto& [e, name] : names) {
    if (name == text) return e;
    if (!accepted.empty()) accepted += ", ";
    accepted += name;
  }
  throw std::invalid_argument(fmt::format("unknown {} '{}' (accepted: {})", what, text, accepted));
}

}  // namespace

std::string_view to_string(RunStatus s) {
  return name_of(kRunStatus, s);
}
std::string_view to_string(CampaignStatus s) {
  return name_of(kCampaignStatus, s);
}
std::string_view to_string(RigKind k) {
  return name_of(kRigKind, k);
}
std::string_view to_string(RunKind k) {
  return name_of(kRunKind, k);
}
std::string_view to_string(RecordingSource s) {
  return name_of(kRecordingSource, s);
}
std::string_view to_string(CalibrationStatus s) {
  return name_of(kCalibrationStatus, s);
}

RunStatus parse_run_status(std::string_view text) {
  return parse(kRunStatus, text, "run status");
}
CampaignStatus parse_campaign_status(std::string_view text) {
  return parse(kCampaignStatus, text, "campaign status");
}
RigKind parse_rig_kind(std::string_view text) {
  return parse(kRigKind, text, "rig kind");
}
RunKind parse_run_kind(std::string_view text) {
  return parse(kRunKind, text, "run kind");
}
RecordingSource parse_recording_source(std::string_view text) {
  return parse(kRecordingSource, text, "recording source");
}
CalibrationStatus parse_calibration_status(std::string_view text) {
  return parse(kCalibrationStatus, text, "calibration status");
}

}  // namespace imurig::db
