// Named simulation profiles (`paper`, `realistic`), the paper's six scenarios, and the binding of
// every numeric simulation parameter to `--param key=value` overrides.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "estimators/param_binder.hpp"
#include "rig/sim/bno055_model.hpp"
#include "rig/sim/table_profile.hpp"
#include "rig/sim/turntable_world.hpp"

namespace imurig::sim {

/// Everything a simulated run needs besides the table's motion and the seed.
struct SimConfig {
  std::string profile_name = "paper";
  WorldConfig world;
  Bno055Config imu;
  double record_s = 600.0;                        // recording length on the module clock
  double rest_before_s = 100.0;                   // rest before motion in scenario runs
  double table_accel_rad_s2 = 180.0 * kDegToRad;  // scenario ramps (our assumption)
};

enum class SimProfile { kPaper, kRealistic };

/// `paper`: the paper's simulation (Tables 2–3 noise as read in docs, register rounding, ideal
/// 40 Hz magnetometer with 0.3 µT white noise, B0 = [5, 8, 18.5] µT, r = 0.10 m, chip up, ideal
/// clocks, 180 °/s², 10 min records with motion after 100 s).
/// `realistic`: adds the errors of a real board; every value and its source is listed in
/// sim_profiles.cpp.
SimConfig make_sim_config(SimProfile profile = SimProfile::kPaper);

/// "paper" / "realistic"; throws std::invalid_argument listing the known names.
SimProfile parse_sim_profile(std::string_view name);
std::string_view to_string(SimProfile profile);

/// One run of the paper's campaign (Table 4; the sixth exists only in its simulations).
struct Scenario {
  int id = 0;
  double rate_dps = 0.0;
  double revolutions = 0.0;
};

/// 1: 18 °/s × 13, 2: 36 × 25, 3: 90 × 65, 4: 180 × 120, 5: 270 × 180, 6: 360 × 220.
const std::array<Scenario, 6>& paper_scenarios();

/// The scenario's profile under the config's rest, record length and table acceleration.
ScriptedProfile scenario_profile(const Scenario& scenario, const SimConfig& config);

/// Binds the numeric fields of `config` (SI units) to `binder`, e.g. "mag.delay_s" for the
/// magnetometer's internal delay (`--param mag.delay_s=0.02`). `config` must outlive `binder`.
void bind_params(SimConfig& config, est::ParamBinder& binder);

}  // namespace imurig::sim
