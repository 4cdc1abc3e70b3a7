// The z offset from a pair of turntable runs, the second with the sensor turned over: a one-axis
// rotation alone does not determine b_z, the pair does: b_z = (level up + level down)/2.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "estimators/mag_calibration.hpp"
#include "test_mag_calibration_support.hpp"

namespace imurig::est {
namespace {

struct Pair {
  std::vector<Vec3> up;
  std::vector<Vec3> down;
};

Pair simulated_pair(const Mat3& soft_iron, std::uint64_t seed, double revolutions = 10.0) {
  sim::SimConfig up = test::paper_config_with_iron(test::kHardIron, soft_iron, 0);
  sim::SimConfig down = up;
  down.world.q_table_sensor = test::chip_down_mounting();
  return {test::rotation_samples(up, 90.0, revolutions, seed),
          test::rotation_samples(down, 90.0, revolutions, seed + 1000)};
}

// A symmetric soft iron a few percent from identity, with z ↔ x-y coupling (the `realistic`
// profile's matrix).
Mat3 realistic_soft_iron() {
  Mat3 s;
  s << 1.03, 0.015, -0.01, 0.015, 0.97, 0.02, -0.01, 0.02, 1.01;
  return s;
}

TEST(MagCalibrationFlipped, PairRecoversTheZOffset) {
  const Pair pair = simulated_pair(Mat3::Identity(), 21);
  const ZOffsetEstimate z = z_offset_from_flipped_pair(pair.up, pair.down);
  ASSERT_TRUE(z.ok()) << z.message;
  // 1600 samples per run, σ_z = 0.3 µT: level σ ≈ 0.0075 µT, offset σ ≈ 0.0053 µT.
  EXPECT_LT(z.z_offset_sigma_uT, 0.01);
  EXPECT_NEAR(z.z_offset_uT, test::kHardIron.z(), 4.0 * z.z_offset_sigma_uT);
  EXPECT_NEAR(z.z_offset_uT, test::kHardIron.z(), 0.03);
  // Chip up sees −18.5 µT on z, chip down +18.5 µT.
  EXPECT_NEAR(z.level_primary_uT, 20.0 - 18.5, 0.05);
  EXPECT_NEAR(z.level_flipped_uT, 20.0 + 18.5, 0.05);
  EXPECT_NEAR(z.half_difference_uT, 18.5, 0.05);
  EXPECT_LT(z.centre_shift_uT.norm(), 0.05);  // no soft iron: same x-y centre both ways
  EXPECT_EQ(z.primary.cells_occupied, 12);
  ::testing::Test::RecordProperty("z_offset_error_uT",
                                  std::to_string(z.z_offset_uT - test::kHardIron.z()));
}

TEST(MagCalibrationFlipped, SoftIronCouplingCancelsInTheZOffsetAndShowsInTheCentreShift) {
  const Mat3 w = realistic_soft_iron();
  const Pair pair = simulated_pair(w, 22);
  const ZOffsetEstimate z = z_offset_from_flipped_pair(pair.up, pair.down);
  ASSERT_TRUE(z.ok()) << z.message;
  // m_z = W_zx B_x + W_zy B_y + W_zz B_z + b_z: the rotating terms are removed by the regression
  // on cos φ, sin φ, and ±W_zz·18.5 cancel in the mean of the two levels.
  EXPECT_NEAR(z.z_offset_uT, test::kHardIron.z(), 4.0 * z.z_offset_sigma_uT + 0.005);
  EXPECT_NEAR(z.half_difference_uT, w(2, 2) * 18.5, 0.05);
  // x-y centre = b_xy + W_xy,z·B_z,sensor with B_z,sensor = ∓18.5: the shift is 2·18.5·W_xy,z.
  const Eigen::Vector2d expected_shift = 2.0 * 18.5 * w.block<2, 1>(0, 2);
  EXPECT_LT((z.centre_shift_uT - expected_shift).norm(), 0.05)
      << z.centre_shift_uT.transpose() << " vs " << expected_shift.transpose();
}

TEST(MagCalibrationFlipped, TurntableCalibrationTakesZFromThePair) {
  const Pair pair = simulated_pair(Mat3::Identity(), 23);
  const MagCalibration cal = calibrate_mag_turntable(pair.up, pair.down, MagFitModel::kCircle);
  ASSERT_TRUE(cal.ok()) << cal.message;
  EXPECT_TRUE(cal.z_determined);
  ASSERT_TRUE(cal.z_pair.has_value());
  EXPECT_LT((cal.hard_iron_uT - test::kHardIron).norm(), 0.05);
  EXPECT_NEAR(cal.quality.hard_iron_sigma_uT.z(), cal.z_pair->z_offset_sigma_uT, 1e-15);
  // Without the flipped run z stays undetermined.
  const MagCalibration single = calibrate_mag_turntable(pair.up, {}, MagFitModel::kCircle);
  ASSERT_TRUE(single.ok());
  EXPECT_FALSE(single.z_determined);
  EXPECT_FALSE(single.z_pair.has_value());
  EXPECT_EQ(single.hard_iron_uT.z(), 0.0);
}

TEST(MagCalibrationFlipped, AccelerometerEvidenceRefusesAPairThatIsNotFlipped) {
  const Pair pair = simulated_pair(Mat3::Identity(), 24, 3.0);
  FlipEvidence same_side{Vec3(0, 0, 9.8), Vec3(0.1, 0, 9.79)};
  const ZOffsetEstimate z = z_offset_from_flipped_pair(pair.up, pair.up, same_side);
  EXPECT_EQ(z.status, MagCalStatus::kNotFlipped);
  EXPECT_NE(z.message.find("not flipped"), std::string::npos) << z.message;
  FlipEvidence tilted{Vec3(0, 0, 9.8), Vec3(9.8, 0, 0.2)};
  EXPECT_EQ(z_offset_from_flipped_pair(pair.up, pair.down, tilted).status,
            MagCalStatus::kNotFlipped);
  FlipEvidence flipped{Vec3(0, 0, 9.8), Vec3(0, 0, -9.8)};
  EXPECT_TRUE(z_offset_from_flipped_pair(pair.up, pair.down, flipped).ok());
  // The turntable calibration passes the refusal on, naming the pair.
  const MagCalibration cal =
      calibrate_mag_turntable(pair.up, pair.up, MagFitModel::kCircle, {}, same_side);
  EXPECT_EQ(cal.status, MagCalStatus::kNotFlipped);
  EXPECT_EQ(cal.message.rfind("flipped pair: ", 0), 0u) << cal.message;
}

TEST(MagCalibrationFlipped, ARefusedRunRefusesThePair) {
  const Pair pair = simulated_pair(Mat3::Identity(), 25, 3.0);
  const std::vector<Vec3> short_run(pair.down.begin(), pair.down.begin() + 5);
  const ZOffsetEstimate z = z_offset_from_flipped_pair(pair.up, short_run);
  EXPECT_EQ(z.status, MagCalStatus::kTooFewPoints);
  EXPECT_EQ(z.message.rfind("flipped run: ", 0), 0u) << z.message;
  std::vector<Vec3> nan_z = pair.down;
  nan_z[4].z() = std::nan("");
  EXPECT_EQ(z_offset_from_flipped_pair(pair.up, nan_z).status, MagCalStatus::kNonFinite);
}

}  // namespace
}  // namespace imurig::est
