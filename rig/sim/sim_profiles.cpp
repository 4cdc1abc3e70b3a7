#include "rig/sim/sim_profiles.hpp"

#include <stdexcept>

#include "estimators/sensor_noise.hpp"

namespace imurig::sim {
namespace {

SimConfig paper_config() {
  SimConfig c;
  c.profile_name = "paper";
  // World: r = 0.10 m (assumption), chip up, no tilt, no ripple, exact read-back, B0 from the
  // paper's simulation section.
  c.world = WorldConfig{};
  // Sensor: Tables 2–3 as read in docs (paper_noise()), no acc bias walk, no turn-on bias, no
  // bias instability, no scale or misalignment error, register rounding and saturation.
  c.imu.gyro = paper_gyro_errors();
  c.imu.acc = paper_acc_errors();
  c.imu.mag = MagnetometerConfig{};
  c.imu.mag.white_sigma_uT = paper_noise().mag_white_uT;  // 0.3 µT (our assumption)
  c.imu.mag.timing = MagTiming::kIdeal;                   // fresh sample at every 40 Hz read
  c.imu.mag.delay_s = 0.0;
  c.imu.module_clock = DeviceClock{};  // ideal
  return c;
}

SimConfig realistic_config() {
  SimConfig c = paper_config();
  c.profile_name = "realistic";

  // Magnetometer. Hard iron of the scale seen on a real board (the paper's Fig. 4 shows the
  // x-y circle off centre by roughly ten µT; BMM150 zero-B offset is ±40 µT typ). Soft iron: a
  // symmetric matrix a few percent from identity (our assumption). Chip output 25 Hz (Table 1,
  // MAG_Config) read by the firmware at 40 Hz; a 10 ms internal delay (our assumption: measurement
  // + on-chip compensation; override mag.delay_s).
  c.imu.mag.hard_iron_uT = Vec3(12.0, -7.0, 20.0);
  c.imu.mag.soft_iron << 1.03, 0.015, -0.01,  //
      0.015, 0.97, 0.02,                      //
      -0.01, 0.02, 1.01;
  c.imu.mag.timing = MagTiming::kChipClock;
  c.imu.mag.output_rate_hz = 25.0;
  c.imu.mag.delay_s = 0.010;
  // The chip's sample clock is the BNO055's internal oscillator: 1000 ppm is our assumption for
  // an RC-trimmed oscillator; the phase (first sample 12.3 ms after module tick 0) is arbitrary,
  // chosen so the 25 Hz samples do not line up with the 40 Hz reads.
  c.imu.mag.chip_clock = DeviceClock{1000.0, 0.0123};

  // Gyro and accelerometer per-run errors, drawn from the seed. The BNO055 datasheet's ±
  // tolerances (Table 0-2: gyro sensitivity ±1 %, cross-axis ±1 %, zero-rate offset ±1 °/s;
  // accelerometer sensitivity ±1 %, cross-axis ±1 %, zero-g offset ±80 mg) are read as ±3σ bounds
  // of the production spread: σ = tolerance / 3. (Taking them as 1σ gave 80 mg ≈ 4.6° of
  // accelerometer tilt per axis, more than any bench module shows.)
  c.imu.gyro.scale_factor_sigma = Vec3::Constant(0.01 / 3.0);
  c.imu.gyro.misalignment_sigma = 0.01 / 3.0;
  c.imu.gyro.turn_on_bias_sigma = Vec3::Constant(1.0 / 3.0 * kDegToRad);
  c.imu.acc.scale_factor_sigma = Vec3::Constant(0.01 / 3.0);
  c.imu.acc.misalignment_sigma = 0.01 / 3.0;
  c.imu.acc.turn_on_bias_sigma = Vec3::Constant(0.080 / 3.0 * kStandardGravity);

  // Module clock: the Due's 12 MHz crystal, ±30 ppm a common crystal tolerance (assumption).
  c.imu.module_clock = DeviceClock{30.0, 0.0};

  // Table: axis tilted 0.2° (a levelled lab table; assumption) towards azimuth 30°; periodic
  // gear error 0.05° once per revolution (assumption, order of a rotary stage's accuracy spec);
  // read-back quantised to the Zaber X-RSW60A microstep, 0.000234375° (Zaber product data),
  // from a motor-side count that does not see the gear error.
  c.world.q_world_table = axis_tilt(0.2 * kDegToRad, 30.0 * kDegToRad);
  c.world.ripple_amplitude_rad = 0.05 * kDegToRad;
  c.world.ripple_cycles_per_rev = 1.0;
  c.world.encoder_quantum_rad = 0.000234375 * kDegToRad;
  c.world.read_back_sees_ripple = false;
  return c;
}

void bind_triad(TriadErrorConfig& t, const std::string& p, const std::string& unit,
                est::ParamBinder& b) {
  b.bind(p + ".white_density", t.white_density, "white noise density N, " + unit + "/√Hz");
  b.bind(p + ".bias_walk_density", t.bias_walk_density, "bias random walk K, " + unit + "/s/√Hz");
  b.bind(p + ".bias_instability_sigma", t.bias_instability_sigma,
         "Gauss–Markov bias instability σ, " + unit);
  b.bind(p + ".bias_instability_tau_s", t.bias_instability_tau_s,
         "Gauss–Markov correlation time, s");
  b.bind(p + ".turn_on_bias", t.turn_on_bias, "fixed turn-on bias, " + unit);
  b.bind(p + ".turn_on_bias_sigma", t.turn_on_bias_sigma, "drawn turn-on bias σ, " + unit);
  b.bind(p + ".scale_factor_sigma", t.scale_factor_sigma, "drawn scale-factor error σ, fraction");
  b.bind(p + ".misalignment_sigma", t.misalignment_sigma, "drawn misalignment σ, rad");
  b.bind(p + ".range", t.range, "saturation range, ±" + unit);
}

}  // namespace

SimConfig make_sim_config(SimProfile profile) {
  switch (profile) {
    case SimProfile::kPaper:
      return paper_config();
    case SimProfile::kRealistic:
      return realistic_config();
  }
  throw std::invalid_argument("make_sim_config: unknown profile");
}

SimProfile parse_sim_profile(std::string_view name) {
  if (name == "paper") return SimProfile::kPaper;
  if (name == "realistic") return SimProfile::kRealistic;
  throw std::invalid_argument("unknown simulation profile '" + std::string(name) +
                              "' (known: paper, realistic)");
}

std::string_view to_string(SimProfile profile) {
  switch (profile) {
    case SimProfile::kPaper:
      return "paper";
    case SimProfile::kRealistic:
      return "realistic";
  }
  return "?";
}

const std::array<Scenario, 6>& paper_scenarios() {
  // Table 4 (runs 1–5, simulations and experiments) and Table 5's sixth simulation.
  static const std::array<Scenario, 6> kScenarios{{{1, 18.0, 13.0},
                                                   {2, 36.0, 25.0},
                                                   {3, 90.0, 65.0},
                                                   {4, 180.0, 120.0},
                                                   {5, 270.0, 180.0},
                                                   {6, 360.0, 220.0}}};
  return kScenarios;
}

ScriptedProfile scenario_profile(const Scenario& scenario, const SimConfig& config) {
  return paper_scenario_profile(scenario.rate_dps, scenario.revolutions, config.rest_before_s,
                                config.record_s, config.table_accel_rad_s2 * kRadToDeg);
}

void bind_params(SimConfig& c, est::ParamBinder& b) {
  b.bind("record_s", c.record_s, "recording length on the module clock, s");
  b.bind("rest_before_s", c.rest_before_s, "rest before motion in scenario runs, s");
  b.bind("table.accel_rad_s2", c.table_accel_rad_s2, "table acceleration limit, rad/s²");
  b.bind("world.radius_m", c.world.radius_m, "sensor distance from the table axis, m");
  b.bind("world.b0_uT", c.world.b0_world_uT, "Earth field in NED, µT");
  b.bind("world.ripple_amplitude_rad", c.world.ripple_amplitude_rad,
         "periodic table angle error amplitude A, rad");
  b.bind("world.ripple_cycles_per_rev", c.world.ripple_cycles_per_rev,
         "periodic table angle error cycles per revolution k");
  b.bind("world.encoder_quantum_rad", c.world.encoder_quantum_rad,
         "table read-back step, rad (0: exact)");
  bind_triad(c.imu.gyro, "gyro", "rad/s", b);
  bind_triad(c.imu.acc, "acc", "m/s²", b);
  b.bind("mag.white_sigma_uT", c.imu.mag.white_sigma_uT, "magnetometer white noise σ, µT");
  b.bind("mag.hard_iron_uT", c.imu.mag.hard_iron_uT, "magnetometer hard-iron offset, µT");
  b.bind("mag.range_uT", c.imu.mag.range_uT, "magnetometer saturation range, ±µT");
  b.bind("mag.output_rate_hz", c.imu.mag.output_rate_hz, "magnetometer chip output rate, Hz");
  b.bind("mag.delay_s", c.imu.mag.delay_s, "magnetometer internal delay, s");
  b.bind("mag.chip_clock.ppm", c.imu.mag.chip_clock.ppm, "magnetometer chip clock error, ppm");
  b.bind("mag.chip_clock.offset_s", c.imu.mag.chip_clock.offset_s,
         "world time of the magnetometer chip's first sample, s");
  b.bind("module_clock.ppm", c.imu.module_clock.ppm, "module clock error, ppm");
  b.bind("module_clock.offset_s", c.imu.module_clock.offset_s, "world time of module tick 0, s");
}

}  // namespace imurig::sim
