#include "rig/analysis/truth_stage.hpp"

#include "rig/analysis/pipeline.hpp"
#include "rig/campaign/capture_log.hpp"
#include "rig/module/recording_decoder.hpp"

namespace imurig::analysis {

TruthStageResult reconstruct_stored_truth(db::Store& store, db::RunId run,
                                          const TruthStageOptions& options) {
  const auto recording = store.load_recording(run);
  if (!recording || recording->pruned) {
    throw PipelineError("truth of run " + std::to_string(run) + ": no recording stored");
  }
  const auto log = store.load_rig_log(run);
  if (!log) {
    throw PipelineError("truth of run " + std::to_string(run) +
                        ": no rig log (read-backs, time syncs) stored with the recording");
  }
  const campaign::RunCapture capture = campaign::decode_rig_log(log->bytes);
  module::DecodedRecording decoded = module::decode_recording(recording->bytes);

  TruthOptions truth_options = options.truth;
  if (options.remove_hard_iron && decoded.imu.has_magnetometer()) {
    // The heading at rest needs the magnetometer's hard iron out first (paper Fig. 4): the same
    // in-plane fit on the motion the pipeline applies before the estimators.
    PipelineOptions p;
    p.b0_world_uT = options.truth.b0_world_uT.value_or(Vec3(20.0, 0.0, 40.0));
    ImuRecording copy = decoded.imu;
    try {
      const CalibrationResult cal = calibrate_recording(copy, std::nullopt, p);
      // Only with a rest at the start, as before the pipeline accepted recordings that start in
      // motion: the truth's heading at rest needs that rest.
      if (cal.hard_iron.applied && !cal.starts_in_motion) {
        truth_options.mag_hard_iron_uT = cal.hard_iron.offset_uT;
        truth_options.mag_correction = cal.hard_iron.correction;
      }
    } catch (const PipelineError&) {
      // No rest or no motion to fit on: the heading is taken from the raw field.
    }
  }
  TruthStageResult out;
  out.truth = reconstruct_truth(capture, decoded.imu, truth_options);
  nlohmann::json summary = out.truth.summary();
  out.id = store.store_truth(run, db::NewTruth{.method = "readback-fit",
                                               .flags = out.truth.flags,
                                               .series = out.truth.series,
                                               .max_deviation_deg = out.truth.max_deviation_deg,
                                               .summary = summary,
                                               .program_version = options.program_version});
  return out;
}

}  // namespace imurig::analysis
