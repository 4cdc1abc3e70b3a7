// The analysis pipeline of a stored run: decode → calibrate (gyro bias, magnetometer hard iron;
// docs/calibration.md) → truth → every estimator in both init modes → all metrics; static runs →
// Allan analysis and noise models. This header holds the pure part: a decoded recording and its
// truth in, calibrations, one analysis per estimator × init mode (metrics, diagnostics, params in
// effect) and the wall time per stage out. rig/analysis/stored_run.hpp runs it on a db::Store.
//
// The steps follow the simulation study (study.cpp) and `rig estimate`, so a stored run is scored
// exactly as the paper's study scores a simulated one:
//  - rest window: the first init_window_s seconds (the paper: 60 s), cut at the first motion the
//    gyro shows (est::detect_motion), so a shorter rest still initialises from rest only;
//  - gyro bias: mean over that window (est::calibrate_bias, kFirst), the paper's initial bias;
//  - hard iron: circle fit to the magnetometer x-y samples of the longest motion phase (the
//    paper's Fig. 4), removed before the estimators run;
//  - reference field b0: given in the options, else the truth's (its summary's "b0_world_uT": the
//    truth is expressed in that frame), else from the rest phase, B0 = [|B_h|, 0, B_v] in
//    magnetic-north NED (docs/conventions.md, "Measurements"); which one is recorded in the
//    analysis options;
//  - metrics against the truth, one truth sample per gyro sample at the same time stamps.
//
// Deterministic: estimators run on worker threads, each on its own copy-free input and into its
// own slot, so results do not depend on the thread count; the same inputs and parameters give
// bit-identical metrics.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "db/records.hpp"
#include "estimators/bias_calibration.hpp"
#include "estimators/diagnostics.hpp"
#include "estimators/initialisation.hpp"
#include "estimators/metrics.hpp"
#include "estimators/plausibility.hpp"
#include "estimators/registry.hpp"
#include "estimators/replay.hpp"
#include "rig/analysis/allan_report.hpp"
#include "rig/analysis/hard_iron.hpp"
#include "rig/analysis/orientation_scores.hpp"
#include "rig/common/version.hpp"
#include "rig/module/recording_decoder.hpp"

namespace imurig::analysis {

/// The recording or truth cannot be analysed (too short, starts in motion, truth does not match
/// the gyro samples, a run without truth or recording). The message names what is at fault.
class PipelineError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class B0Source {
  kGiven,  // PipelineOptions::b0_world_uT
  kTruth,  // the stored truth's summary "b0_world_uT"
  kRest,   // estimated from the rest phase (magnetic-north NED)
  kNone,   // no magnetometer: the registry default, unused by the filters' magnetometer update
};
std::string_view to_string(B0Source source);  // "given", "truth", "rest", "none"

struct PipelineOptions {
  std::vector<std::string> estimators;    // empty: every registered estimator
  std::vector<est::InitMode> init_modes;  // empty: paper and aligned
  est::ParamOverrides overrides;          // `--param key=value` ("name.key" for one filter)
  std::optional<Vec3> b0_world_uT;        // reference field given by the user
  double init_window_s = 60.0;            // the paper's "first 60 s", cut at the first motion
  double motion_threshold_dps = 5.0;      // rate that counts as motion (as `rig estimate`)
  double min_motion_s = 1.0;              // shorter motion is ignored
  double min_rest_s = 0.5;              // a shorter rest at the start: start from the first samples
  double rest_margin_s = 1.0;           // the rest window ends this long before the motion
  double min_hard_iron_motion_s = 5.0;  // shorter motion gives too short an arc for the circle
  bool hard_iron = true;                // remove the magnetometer hard iron (one-axis motion)
  /// The x-y circle fit needs rotation about one axis: the longest motion's rotation must have at
  /// least this fraction of its energy Σ|ω|² about its main axis (a turntable: ~1).
  double min_one_axis_fraction = 0.95;
  est::MetricsOptions metrics;
  /// What a gyro sample stands for (est::GyroTiming): the module's simulated BNO055 samples the
  /// rate at its timestamp; recordings from elsewhere usually report the preceding interval.
  est::GyroTiming gyro_timing = est::GyroTiming::kHoldFromSample;
  bool keep_estimates = false;  // the result keeps every estimator's per-sample output
  unsigned threads = 0;         // estimator and metric workers; 0: one per core. No effect on
                                // results.
  AllanAnalysisOptions allan;   // static runs
  std::string program_version = imurig::program_version();
};

/// Wall time of each stage, seconds (steady clock). load and store are set by the store-backed
/// entry only; decode by whoever decodes.
struct StageTimes {
  double load_s = 0.0;
  double decode_s = 0.0;
  double calibrate_s = 0.0;
  double estimators_s = 0.0;
  double metrics_s = 0.0;
  double store_s = 0.0;

  double total_s() const {
    return load_s + decode_s + calibrate_s + estimators_s + metrics_s + store_s;
  }
};

/// The calibration step: what the estimators are given.
struct CalibrationResult {
  double rest_window_s = 0.0;  // rest at the start used for initialisation and bias (0: none)
  /// The window initial_state() takes: the rest window, or without one the span of the first
  /// two samples of each sensor (the filters then converge from the first samples).
  double init_window_s = 0.0;
  bool starts_in_motion = false;            // no rest of min_rest_s at the start
  std::vector<est::MotionInterval> motion;  // from the gyro
  est::BiasCalibration gyro_bias;
  HardIronEstimate hard_iron;
  Vec3 b0_world_uT = Vec3::Zero();
  B0Source b0_source = B0Source::kNone;
  /// gyro_bias and (with a magnetometer) mag_hard_iron, ready for db::Store::store_calibration.
  std::vector<db::NewCalibration> records;
  /// Implausible samples (est::screen_recording; accelerometer and magnetometer ones removed)
  /// and the gyro timing (gaps are re-initialised by the replay driver).
  est::PlausibilityReport plausibility;
  est::TimingReport timing;
};

/// One estimator × init mode.
struct EstimatorAnalysis {
  std::string estimator;
  est::InitMode init = est::InitMode::kPaper;
  est::InitialState initial;
  est::RunMetrics metrics;
  est::Diagnostics diagnostics;
  nlohmann::json params;           // every parameter in effect: key → number, array or text
  std::string params_fingerprint;  // est::params_fingerprint()
  std::vector<est::EstimateSample> estimates;  // empty unless PipelineOptions::keep_estimates
  /// Against an attitude truth (analyse_recording_against_attitude): BROAD's scores instead of
  /// `metrics`, which then stay default.
  std::optional<OrientationScores> orientation;
};

struct PipelineResult {
  CalibrationResult calibration;
  nlohmann::json options;  // the pipeline options in effect, stored with every analysis
  std::vector<EstimatorAnalysis> analyses;  // registry order, paper before aligned
  StageTimes times;
};

/// Calibrates `imu` in place (hard iron removed) and returns what was found. `truth_b0` is the
/// truth's reference field when it has one. A recording that starts in motion is initialised from
/// its first samples, with the gyro bias of its quietest still window (est::detect_stillness), or
/// zero without one. Throws PipelineError (fewer than two gyro samples, no accelerometer) or
/// std::runtime_error from the b0 estimate.
CalibrationResult calibrate_recording(ImuRecording& imu, const std::optional<Vec3>& truth_b0,
                                      const PipelineOptions& options);

/// The whole pipeline of a rotation run. `truth` has one sample per gyro sample of the recording
/// at the same t_ns. Throws std::invalid_argument for an unknown estimator, init mode or
/// parameter (before any work), PipelineError for a recording or truth that cannot be analysed.
PipelineResult analyse_recording(const module::DecodedRecording& decoded,
                                 std::span<const est::TruthSample> truth,
                                 const std::optional<Vec3>& truth_b0,
                                 const PipelineOptions& options);

/// The truth method of an attitude series imported from elsewhere (`rig import --truth` with
/// t_s,qw,qx,qy,qz[,moving], BROAD's layout; docs/exchange.md): its samples are on the truth's own
/// clock, not one per gyro sample, so it is scored as `rig estimate --truth` scores.
inline constexpr std::string_view kAttitudeTruthMethod = "import-attitude";

/// A recording from elsewhere against an attitude truth (t_ns, q_wb, in_motion as BROAD's moving
/// flag; other fields unused): every estimator × init mode run exactly as `rig estimate` runs it
/// (calibrate_recording, the calibrated gyro bias as start, the options' gyro timing and
/// overrides) and scored with BROAD's metric (score_orientation with `scoring`). Throws as
/// analyse_recording, and PipelineError when no truth sample can be scored.
PipelineResult analyse_recording_against_attitude(const module::DecodedRecording& decoded,
                                                  std::span<const est::TruthSample> truth,
                                                  const PipelineOptions& options,
                                                  const ScoreOptions& scoring = {});

/// A static run: Allan analysis of gyro and accelerometer and their noise models.
struct StaticResult {
  AllanAnalysis allan;
  std::vector<db::NewNoiseModel> noise_models;  // "gyr", "acc" (those analysed)
  StageTimes times;
};
StaticResult analyse_static_recording(const module::DecodedRecording& decoded,
                                      const PipelineOptions& options);

/// The truth summary's "b0_world_uT": [x, y, z] when present. Throws PipelineError when present
/// but not three finite numbers.
std::optional<Vec3> truth_reference_field(const nlohmann::json& truth_summary);

/// describe_params() as JSON: numbers as numbers, comma lists as arrays of numbers, else text.
nlohmann::json params_json(std::string_view estimator, const est::EstimatorSetup& setup);

}  // namespace imurig::analysis
