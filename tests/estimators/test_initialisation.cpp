#include "estimators/initialisation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "estimators/quaternion.hpp"
#include "rig/sim/normal.hpp"

namespace imurig::est {
namespace {

const Vec3 kSimulatedB0(5.0, 8.0, 18.5);  // µT, the paper's simulated field (NED)

struct Noise {
  double gyr = 0.0;  // per-sample σ, rad/s
  double acc = 0.0;  // m/s²
  double mag = 0.0;  // µT
};

// A module at rest at q_true for 100 s, then turning about world z at 36 °/s (the window must
// ignore the motion). Gyro and accelerometer at 100 Hz, magnetometer at 40 Hz, from t0.
ImuRecording rest_then_turn(const Quat& q_true, const Vec3& bias, const Noise& noise,
                            bool with_mag = true, std::int64_t t0_ns = 5'000'000'000) {
  sim::NormalGenerator rng(21);
  auto noisy = [&](double sigma) {
    return Vec3(rng.normal(0, sigma), rng.normal(0, sigma), rng.normal(0, sigma));
  };
  const double rate = 36.0 * kDegToRad;
  auto attitude = [&](double t) {
    return from_euler_zyx(rate * std::max(0.0, t - 100.0), 0, 0) * q_true;
  };
  ImuRecording rec;
  for (int k = 0; k < 15'000; ++k) {
    const double t = 0.01 * k;
    const Quat q = attitude(t);
    const Vec3 w_body = t > 100.0 ? Vec3(q.conjugate() * Vec3(0, 0, rate)) : Vec3::Zero();
    rec.gyr.push_back({t0_ns + s_to_ns(t), w_body + bias + noisy(noise.gyr)});
    rec.acc.push_back(
        {t0_ns + s_to_ns(t + 0.003), q.conjugate() * (-gravity_world()) + noisy(noise.acc)});
  }
  if (with_mag) {
    for (int k = 0; k < 6'000; ++k) {
      const double t = 0.025 * k + 0.001;
      rec.mag.push_back(
          {t0_ns + s_to_ns(t), attitude(t).conjugate() * kSimulatedB0 + noisy(noise.mag)});
    }
  }
  return rec;
}

const Quat kChipUp = from_euler_zyx(30.0 * kDegToRad, 2.0 * kDegToRad, kPi - 0.05);

TEST(Initialisation, PaperModeIsIdentityAndTheMeanGyroOfTheFirstMinute) {
  const Vec3 bias = Vec3(0.3, -0.2, 0.6) * kDegToRad;
  const ImuRecording rec = rest_then_turn(kChipUp, bias, {0.05 * kDegToRad, 0.02, 0.3});
  const InitialState s = initial_state(rec, InitMode::kPaper, kSimulatedB0);
  EXPECT_EQ(s.q_wb.coeffs(), Quat::Identity().coeffs());
  EXPECT_EQ(s.heading, InitHeading::kIdentity);
  EXPECT_EQ(s.gyr_samples, 6000u);  // [t0, t0 + 60 s) at 100 Hz
  // σ/√6000 = 0.00065 °/s per axis.
  EXPECT_LT((s.gyro_bias_rad_s - bias).norm() * kRadToDeg, 0.004);

  // Exactly the mean of the window's samples.
  Vec3 sum = Vec3::Zero();
  for (std::size_t k = 0; k < 6000; ++k) sum += rec.gyr[k].v;
  EXPECT_LT((s.gyro_bias_rad_s - sum / 6000.0).norm(), 1e-15);

  // A window reaching into the motion is not at rest: the mean moves (the caller's choice).
  const InitialState long_window = initial_state(rec, InitMode::kPaper, kSimulatedB0, 120.0);
  EXPECT_GT((long_window.gyro_bias_rad_s - bias).norm() * kRadToDeg, 1.0);
}

TEST(Initialisation, AlignedModeRecoversTheRestAttitude) {
  const ImuRecording exact = rest_then_turn(kChipUp, Vec3::Zero(), {});
  const InitialState s = initial_state(exact, InitMode::kAligned, kSimulatedB0);
  EXPECT_EQ(s.heading, InitHeading::kMagnetometer);
  EXPECT_EQ(s.acc_samples, 6000u);
  EXPECT_EQ(s.mag_samples, 2400u);
  EXPECT_LT(attitude_angle(s.q_wb, kChipUp), 1e-12);
  // Consistent vectors: the Wahba loss is rounding of λ0 = Σ a_i (the weights are ~1e7 here).
  const QMethodWeights w = q_method_weights(exact);
  EXPECT_LT(s.q_method_loss, 1e-14 * (w.acc + w.mag));

  const ImuRecording noisy = rest_then_turn(kChipUp, Vec3::Zero(), {0.001, 0.02, 0.3});
  const InitialState n = initial_state(noisy, InitMode::kAligned, kSimulatedB0);
  EXPECT_LT(attitude_angle(n.q_wb, kChipUp) * kRadToDeg, 0.05);
}

TEST(Initialisation, AlignedWithoutMagnetometerIsTiltWithYawZero) {
  const ImuRecording rec = rest_then_turn(kChipUp, Vec3::Zero(), {}, false);
  const InitialState s = initial_state(rec, InitMode::kAligned, Vec3::Zero());
  EXPECT_EQ(s.heading, InitHeading::kYawZero);
  const Vec3 euler = euler_zyx(s.q_wb);
  const Vec3 euler_true = euler_zyx(kChipUp);
  EXPECT_NEAR(euler.x(), 0.0, 1e-12);
  EXPECT_NEAR(euler.y(), euler_true.y(), 1e-12);
  EXPECT_NEAR(euler.z(), euler_true.z(), 1e-12);
  // Predicted rest accelerometer matches the measured direction.
  const Vec3 predicted = s.q_wb.conjugate() * (-Vec3::UnitZ());
  EXPECT_LT((predicted - rec.acc.front().v.normalized()).norm(), 1e-12);
}

TEST(Initialisation, ReferenceFieldFromRestIsMagneticNorthNed) {
  const ImuRecording rec = rest_then_turn(kChipUp, Vec3::Zero(), {});
  const Vec3 b0 = reference_field_from_rest(rec);
  EXPECT_NEAR(b0.x(), std::hypot(5.0, 8.0), 1e-10);
  EXPECT_EQ(b0.y(), 0.0);
  EXPECT_NEAR(b0.z(), 18.5, 1e-10);
  // In that frame north is magnetic north: the aligned yaw is the true yaw minus the declination.
  const InitialState s = initial_state(rec, InitMode::kAligned, b0);
  const double declination = std::atan2(8.0, 5.0);
  EXPECT_NEAR(std::remainder(euler_zyx(s.q_wb).x() - (30.0 * kDegToRad - declination), 2.0 * kPi),
              0.0, 1e-10);
}

TEST(Initialisation, QMethodWeightsAreInverseVariancesOfTheNormalisedVectors) {
  const ImuRecording rec = rest_then_turn(kChipUp, Vec3::Zero(), {0.001, 0.02, 0.3});
  const QMethodWeights w = q_method_weights(rec);
  // Across the gravity direction the normalised accelerometer varies by σ/g; the magnetometer by
  // σ/|B|. 6000 and 2400 samples estimate σ to about 1.5 %.
  const double acc_sigma = 0.02 / kGravity;
  const double mag_sigma = 0.3 / kSimulatedB0.norm();
  EXPECT_NEAR(w.acc_sigma / acc_sigma, 1.0, 0.05);
  EXPECT_NEAR(w.mag_sigma / mag_sigma, 1.0, 0.05);
  EXPECT_DOUBLE_EQ(w.acc, 1.0 / (w.acc_sigma * w.acc_sigma));
  EXPECT_DOUBLE_EQ(w.mag, 1.0 / (w.mag_sigma * w.mag_sigma));

  // Constant (noise-free) data: the weights are floored at the register rounding noise.
  const QMethodWeights floor = q_method_weights(rest_then_turn(kChipUp, Vec3::Zero(), {}));
  EXPECT_NEAR(floor.acc_sigma, 0.01 / std::sqrt(12.0) / kGravity, 1e-12);
  EXPECT_NEAR(floor.mag_sigma, (1.0 / 16.0) / std::sqrt(12.0) / kSimulatedB0.norm(), 1e-12);
  EXPECT_TRUE(std::isfinite(floor.acc));

  // No magnetometer: weight 0.
  EXPECT_EQ(q_method_weights(rest_then_turn(kChipUp, Vec3::Zero(), {}, false)).mag, 0.0);
}

template <typename Exception, typename F>
void expect_error(F f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one mentioning '" << fragment << "'";
  } catch (const Exception& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Initialisation, ErrorsNameTheProblem) {
  const ImuRecording rec = rest_then_turn(kChipUp, Vec3::Zero(), {});
  expect_error<std::invalid_argument>(
      [&] { initial_state(rec, InitMode::kPaper, kSimulatedB0, 0.0); }, "window_s");
  expect_error<std::invalid_argument>(
      [&] { initial_state(rec, InitMode::kPaper, kSimulatedB0, std::nan("")); }, "window_s");

  ImuRecording no_gyro = rec;
  no_gyro.gyr.clear();
  expect_error<std::runtime_error>([&] { initial_state(no_gyro, InitMode::kPaper, kSimulatedB0); },
                                   "0 gyro samples in the first 60 s");

  ImuRecording no_acc = rec;
  no_acc.acc.clear();
  EXPECT_NO_THROW(initial_state(no_acc, InitMode::kPaper, kSimulatedB0));
  expect_error<std::runtime_error>([&] { initial_state(no_acc, InitMode::kAligned, kSimulatedB0); },
                                   "accelerometer samples");
  expect_error<std::runtime_error>([&] { initial_state(rec, InitMode::kAligned, Vec3::Zero()); },
                                   "b0_world_uT");

  ImuRecording parallel = rec;
  for (TriadSample& s : parallel.mag) s.v = rec.acc.front().v;
  expect_error<std::runtime_error>(
      [&] { initial_state(parallel, InitMode::kAligned, kSimulatedB0); }, "parallel");
  expect_error<std::runtime_error>([&] { reference_field_from_rest(parallel); },
                                   "horizontal field");

  ImuRecording no_mag = rec;
  no_mag.mag.clear();
  expect_error<std::runtime_error>([&] { reference_field_from_rest(no_mag); },
                                   "magnetometer samples");

  ImuRecording one_acc = rec;
  one_acc.acc.resize(1);
  expect_error<std::runtime_error>([&] { q_method_weights(one_acc); }, "need at least 2");
}

}  // namespace
}  // namespace imurig::est
