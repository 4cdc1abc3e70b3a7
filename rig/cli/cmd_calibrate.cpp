// `rig calibrate`: sensor calibration from recordings (docs/calibration.md).
//   rig calibrate mag  --input rotation.csv [--flipped other.csv] [--fit circle|ellipse|ellipsoid]
//   rig calibrate bias --input rec.csv [--window first60|auto]
// Results and quality metrics go to stdout (table or JSON); with --out DIR also a JSON result
// and, for the magnetometer, the x-y plot before and after calibration (the paper's Fig. 4) as
// PNG and SVG. A refused calibration prints its metrics, then fails with the reason (exit 3,
// docs/cli.md).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "estimators/bias_calibration.hpp"
#include "estimators/mag_calibration.hpp"
#include "estimators/replay.hpp"
#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/io/gnuplot.hpp"
#include "rig/io/json_output.hpp"
#include "rig/io/owned_dir.hpp"
#include "rig/io/recording_csv.hpp"
#include "rig/io/result_table.hpp"

namespace imurig::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct MagOptions {
  std::string input;
  std::string flipped;
  std::string fit = "circle";
  std::optional<double> expected_horizontal_uT;
  std::optional<double> expected_total_uT;
  std::string samples = "motion";
  double motion_threshold_dps = 5.0;
  std::optional<double> min_arc_deg;
  std::string out;
  std::string write_calibrated;
  bool plots = true;
  std::string format = "table";
};

struct BiasOptions {
  std::string input;
  std::string window = "first60";
  double window_s = 60.0;
  std::vector<double> acc_rest{0.0, 0.0, kGravity};
  std::string out;
  std::string format = "table";
};

// Motion shorter than this is not a turntable rotation (a bump, a ramp): not used for the fit.
constexpr double kMinMotionS = 1.0;

json vec_json(const Vec3& v) {
  return json::array({v.x(), v.y(), v.z()});
}

json mat_json(const Mat3& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}

std::string vec_text(const Vec3& v, int decimals) {
  return fmt::format("{:.{}f}, {:.{}f}, {:.{}f}", v.x(), decimals, v.y(), decimals, v.z(),
                     decimals);
}

std::string num_text(double v, int decimals) {
  return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : std::string("-");
}

void write_json_file(const fs::path& path, const json& j) {
  std::ofstream out(path, std::ios::binary);
  out << j.dump(2) << '\n';
  if (!out) throw std::runtime_error(path.string() + ": cannot write the result");
}

// ---------------------------------------------------------------------------------------------
// Magnetometer

struct MagInput {
  ImuRecording recording;
  std::vector<Vec3> samples;  // the ones fitted
  std::optional<Vec3> acc_mean;
  std::string selection;  // how `samples` were chosen
};

MagInput load_mag_input(const std::string& path, const std::string& selection,
                        double threshold_dps) {
  MagInput in;
  in.recording = io::read_recording_csv(path);
  const ImuRecording& rec = in.recording;
  if (rec.mag.empty()) {
    throw std::runtime_error(path + ": has no magnetometer samples (columns mx,my,mz are empty)");
  }
  if (!rec.acc.empty()) {
    Vec3 sum = Vec3::Zero();
    for (const TriadSample& s : rec.acc) sum += s.v;
    in.acc_mean = sum / static_cast<double>(rec.acc.size());
  }
  const bool use_motion = selection == "motion" && rec.gyr.size() >= 2;
  if (!use_motion) {
    for (const TriadSample& s : rec.mag) in.samples.push_back(s.v);
    in.selection = selection == "motion" ? "all (no gyro to find the motion)" : "all";
    return in;
  }
  const std::vector<est::MotionInterval> motion =
      est::detect_motion(rec, threshold_dps * kDegToRad, kMinMotionS);
  if (motion.empty()) {
    throw std::runtime_error(path + ": no rotation found (the gyro stays below " +
                             fmt::format("{:g}", threshold_dps) +
                             " °/s); the magnetometer fit needs a turntable rotation, or use "
                             "--samples all");
  }
  std::size_t k = 0;
  for (const TriadSample& s : rec.mag) {
    while (k < motion.size() && motion[k].end_ns < s.t_ns) ++k;
    if (k < motion.size() && s.t_ns >= motion[k].start_ns) in.samples.push_back(s.v);
  }
  double motion_s = 0.0;
  for (const est::MotionInterval& m : motion) motion_s += ns_to_s(m.end_ns - m.start_ns);
  in.selection = fmt::format("motion ({} phase{}, {:.1f} s)", motion.size(),
                             motion.size() == 1 ? "" : "s", motion_s);
  return in;
}

json quality_json(const est::MagQuality& q) {
  return json{{"points", q.points},
              {"arc_deg", q.arc_rad * kRadToDeg},
              {"cells_occupied", q.cells_occupied},
              {"cells_total", q.cells_total},
              {"sphere_coverage", q.sphere_coverage},
              {"thickness_ratio", q.thickness_ratio},
              {"condition_number", q.condition_number},
              {"rms_residual_uT", q.rms_residual_uT},
              {"rms_ratio", q.rms_ratio},
              {"radius_uT", q.radius_uT},
              {"radius_sigma_uT", q.radius_sigma_uT},
              {"expected_radius_uT", q.expected_radius_uT},
              {"radius_mismatch", q.radius_mismatch},
              {"hard_iron_sigma_uT", vec_json(q.hard_iron_sigma_uT)},
              {"soft_iron_sigma", q.soft_iron_sigma},
              {"iterations", q.iterations},
              {"converged", q.converged}};
}

json mag_json(const MagOptions& o, const MagInput& primary, const MagInput* flipped,
              const est::MagCalibration& cal) {
  json j{{"command", "calibrate mag"},
         {"input", o.input},
         {"selection", primary.selection},
         {"model", std::string(est::to_string(cal.model))},
         {"status", std::string(est::to_string(cal.status))},
         {"message", cal.message},
         {"hard_iron_uT", vec_json(cal.hard_iron_uT)},
         {"z_determined", cal.z_determined},
         {"soft_iron", mat_json(cal.soft_iron)},
         {"radius_uT", cal.radius_uT},
         {"quality", quality_json(cal.quality)},
         {"z_pair", nullptr}};
  if (flipped) {
    j["flipped"] = o.flipped;
    j["flipped_selection"] = flipped->selection;
  }
  if (cal.z_pair) {
    const est::ZOffsetEstimate& z = *cal.z_pair;
    j["z_pair"] =
        json{{"status", std::string(est::to_string(z.status))},
             {"message", z.message},
             {"z_offset_uT", z.z_offset_uT},
             {"z_offset_sigma_uT", z.z_offset_sigma_uT},
             {"level_primary_uT", z.level_primary_uT},
             {"level_flipped_uT", z.level_flipped_uT},
             {"half_difference_uT", z.half_difference_uT},
             {"centre_primary_uT", json::array({z.centre_primary_uT.x(), z.centre_primary_uT.y()})},
             {"centre_flipped_uT", json::array({z.centre_flipped_uT.x(), z.centre_flipped_uT.y()})},
             {"centre_shift_uT", json::array({z.centre_shift_uT.x(), z.centre_shift_uT.y()})},
             {"primary_quality", quality_json(z.primary)},
             {"flipped_quality", quality_json(z.flipped)}};
  }
  return j;
}

void print_mag_table(const MagOptions& o, const MagInput& primary, const MagInput* flipped,
                     const est::MagCalibration& cal) {
  io::ResultTable table({{"field"}, {"value"}});
  auto row = [&](const std::string& k, const std::string& v) { table.add_row({k, v}); };
  const est::MagQuality& q = cal.quality;
  row("input", o.input + " (" + std::to_string(primary.samples.size()) + " samples, " +
                   primary.selection + ")");
  if (flipped) {
    row("flipped", o.flipped + " (" + std::to_string(flipped->samples.size()) + " samples, " +
                       flipped->selection + ")");
  }
  row("model", std::string(est::to_string(cal.model)));
  row("status", std::string(est::to_string(cal.status)));
  if (!cal.ok()) row("reason", cal.message);
  row("hard_iron_uT",
      vec_text(cal.hard_iron_uT, 4) + (cal.z_determined ? "" : " (z not determined by this data)"));
  row("hard_iron_sigma_uT", vec_text(q.hard_iron_sigma_uT, 4));
  if (cal.model != est::MagFitModel::kCircle) {
    for (int r = 0; r < 3; ++r) {
      row("soft_iron_row" + std::to_string(r), vec_text(cal.soft_iron.row(r).transpose(), 5));
    }
    row("soft_iron_sigma", num_text(q.soft_iron_sigma, 5));
  }
  row("radius_uT", num_text(cal.radius_uT, 4) + " ± " + num_text(q.radius_sigma_uT, 4));
  if (std::isfinite(q.expected_radius_uT)) {
    row("radius_vs_expected", num_text(100.0 * q.radius_mismatch, 2) + " % (expected " +
                                  num_text(q.expected_radius_uT, 3) + " µT)");
  }
  row("rms_residual_uT", num_text(q.rms_residual_uT, 4) + " (" + num_text(100.0 * q.rms_ratio, 2) +
                             " % of the radius)");
  if (cal.model == est::MagFitModel::kEllipsoid) {
    row("sphere_coverage", num_text(100.0 * q.sphere_coverage, 1) + " % (" +
                               std::to_string(q.cells_occupied) + " of " +
                               std::to_string(q.cells_total) + " cells)");
    row("thickness_ratio", num_text(q.thickness_ratio, 3));
  } else {
    row("arc_deg", num_text(q.arc_rad * kRadToDeg, 1) + " (" + std::to_string(q.cells_occupied) +
                       " of " + std::to_string(q.cells_total) + " 30° sectors)");
  }
  row("condition_number", fmt::format("{:.4g}", q.condition_number));
  row("iterations", std::to_string(q.iterations) + (q.converged ? "" : " (not converged)"));
  if (cal.z_pair && cal.z_pair->ok()) {
    const est::ZOffsetEstimate& z = *cal.z_pair;
    row("z_offset_uT", num_text(z.z_offset_uT, 4) + " ± " + num_text(z.z_offset_sigma_uT, 4));
    row("z_levels_uT", num_text(z.level_primary_uT, 4) + " (primary), " +
                           num_text(z.level_flipped_uT, 4) + " (flipped)");
    row("xy_centre_shift_uT", num_text(z.centre_shift_uT.x(), 4) + ", " +
                                  num_text(z.centre_shift_uT.y(), 4) +
                                  " (flipped − primary: z → x-y soft iron)");
  }
  table.write_table(std::cout);
}

io::PlotSeries titled(std::string title) {
  io::PlotSeries s;
  s.title = std::move(title);
  return s;
}

// The paper's Fig. 4: the x-y samples before calibration with the fitted curve and its centre,
// and after calibration, centred on the origin.
io::PlotSpec mag_plot(const std::vector<Vec3>& samples, const est::MagCalibration& cal) {
  io::PlotSpec spec;
  spec.title = "Magnetometer x-y before and after calibration (" +
               std::string(est::to_string(cal.model)) + " fit)";
  spec.x_label = "m_x / µT";
  spec.y_label = "m_y / µT";
  spec.equal_aspect = true;
  spec.key = "outside right top";
  spec.width_px = 1000;
  spec.height_px = 700;
  // At most ~20 000 points per series: the plot stays light, the fit used every sample.
  const std::size_t step = std::max<std::size_t>(1, samples.size() / 20000);
  io::PlotSeries before = titled("before (measured)");
  io::PlotSeries after = titled("after (calibrated)");
  for (std::size_t i = 0; i < samples.size(); i += step) {
    const Vec3 h = cal.apply(samples[i]);
    before.x.push_back(samples[i].x());
    before.y.push_back(samples[i].y());
    after.x.push_back(h.x());
    after.y.push_back(h.y());
  }
  for (io::PlotSeries* s : {&before, &after}) {
    s->style = io::PlotStyle::kPoints;
    s->point_size = 0.3;
  }
  before.color = "#1f77b4";
  after.color = "#ff7f0e";
  spec.series.push_back(std::move(before));
  spec.series.push_back(std::move(after));
  if (cal.model != est::MagFitModel::kEllipsoid) {
    io::PlotSeries fitted = titled("fitted " + std::string(est::to_string(cal.model)));
    io::PlotSeries target =
        titled("calibrated circle, r = " + fmt::format("{:.2f}", cal.radius_uT) + " µT");
    const Eigen::Matrix2d w = cal.soft_iron.topLeftCorner<2, 2>();
    for (int i = 0; i <= 360; ++i) {
      const double a = 2.0 * kPi * i / 360.0;
      const Eigen::Vector2d u(cal.radius_uT * std::cos(a), cal.radius_uT * std::sin(a));
      const Eigen::Vector2d p = w * u + cal.hard_iron_uT.head<2>();
      fitted.x.push_back(p.x());
      fitted.y.push_back(p.y());
      target.x.push_back(u.x());
      target.y.push_back(u.y());
    }
    fitted.color = "#08306b";
    target.color = "#7f2704";
    target.dashed = true;
    spec.series.push_back(std::move(fitted));
    spec.series.push_back(std::move(target));
  }
  io::PlotSeries centre =
      titled("hard iron (" +
             fmt::format("{:.2f}, {:.2f}", cal.hard_iron_uT.x(), cal.hard_iron_uT.y()) + ") µT");
  centre.x = {cal.hard_iron_uT.x(), 0.0};
  centre.y = {cal.hard_iron_uT.y(), 0.0};
  centre.style = io::PlotStyle::kPoints;
  centre.point_type = 2;  // cross
  centre.point_size = 2.0;
  centre.color = "#000000";
  spec.series.push_back(std::move(centre));
  return spec;
}

void run_mag(const MagOptions& o) {
  const io::OutputFormat format = io::parse_output_format(o.format);
  const std::optional<est::MagFitModel> model = est::parse_mag_fit_model(o.fit);
  if (!model) throw UsageError("--fit '" + o.fit + "': expected circle, ellipse or ellipsoid");
  est::MagCalOptions options;
  if (*model == est::MagFitModel::kEllipsoid) {
    if (o.expected_horizontal_uT) {
      throw UsageError(
          "--expected-horizontal-ut applies to the circle and ellipse fits; the ellipsoid's "
          "radius is the total field: use --expected-total-ut");
    }
    if (o.expected_total_uT) options.expected_radius_uT = *o.expected_total_uT;
  } else {
    if (o.expected_total_uT) {
      throw UsageError(
          "--expected-total-ut applies to the ellipsoid fit; a turntable circle's radius is the "
          "horizontal field: use --expected-horizontal-ut");
    }
    if (o.expected_horizontal_uT) options.expected_radius_uT = *o.expected_horizontal_uT;
  }
  for (const std::optional<double>& e : {o.expected_horizontal_uT, o.expected_total_uT}) {
    if (e && !(*e > 0.0 && std::isfinite(*e))) {
      throw UsageError("expected field must be positive, is " + fmt::format("{:g}", *e));
    }
  }
  if (o.min_arc_deg) {
    options.gates.min_arc_circle_rad = *o.min_arc_deg * kDegToRad;
    options.gates.min_arc_ellipse_rad = *o.min_arc_deg * kDegToRad;
  }

  const MagInput primary = load_mag_input(o.input, o.samples, o.motion_threshold_dps);
  std::optional<MagInput> flipped;
  if (!o.flipped.empty()) flipped = load_mag_input(o.flipped, o.samples, o.motion_threshold_dps);
  est::FlipEvidence evidence;
  if (flipped) {
    evidence.acc_primary_mps2 = primary.acc_mean;
    evidence.acc_flipped_mps2 = flipped->acc_mean;
  }
  const std::vector<Vec3> none;
  const est::MagCalibration cal = est::calibrate_mag_turntable(
      primary.samples, flipped ? flipped->samples : none, *model, options, evidence);

  const MagInput* flipped_ptr = flipped ? &*flipped : nullptr;
  json result = mag_json(o, primary, flipped_ptr, cal);
  if (!o.out.empty()) {
    const fs::path dir = o.out;
    io::claim_output_dir(dir, "--out");  // new, empty, or rig's own output before
    json files{{"result", (dir / "mag_calibration.json").string()}};
    if (cal.ok() && o.plots) {
      const io::PlotFiles plot = io::render_plot(mag_plot(primary.samples, cal), dir / "mag_xy");
      files["png"] = plot.png.string();
      files["svg"] = plot.svg.string();
      files["plot_data"] = plot.data.string();
      files["plot_script"] = plot.script.string();
    }
    result["files"] = files;
    write_json_file(dir / "mag_calibration.json", result);
  }
  if (cal.ok() && !o.write_calibrated.empty()) {
    ImuRecording calibrated = primary.recording;
    for (TriadSample& s : calibrated.mag) s.v = cal.apply(s.v);
    io::write_recording_csv(o.write_calibrated, calibrated);
  }
  if (format == io::OutputFormat::kTable) {
    print_mag_table(o, primary, flipped_ptr, cal);
  } else {
    io::write_json_result(std::cout, nlohmann::ordered_json::parse(result.dump()), format);
  }
  if (!cal.ok()) {
    throw std::runtime_error("calibrate mag: " + o.input + ": the " +
                             std::string(est::to_string(cal.model)) + " fit is refused (" +
                             std::string(est::to_string(cal.status)) + "): " + cal.message);
  }
}

// ---------------------------------------------------------------------------------------------
// Gyro and accelerometer bias

json bias_json(const BiasOptions& o, const est::BiasCalibration& cal) {
  json intervals = json::array();
  for (const est::BiasInterval& iv : cal.intervals) {
    intervals.push_back(json{{"start_s", ns_to_s(iv.start_ns)},
                             {"end_s", ns_to_s(iv.end_ns)},
                             {"gyr_samples", iv.gyr_samples},
                             {"gyro_mean_rad_s", vec_json(iv.gyro_mean_rad_s)}});
  }
  json j{{"command", "calibrate bias"},
         {"input", o.input},
         {"window", o.window},
         {"status", std::string(est::to_string(cal.status))},
         {"message", cal.message},
         {"gyro_bias_rad_s", vec_json(cal.gyro_bias_rad_s)},
         {"gyro_bias_dps", vec_json(cal.gyro_bias_rad_s * kRadToDeg)},
         {"gyro_bias_sigma_rad_s", vec_json(cal.gyro_bias_sigma_rad_s)},
         {"gyro_std_rad_s", vec_json(cal.gyro_std_rad_s)},
         {"gyr_samples", cal.gyr_samples},
         {"has_acc", cal.has_acc},
         {"acc_samples", cal.acc_samples},
         {"acc_mean_mps2", vec_json(cal.acc_mean_mps2)},
         {"acc_rest_assumed_mps2", vec_json(Vec3(o.acc_rest[0], o.acc_rest[1], o.acc_rest[2]))},
         {"acc_bias_determined", cal.acc_bias_determined},
         {"acc_bias_mps2", cal.acc_bias_determined ? vec_json(cal.acc_bias_mps2) : json(nullptr)},
         {"acc_bias_sigma_mps2", vec_json(cal.acc_bias_sigma_mps2)},
         {"acc_std_mps2", vec_json(cal.acc_std_mps2)},
         {"acc_norm_error_mps2", cal.acc_norm_error_mps2},
         {"mounting_angle_deg", cal.mounting_angle_rad * kRadToDeg},
         {"rest_s", cal.rest_s},
         {"gyro_interval_spread_rad_s", cal.gyro_interval_spread_rad_s},
         {"intervals", intervals}};
  return j;
}

void print_bias_table(const BiasOptions& o, const est::BiasCalibration& cal) {
  io::ResultTable table({{"field"}, {"value"}});
  auto row = [&](const std::string& k, const std::string& v) { table.add_row({k, v}); };
  row("input", o.input);
  row("window", o.window == "auto" ? "auto (rest phases of the stillness detector)"
                                   : "first " + fmt::format("{:g}", o.window_s) + " s");
  row("status", std::string(est::to_string(cal.status)));
  if (!cal.ok()) row("reason", cal.message);
  row("rest_s", num_text(cal.rest_s, 2) + " in " + std::to_string(cal.intervals.size()) + " span" +
                    (cal.intervals.size() == 1 ? "" : "s"));
  row("gyro_bias_rad_s", vec_text(cal.gyro_bias_rad_s, 6));
  row("gyro_bias_dps", vec_text(cal.gyro_bias_rad_s * kRadToDeg, 4));
  row("gyro_bias_sigma_dps", vec_text(cal.gyro_bias_sigma_rad_s * kRadToDeg, 4));
  row("gyro_std_dps", vec_text(cal.gyro_std_rad_s * kRadToDeg, 4));
  if (cal.intervals.size() > 1) {
    row("gyro_spread_dps", num_text(cal.gyro_interval_spread_rad_s * kRadToDeg, 4) +
                               " (largest difference between the spans' means)");
  }
  if (cal.has_acc) {
    row("acc_mean_mps2", vec_text(cal.acc_mean_mps2, 4));
    row("acc_bias_mps2", cal.acc_bias_determined
                             ? vec_text(cal.acc_bias_mps2, 4) + " (assuming rest reads " +
                                   vec_text(Vec3(o.acc_rest[0], o.acc_rest[1], o.acc_rest[2]), 2) +
                                   ")"
                             : std::string("not determined (no mounting assumed)"));
    row("acc_bias_sigma_mps2", vec_text(cal.acc_bias_sigma_mps2, 4));
    row("acc_norm_error_mps2", num_text(cal.acc_norm_error_mps2, 4) + " (|mean| − g)");
    row("mounting_angle_deg", num_text(cal.mounting_angle_rad * kRadToDeg, 2));
  }
  table.write_table(std::cout);
}

void run_bias(const BiasOptions& o) {
  const io::OutputFormat format = io::parse_output_format(o.format);
  if (o.acc_rest.size() != 3) throw UsageError("--acc-rest: expected x,y,z");
  est::BiasCalibrationOptions options;
  options.mode = o.window == "auto" ? est::BiasWindowMode::kAuto : est::BiasWindowMode::kFirst;
  if (!(o.window_s > 0.0)) throw UsageError("--window-s must be positive");
  options.first_window_s = o.window_s;
  options.expected_rest_specific_force = Vec3(o.acc_rest[0], o.acc_rest[1], o.acc_rest[2]);
  const ImuRecording rec = io::read_recording_csv(o.input);
  const est::BiasCalibration cal = est::calibrate_bias(rec, options);
  const json result = bias_json(o, cal);
  if (!o.out.empty()) {
    io::claim_output_dir(o.out, "--out");
    write_json_file(fs::path(o.out) / "bias_calibration.json", result);
  }
  if (format == io::OutputFormat::kTable) {
    print_bias_table(o, cal);
  } else {
    io::write_json_result(std::cout, nlohmann::ordered_json::parse(result.dump()), format);
  }
  if (!cal.ok()) {
    throw std::runtime_error("calibrate bias: " + o.input + ": refused (" +
                             std::string(est::to_string(cal.status)) + "): " + cal.message);
  }
}

// ---------------------------------------------------------------------------------------------

void add_calibrate_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "calibrate", "Calibrate from recordings: magnetometer hard/soft iron, gyro/acc bias");
  cmd->require_subcommand(1);

  auto mag = std::make_shared<MagOptions>();
  CLI::App* m = cmd->add_subcommand(
      "mag",
      "Magnetometer hard iron from a turntable rotation (paper Fig. 4), z offset from a "
      "flipped pair, soft iron by ellipse or ellipsoid");
  m->add_option("--input", mag->input, "Rotation recording CSV: t_s,gx,gy,gz,ax,ay,az,mx,my,mz")
      ->required();
  m->add_option("--flipped", mag->flipped,
                "Second rotation with the sensor turned over: gives the z offset (circle, "
                "ellipse); pooled with --input for the ellipsoid");
  m->add_option("--fit", mag->fit,
                "Model: circle (hard iron x-y), ellipse (+ 2-D soft iron), "
                "ellipsoid (3-D hard + soft iron, needs sphere coverage)")
      ->check(CLI::IsMember({"circle", "ellipse", "ellipsoid"}))
      ->capture_default_str();
  m->add_option("--expected-horizontal-ut", mag->expected_horizontal_uT,
                "Expected horizontal field, µT: gates the circle/ellipse radius")
      ->check(finite_in(0.0, 1e4));
  m->add_option("--expected-total-ut", mag->expected_total_uT,
                "Expected total field |B|, µT: gates the ellipsoid radius")
      ->check(finite_in(0.0, 1e4));
  m->add_option("--samples", mag->samples,
                "Magnetometer samples to fit: motion (while the gyro says the table turns) or all")
      ->check(CLI::IsMember({"motion", "all"}))
      ->capture_default_str();
  m->add_option("--motion-threshold", mag->motion_threshold_dps,
                "Rotation rate that counts as motion, °/s")
      ->check(finite_in(0.0, 1e4))
      ->capture_default_str();
  m->add_option("--min-arc-deg", mag->min_arc_deg,
                "Override the covered-arc gate, degrees (default 180 circle, 270 ellipse)")
      ->check(finite_in(0.0, 360.0));
  m->add_option("--out", mag->out,
                "Directory for mag_calibration.json and the x-y plot mag_xy.{png,svg}");
  m->add_option("--write-calibrated", mag->write_calibrated,
                "Write the input recording with calibrated magnetometer samples to this CSV");
  m->add_flag("!--no-plots", mag->plots, "Do not render the plot with gnuplot");
  add_format_option(m, mag->format, "Output format");
  m->callback([mag] { run_mag(*mag); });

  auto bias = std::make_shared<BiasOptions>();
  CLI::App* b = cmd->add_subcommand(
      "bias", "Gyro and accelerometer bias from rest phases (default: the paper's first 60 s)");
  b->add_option("--input", bias->input, "Recording CSV: t_s,gx,gy,gz,ax,ay,az,mx,my,mz")
      ->required();
  b->add_option("--window", bias->window,
                "first60: the first --window-s seconds (checked for rest); auto: every rest "
                "phase the stillness detector finds")
      ->check(CLI::IsMember({"first60", "auto"}))
      ->capture_default_str();
  b->add_option("--window-s", bias->window_s, "Length of the first window, s")
      ->check(finite_in(1e-3, 1e7))
      ->capture_default_str();
  b->add_option("--acc-rest", bias->acc_rest,
                "Specific force at rest for the mounting, sensor frame, m/s² (chip up: 0,0,9.81; "
                "0,0,0: no assumption, only |mean| − g is reported)")
      ->check(finite_in(-1e3, 1e3))
      ->delimiter(',')
      ->expected(3);
  b->add_option("--out", bias->out, "Directory for bias_calibration.json");
  add_format_option(b, bias->format, "Output format");
  b->callback([bias] { run_bias(*bias); });
}

const CommandRegistration kCalibrateRegistration{40, add_calibrate_command};

}  // namespace
}  // namespace imurig::cli
