// The pipeline's hard iron on motion that is not about one axis (hand-held, tumbling): no x-y
// circle; an ellipsoid over the whole recording when the motion covered the sphere, its offset
// removed only when it stands out of the fit's residual, and a clear reason otherwise.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "estimators/quaternion.hpp"
#include "rig/analysis/pipeline.hpp"
#include "rig/sim/normal.hpp"

namespace imurig::analysis {
namespace {

const Vec3 kFieldNed_uT(20.0, 1.5, 44.0);
constexpr double kRateHz = 100.0;

// 5 s at rest, then `motion_s` of rotation at rate ω_b(t) (body frame), gyro and accelerometer
// exact, the magnetometer with `offset_uT` and seeded white noise of `noise_uT` per axis.
template <class Omega>
ImuRecording tumbling(double motion_s, const Omega& omega_b, const Vec3& offset_uT,
                      double noise_uT) {
  sim::NormalGenerator noise(11);
  ImuRecording rec;
  Quat q = Quat::Identity();  // q_wb, NED
  const double dt = 1.0 / kRateHz;
  const int n = static_cast<int>((5.0 + motion_s) * kRateHz);
  for (int i = 0; i < n; ++i) {
    const double t = i * dt;
    const Vec3 w = t < 5.0 ? Vec3::Zero() : omega_b(t);
    const std::int64_t t_ns = s_to_ns(t);
    rec.gyr.push_back({t_ns, w});
    rec.acc.push_back({t_ns, q.conjugate() * Vec3(0.0, 0.0, -9.80665)});
    const Vec3 m =
        q.conjugate() * kFieldNed_uT + offset_uT +
        Vec3(noise.normal(0.0, noise_uT), noise.normal(0.0, noise_uT), noise.normal(0.0, noise_uT));
    rec.mag.push_back({t_ns, m});
    q = (q * quat_exp(w * dt)).normalized();
  }
  return rec;
}

Vec3 tumble(double t) {
  return 1.2 * Vec3(std::sin(0.31 * t), std::cos(0.17 * t), std::sin(0.23 * t + 1.0));
}

TEST(HandHeldHardIron, EllipsoidOffsetRemovedWhenTheMotionCoversTheSphere) {
  const Vec3 offset(6.0, -4.0, 5.0);
  ImuRecording rec = tumbling(120.0, tumble, offset, 0.3);
  const CalibrationResult c = calibrate_recording(rec, std::nullopt, PipelineOptions{});
  ASSERT_TRUE(c.hard_iron.applied) << c.hard_iron.reason;
  EXPECT_EQ(c.hard_iron.calibration.model, est::MagFitModel::kEllipsoid);
  EXPECT_LT((c.hard_iron.offset_uT - offset).norm(), 0.3);
  EXPECT_NEAR(c.hard_iron.radius_uT, kFieldNed_uT.norm(), 0.5);
  ASSERT_EQ(c.records.size(), 2u);
  EXPECT_EQ(c.records[1].method, "ellipsoid-fit-recording");
  EXPECT_TRUE(c.records[1].value.contains("soft_iron"));
  // Removed from the samples the estimators get (calibrate_recording works in place).
  EXPECT_LT((rec.mag.front().v - Vec3(kFieldNed_uT)).norm(), 1.5);
}

TEST(HandHeldHardIron, AnOffsetWithinTheResidualIsLeftInAndSaysWhy) {
  ImuRecording rec = tumbling(120.0, tumble, Vec3(0.1, 0.0, -0.1), 1.0);
  const CalibrationResult c = calibrate_recording(rec, std::nullopt, PipelineOptions{});
  EXPECT_FALSE(c.hard_iron.applied);
  EXPECT_NE(c.hard_iron.reason.find("within the fit's rms residual"), std::string::npos)
      << c.hard_iron.reason;
  EXPECT_NE(c.hard_iron.reason.find("the motion is not about one axis"), std::string::npos)
      << c.hard_iron.reason;
}

TEST(HandHeldHardIron, PoorCoverageRefusesTheEllipsoid) {
  // Rocking by ±0.5 rad about x and y: the field stays in one cap of the sphere.
  const auto rocking = [](double t) {
    return Vec3(0.5 * 0.9 * std::cos(0.9 * t), 0.5 * 0.7 * std::cos(0.7 * t), 0.0);
  };
  const Vec3 offset(6.0, -4.0, 5.0);
  ImuRecording rec = tumbling(60.0, rocking, offset, 0.3);
  const CalibrationResult c = calibrate_recording(rec, std::nullopt, PipelineOptions{});
  EXPECT_FALSE(c.hard_iron.applied);
  EXPECT_NE(c.hard_iron.reason.find("sphere coverage"), std::string::npos) << c.hard_iron.reason;
  EXPECT_EQ(rec.mag.front().v, tumbling(60.0, rocking, offset, 0.3).mag.front().v);
}

}  // namespace
}  // namespace imurig::analysis
