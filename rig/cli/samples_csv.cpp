#include "rig/cli/samples_csv.hpp"

#include <algorithm>
#include <fstream>
#include <stdexcept>
#include <string>

#include "estimators/metrics.hpp"
#include "estimators/quaternion.hpp"
#include "rig/io/float_format.hpp"
#include "rig/io/owned_dir.hpp"
#include "rig/io/recording_csv.hpp"

namespace imurig::cli {
namespace {

void append(std::string& line, double v) {
  line += ',';
  io::append_shortest(line, v);
}

}  // namespace

void write_samples_csv(const std::filesystem::path& dir, const analysis::StudyCase& c) {
  io::claim_output_dir(dir, "--samples-csv");  // new, empty, or rig's own output before
  for (const analysis::EstimatorRun& run : c.estimator_runs) {
    const std::filesystem::path path =
        dir / ("s" + std::to_string(c.scenario.id) + "_seed" + std::to_string(c.seed) + "_" +
               run.estimator + "_" + std::string(analysis::to_string(run.init)) + ".csv");
    const std::vector<est::ErrorSample> errors = est::attitude_error_series(c.truth, run.estimates);
    std::string text =
        "t_s,true_qw,true_qx,true_qy,true_qz,qw,qx,qy,qz,true_bx,true_by,true_bz,bx,by,bz,"
        "total_deg,heading_deg,inclination_deg,yaw_error_deg,pitch_error_deg,in_motion\n";
    const std::size_t n = std::min({c.truth.size(), run.estimates.size(), errors.size()});
    text.reserve(n * 260);
    for (std::size_t i = 0; i < n; ++i) {
      const est::TruthSample& t = c.truth[i];
      const est::EstimateSample& e = run.estimates[i];
      const Quat q = same_hemisphere(e.q_wb, t.q_wb);
      io::append_time_s(text, t.t_ns);
      for (double v :
           {t.q_wb.w(), t.q_wb.x(), t.q_wb.y(), t.q_wb.z(), q.w(), q.x(), q.y(), q.z()}) {
        append(text, v);
      }
      const Vec3 true_bias = t.gyro_bias_rad_s.value_or(Vec3::Zero());
      for (int k = 0; k < 3; ++k) append(text, true_bias[k]);
      for (int k = 0; k < 3; ++k) append(text, e.gyro_bias[k]);
      const est::ErrorSample& err = errors[i];
      for (double v : {err.total_deg, err.heading_deg, err.inclination_deg, err.yaw_error_deg,
                       err.pitch_error_deg}) {
        append(text, v);
      }
      text += err.in_motion ? ",1\n" : ",0\n";
    }
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error(path.string() + ": cannot write the samples CSV");
  }
}

}  // namespace imurig::cli
