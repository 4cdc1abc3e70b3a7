// Noise-model files (Kalibr YAML, JSON) and the model's conversions into the filters' and the
// simulator's parameters.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

#include "estimators/eskf.hpp"
#include "estimators/noise_model.hpp"
#include "estimators/sensor_noise.hpp"
#include "rig/io/noise_model_io.hpp"
#include "rig/sim/noise_model_sim.hpp"
#include "rig/sim/sim_profiles.hpp"

namespace imurig {
namespace {

namespace fs = std::filesystem;
using est::NoiseModel;
using est::NoiseTerm;
using est::TermStatus;

// A model as an identification leaves it: every status, intervals, windows, per-axis values.
NoiseModel sample_model() {
  NoiseModel m;
  m.update_rate_hz = 100.0;
  for (int a = 0; a < 3; ++a) {
    for (est::ImuTriad triad : {est::ImuTriad::kGyro, est::ImuTriad::kAcc}) {
      est::AxisNoise& axis = m.triad(triad).axes[static_cast<std::size_t>(a)];
      const double s = (triad == est::ImuTriad::kGyro ? 1e-4 : 1e-3) * (1.0 + 0.37 * a);
      for (NoiseTerm t : est::kNoiseTerms) {
        est::TermValue& v = axis[t];
        v.value = s * (1.0 + static_cast<double>(est::term_index(t))) / 3.0;
        v.status = TermStatus::kIdentified;
        v.lower = 0.9 * v.value;
        v.upper = 1.1 * v.value;
        v.window_lower_s = 0.1 * (1.0 + static_cast<double>(est::term_index(t)));
        v.window_upper_s = 10.0 * v.window_lower_s;
      }
      axis[NoiseTerm::kRateRamp].status = TermStatus::kUpperBound;
      axis[NoiseTerm::kRateRamp].lower = 0.0;
      axis[NoiseTerm::kRateRamp].upper = axis[NoiseTerm::kRateRamp].value;
      axis[NoiseTerm::kRateRamp].window_lower_s = std::numeric_limits<double>::quiet_NaN();
      axis[NoiseTerm::kRateRamp].window_upper_s = std::numeric_limits<double>::quiet_NaN();
      axis[NoiseTerm::kQuantization].status = TermStatus::kDisabled;
      axis[NoiseTerm::kQuantization].value = 0.0;
      axis[NoiseTerm::kQuantization].lower = std::numeric_limits<double>::quiet_NaN();
      axis[NoiseTerm::kQuantization].upper = std::numeric_limits<double>::quiet_NaN();
      axis.bias_instability_tau_s = 12.5 + a;
    }
  }
  return m;
}

bool same(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) || a == b;
}

fs::path temp_dir() {
  const fs::path dir = fs::temp_directory_path() / ("noise_io_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

TEST(NoiseModelJson, RoundTripIsExact) {
  const NoiseModel m = sample_model();
  const std::string text = io::format_noise_json(m);
  const NoiseModel back = io::parse_noise_json(text, "mem.json");
  EXPECT_EQ(back.update_rate_hz, m.update_rate_hz);
  for (est::ImuTriad triad : {est::ImuTriad::kGyro, est::ImuTriad::kAcc}) {
    for (std::size_t a = 0; a < 3; ++a) {
      const est::AxisNoise& x = m.triad(triad).axes[a];
      const est::AxisNoise& y = back.triad(triad).axes[a];
      EXPECT_TRUE(same(x.bias_instability_tau_s, y.bias_instability_tau_s));
      for (NoiseTerm t : est::kNoiseTerms) {
        EXPECT_EQ(x[t].status, y[t].status);
        EXPECT_TRUE(same(x[t].value, y[t].value)) << est::to_string(t);
        EXPECT_TRUE(same(x[t].lower, y[t].lower)) << est::to_string(t);
        EXPECT_TRUE(same(x[t].upper, y[t].upper)) << est::to_string(t);
        EXPECT_TRUE(same(x[t].window_lower_s, y[t].window_lower_s)) << est::to_string(t);
        EXPECT_TRUE(same(x[t].window_upper_s, y[t].window_upper_s)) << est::to_string(t);
      }
    }
  }
  // Both unit systems are in the file.
  EXPECT_NE(text.find("\"deg/sqrt(h)\""), std::string::npos);
  EXPECT_NE(text.find("\"rad/s/sqrt(Hz)\""), std::string::npos);
  EXPECT_NE(text.find("\"mg\""), std::string::npos);
  // And the file path works the same.
  const fs::path file = temp_dir() / "noise.json";
  io::write_noise_json(file, m);
  EXPECT_EQ(io::format_noise_json(io::read_noise_model(file)), text);
}

TEST(NoiseModelJson, ConventionalUnitsAreTheReferenceFactors) {
  // 1 °/√h = 2.9088821e-4 rad/s/√Hz; 1 (°/h)/√h = 8.0802280e-8 rad/s²/√Hz; 1 °/h = 4.8481368e-6
  // rad/s; 1 m/s/√h = 1/60 m/s²/√Hz.
  using est::ImuTriad;
  EXPECT_NEAR(2.9088821e-4 * est::conventional_unit(ImuTriad::kGyro, NoiseTerm::kRandomWalk).factor,
              1.0, 1e-7);
  EXPECT_NEAR(
      8.0802280e-8 * est::conventional_unit(ImuTriad::kGyro, NoiseTerm::kRateRandomWalk).factor,
      1.0, 1e-7);
  EXPECT_NEAR(
      4.8481368e-6 * est::conventional_unit(ImuTriad::kGyro, NoiseTerm::kBiasInstability).factor,
      1.0, 1e-7);
  EXPECT_DOUBLE_EQ(est::conventional_unit(ImuTriad::kAcc, NoiseTerm::kRandomWalk).factor, 60.0);
}

TEST(NoiseModelJson, BadFilesNameTheField) {
  const auto message = [](const std::string& text) {
    try {
      io::parse_noise_json(text, "bad.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("{").find("bad.json: not valid JSON"), std::string::npos);
  EXPECT_NE(message("{\"format\": \"x\"}").find("format"), std::string::npos);
  std::string text = io::format_noise_json(sample_model());
  const std::size_t at = text.find("\"rate_random_walk\"");
  std::string renamed = text;
  renamed.replace(at, 18, "\"rate_random_wal\"");
  EXPECT_NE(message(renamed).find("gyro.x.rate_random_walk"), std::string::npos)
      << message(renamed);
  std::string negative = text;
  // The first term (quantization) is disabled at 0, and "-0.0" is a valid zero: make the white
  // noise term negative instead.
  const std::size_t v = negative.find("\"value\": ", negative.find("\"random_walk\""));
  negative.insert(v + 9, "-");
  EXPECT_NE(message(negative).find(">= 0"), std::string::npos) << message(negative);
}

TEST(NoiseModelKalibr, RoundTripKeepsTheLargestAxis) {
  const NoiseModel m = sample_model();
  const std::string yaml = io::format_kalibr_yaml(m);
  for (const char* key :
       {"accelerometer_noise_density", "accelerometer_random_walk", "gyroscope_noise_density",
        "gyroscope_random_walk", "update_rate", "rostopic"}) {
    EXPECT_NE(yaml.find(std::string(key) + ":"), std::string::npos) << key << "\n" << yaml;
  }
  const NoiseModel back = io::parse_kalibr_yaml(yaml, "imu.yaml");
  EXPECT_EQ(back.update_rate_hz, 100.0);
  for (std::size_t a = 0; a < 3; ++a) {
    EXPECT_EQ(back.gyro.axes[a].value(NoiseTerm::kRandomWalk),
              m.gyro.values(NoiseTerm::kRandomWalk).maxCoeff());
    EXPECT_EQ(back.gyro.axes[a].value(NoiseTerm::kRateRandomWalk),
              m.gyro.values(NoiseTerm::kRateRandomWalk).maxCoeff());
    EXPECT_EQ(back.acc.axes[a].value(NoiseTerm::kRandomWalk),
              m.acc.values(NoiseTerm::kRandomWalk).maxCoeff());
    EXPECT_EQ(back.acc.axes[a].value(NoiseTerm::kRateRandomWalk),
              m.acc.values(NoiseTerm::kRateRandomWalk).maxCoeff());
    EXPECT_EQ(back.gyro.axes[a][NoiseTerm::kRandomWalk].status, TermStatus::kGiven);
    EXPECT_EQ(back.gyro.axes[a].value(NoiseTerm::kBiasInstability), 0.0);  // not in the format
  }
  // Written again, the file is the same: the values are exact.
  EXPECT_EQ(io::format_kalibr_yaml(back), yaml);
}

TEST(NoiseModelKalibr, ReadsAKalibrFileAndRefusesBadOnes) {
  const std::string kalibr =
      "#Accelerometers\n"
      "accelerometer_noise_density: 1.86e-03   #Noise density (continuous-time)\n"
      "accelerometer_random_walk:   4.33e-04   #Bias random walk\n"
      "\n"
      "#Gyroscopes\n"
      "gyroscope_noise_density:     1.87e-04   #Noise density (continuous-time)\n"
      "gyroscope_random_walk:       2.66e-05   #Bias random walk\n"
      "\n"
      "rostopic:                    /imu0      #the IMU ROS topic\n"
      "update_rate:                 200.0      #Hz (for discretization of the values above)\n";
  const NoiseModel m = io::parse_kalibr_yaml(kalibr, "kalibr.yaml");
  EXPECT_EQ(m.update_rate_hz, 200.0);
  EXPECT_EQ(m.gyro.axes[1].value(NoiseTerm::kRandomWalk), 1.87e-04);
  EXPECT_EQ(m.acc.axes[2].value(NoiseTerm::kRateRandomWalk), 4.33e-04);

  const auto message = [](const std::string& text) {
    try {
      io::parse_kalibr_yaml(text, "imu.yaml");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  std::string missing = kalibr;
  const std::size_t line = missing.find("gyroscope_random_walk");
  missing.erase(line, missing.find('\n', line) + 1 - line);
  EXPECT_NE(message(missing).find("missing key 'gyroscope_random_walk'"), std::string::npos)
      << message(missing);
  std::string word = kalibr;
  word.replace(word.find("1.87e-04"), 8, "abc");
  EXPECT_NE(message(word).find("imu.yaml:6: gyroscope_noise_density: 'abc' is not a number"),
            std::string::npos)
      << message(word);
  std::string negative = kalibr;
  negative.replace(negative.find("2.66e-05"), 8, "-1");
  EXPECT_NE(message(negative).find(">= 0"), std::string::npos);
  std::string rate = kalibr;
  rate.replace(rate.find("200.0"), 5, "0");
  EXPECT_NE(message(rate).find("update_rate"), std::string::npos);
  EXPECT_NE(message("[1, 2]").find("mapping"), std::string::npos);
  EXPECT_NE(message("a: [").find("not valid YAML"), std::string::npos);
  EXPECT_THROW(io::read_noise_model("/nonexistent/imu.yaml"), std::runtime_error);
}

TEST(NoiseModelConversion, FilterNoiseFromTheModel) {
  NoiseModel m = est::paper_noise_model();
  const est::FilterNoise f = est::filter_noise(m);
  const NoiseDensities paper = paper_noise();
  EXPECT_EQ(f.gyro_noise, paper.gyro_white);
  EXPECT_EQ(f.gyro_bias_walk, paper.gyro_bias_walk);
  EXPECT_DOUBLE_EQ(f.acc_sigma, paper.acc_white.maxCoeff() / std::sqrt(kImuSamplePeriodS));
  // Bias instability folds into the bias walk: K_B² = 3 (2 ln2/π) B² / τ_B.
  m.gyro.axes[0][NoiseTerm::kBiasInstability] = {1e-4, 0.9e-4, 1.1e-4, TermStatus::kIdentified};
  m.gyro.axes[0].bias_instability_tau_s = 30.0;
  const est::FilterNoise g = est::filter_noise(m);
  const double kb2 = 3.0 * (2.0 * std::log(2.0) / kPi) * 1e-8 / 30.0;
  EXPECT_NEAR(g.gyro_bias_walk.x(), std::sqrt(std::pow(paper.gyro_bias_walk.x(), 2) + kb2), 1e-15);
  est::EskfParams p;
  est::apply_noise_model(m, p);
  EXPECT_EQ(p.gyro_noise, g.gyro_noise);
  EXPECT_NO_THROW(p.validate());
}

TEST(NoiseModelConversion, SimulatorTakesTheRoundingBackOut) {
  // The identified N includes the register rounding; the simulator adds it again. So a model
  // whose N is √(N_paper² + LSB²Δt/12) gives back the paper's white density.
  NoiseModel m = est::paper_noise_model();
  const NoiseDensities paper = paper_noise();
  Vec3 measured;
  for (int a = 0; a < 3; ++a) {
    measured[a] = std::sqrt(std::pow(paper.gyro_white[a], 2) +
                            kGyroLsbRadS * kGyroLsbRadS * kImuSamplePeriodS / 12.0);
  }
  m.gyro.set(NoiseTerm::kRandomWalk, measured);
  m.gyro.axes[1][NoiseTerm::kRateRamp] = {1e-9, 0.0, 2e-9, TermStatus::kIdentified};
  m.acc.axes[0][NoiseTerm::kRateRandomWalk] = {5e-5, 0.0, 5e-5, TermStatus::kUpperBound};
  m.gyro.axes[2][NoiseTerm::kBiasInstability] = {2e-5, 1e-5, 3e-5, TermStatus::kIdentified};
  m.gyro.axes[2].bias_instability_tau_s = 18.926;
  sim::Bno055Config imu;
  const std::vector<std::string> notes = sim::apply_noise_model(m, imu);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(imu.gyro.white_density[a] / paper.gyro_white[a], 1.0, 1e-12) << a;
  }
  EXPECT_EQ(imu.gyro.bias_walk_density, paper.gyro_bias_walk);
  EXPECT_EQ(imu.acc.bias_walk_density.x(), 0.0);  // an upper bound is not injected
  EXPECT_NEAR(imu.gyro.bias_instability_sigma.z(), 2e-5 * 0.6642824703 / 0.61736, 1e-18);
  EXPECT_NEAR(imu.gyro.bias_instability_tau_s, 10.0, 1e-9);
  bool ramp_note = false;
  for (const std::string& n : notes) ramp_note |= n.find("gyro.y: rate_ramp") != std::string::npos;
  EXPECT_TRUE(ramp_note);
  // As --sim overrides they set the same fields.
  sim::SimConfig config = sim::make_sim_config(sim::SimProfile::kPaper);
  est::ParamBinder binder;
  sim::bind_params(config, binder);
  for (const auto& [key, value] : sim::noise_model_overrides(m, config.imu)) binder.set(key, value);
  EXPECT_EQ(config.imu.gyro.white_density, imu.gyro.white_density);
  EXPECT_EQ(config.imu.gyro.bias_instability_sigma, imu.gyro.bias_instability_sigma);
  EXPECT_EQ(config.imu.gyro.bias_instability_tau_s, imu.gyro.bias_instability_tau_s);
}

TEST(NoiseModelConversion, InvalidModelsAreRefused) {
  NoiseModel m = est::paper_noise_model();
  m.update_rate_hz = 0.0;
  EXPECT_THROW(m.validate(), std::invalid_argument);
  m = est::paper_noise_model();
  m.acc.axes[1][NoiseTerm::kRandomWalk].value = std::numeric_limits<double>::quiet_NaN();
  try {
    m.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("acc.y.random_walk"), std::string::npos) << e.what();
  }
  EXPECT_THROW(io::format_kalibr_yaml(m), std::invalid_argument);
}

}  // namespace
}  // namespace imurig
