// Evaluation driver for filter development: runs one estimator on recordings with truth
// (tests/data/broad/README.md layout) and prints BROAD's scores. Not a test; links only the
// estimators library, so a filter change rebuilds in seconds.
//   broad_eval DIR ESTIMATOR [--param key=value]... [--replay] [--init-window S]
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "estimators/initialisation.hpp"
#include "estimators/registry.hpp"
#include "estimators/replay.hpp"

using namespace imurig;

namespace {

struct Truth {
  std::vector<double> t;
  std::vector<Quat> q;
  std::vector<int> moving;
};

std::vector<std::vector<double>> read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    const char* p = line.c_str();
    char* end = nullptr;
    while (*p) {
      r.push_back(std::strtod(p, &end));
      p = end;
      if (*p == ',')
        ++p;
      else
        break;
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

struct Score {
  double total = 0, heading = 0, incl = 0;
};

Score score(const std::vector<est::EstimateSample>& est, const Truth& truth) {
  double st = 0, sh = 0, si = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < est.size() && i < truth.q.size(); ++i) {
    if (!truth.moving[i] || !std::isfinite(truth.q[i].w())) continue;
    Quat e = est[i].q_wb * truth.q[i].conjugate();
    if (e.w() < 0) e.coeffs() = -e.coeffs();
    const double w = std::min(1.0, e.w());
    const double t = 2 * std::acos(w);
    const double h = 2 * std::atan(std::abs(e.z() / e.w()));
    const double inc = 2 * std::acos(std::min(1.0, std::sqrt(e.w() * e.w() + e.z() * e.z())));
    st += t * t;
    sh += h * h;
    si += inc * inc;
    ++n;
  }
  const double dn = static_cast<double>(n);
  return {std::sqrt(st / dn) * kRadToDeg, std::sqrt(sh / dn) * kRadToDeg,
          std::sqrt(si / dn) * kRadToDeg};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: broad_eval DIR ESTIMATOR [--param k=v]... [--replay] [--only PREFIX]\n";
    return 2;
  }
  const std::string dir = argv[1];
  const std::string name = argv[2];
  est::EstimatorSetup setup;
  setup.overrides.emplace_back("gyro_range", "100");
  bool use_replay = false;
  double init_window = 1.0;
  std::string only;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--param" && i + 1 < argc) {
      const std::string kv = argv[++i];
      const auto eq = kv.find('=');
      setup.overrides.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    } else if (a == "--replay") {
      use_replay = true;
    } else if (a == "--init-window") {
      init_window = std::stod(argv[++i]);
    } else if (a == "--only") {
      only = argv[++i];
    }
  }
  std::vector<std::string> trials;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (f.size() > 4 && f.ends_with(".csv") && !f.ends_with("_truth.csv") &&
        (only.empty() || f.rfind(only, 0) == 0))
      trials.push_back(f.substr(0, f.size() - 4));
  }
  std::sort(trials.begin(), trials.end());
  double sum = 0;
  for (const std::string& t : trials) {
    const auto rows = read_csv(dir + "/" + t + ".csv");
    const auto trows = read_csv(dir + "/" + t + "_truth.csv");
    ImuRecording rec;
    for (const auto& r : rows) {
      const std::int64_t ns = s_to_ns(r[0]);
      rec.gyr.push_back({ns, Vec3(r[1], r[2], r[3])});
      rec.acc.push_back({ns, Vec3(r[4], r[5], r[6])});
      rec.mag.push_back({ns, Vec3(r[7], r[8], r[9])});
    }
    Truth truth;
    for (const auto& r : trows) {
      truth.t.push_back(r[0]);
      truth.q.push_back(Quat(r[1], r[2], r[3], r[4]));
      truth.moving.push_back(static_cast<int>(r[5]));
    }
    setup.b0_world_uT = est::reference_field_from_rest(rec, init_window);
    auto f = est::make_estimator(name, setup);
    const est::InitialState init =
        est::initial_state(rec, est::InitMode::kAligned, setup.b0_world_uT, init_window);
    f->reset(init.q_wb, init.gyro_bias_rad_s);
    std::vector<est::EstimateSample> out;
    if (use_replay) {
      est::ReplayOptions ro;
      ro.gyro_timing = est::GyroTiming::kIntervalEndingAtSample;
      out = est::replay(rec, *f, ro);
    } else {
      out.resize(rec.gyr.size());
      for (std::size_t i = 0; i < rec.gyr.size(); ++i) {
        if (i > 0) f->update_gyr(rec.gyr[i].v, ns_to_s(rec.gyr[i].t_ns - rec.gyr[i - 1].t_ns));
        f->update_acc(rec.acc[i].v);
        f->update_mag(rec.mag[i].v);
        out[i].q_wb = f->attitude();
      }
    }
    const Score s = score(out, truth);
    sum += s.total;
    std::printf("%-36s total %6.2f heading %6.2f incl %6.2f\n", t.c_str(), s.total, s.heading,
                s.incl);
  }
  std::printf("%-36s total %6.2f\n", "mean", sum / static_cast<double>(trials.size()));
  return 0;
}
