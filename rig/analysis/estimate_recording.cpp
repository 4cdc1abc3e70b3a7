#include "rig/analysis/estimate_recording.hpp"

#include "estimators/plausibility.hpp"
#include "rig/io/float_format.hpp"

namespace imurig::analysis {

EstimateOutcome estimate_recording(ImuRecording& recording, const EstimateRequest& request) {
  EstimateOutcome out;
  const double gyro_range_rad_s =
      request.gyro_range_dps ? *request.gyro_range_dps * kDegToRad : est::kMaxPlausibleGyrRadS;
  out.setup.overrides.emplace_back("gyro_range", io::format_shortest(gyro_range_rad_s));
  out.setup.overrides.insert(out.setup.overrides.end(), request.overrides.begin(),
                             request.overrides.end());
  est::make_estimator(request.estimator, out.setup);  // unknown names and parameters first

  PipelineOptions options;
  options.init_window_s = request.init_window_s;
  options.motion_threshold_dps = request.motion_threshold_dps;
  options.hard_iron = request.hard_iron;
  if (request.b0_world_uT) options.b0_world_uT = *request.b0_world_uT;
  out.calibration = calibrate_recording(recording, std::nullopt, options);

  out.setup.b0_world_uT = out.calibration.b0_world_uT;
  RunStart start;
  start.gyro_bias_rad_s = out.calibration.gyro_bias.gyro_bias_rad_s;
  start.replay.gyro_timing = request.gyro_timing;
  out.run = run_estimator(recording, request.estimator, request.init, out.setup,
                          out.calibration.init_window_s, start);
  return out;
}

}  // namespace imurig::analysis
