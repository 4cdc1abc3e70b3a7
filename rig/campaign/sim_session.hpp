// A campaign on the simulated rig (`rig run --sim`, the CI campaign tests): one event loop, the
// simulated stage and module with the real drivers (rig/sim/sim_rig.hpp), fault injection, and
// the engine configuration that goes with a simulation (the world's field is the known reference,
// the seed makes ids and recordings reproducible).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rig/campaign/campaign_engine.hpp"
#include "rig/campaign/sim_faults.hpp"
#include "rig/sim/sim_rig.hpp"

namespace imurig::campaign {

struct SimSessionConfig {
  std::uint64_t seed = 1;
  sim::SimProfile profile = sim::SimProfile::kPaper;
  double module_clock_ppm = 0.0;
  bool host_jitter = false;  // 1 ms + up to 3 ms on the stage line, 0.5 + 2 ms on the module's
  std::vector<SimFault> faults;
  double time_scale = 0.0;  // 0: virtual time; > 0: virtual time paced at N × real time
  /// The simulated SD card (rig/sim/module/sd_card_dir.hpp: new, empty, marked, or only card
  /// files); its card files are removed first, nothing else in it is touched.
  std::filesystem::path storage_dir;
  std::string storage_option = "--sd-dir";  // names storage_dir in errors
};

/// The scaled-wall-time range a simulated campaign accepts (besides 0, virtual time): slower
/// than a tenth of real time a campaign takes days, faster than 1000 the host cannot keep up.
inline constexpr double kMinTimeScale = 0.1;
inline constexpr double kMaxTimeScale = 1000.0;

/// Throws std::invalid_argument naming `what` and the accepted range unless `time_scale` is 0 or
/// finite in [kMinTimeScale, kMaxTimeScale].
void check_sim_time_scale(double time_scale, std::string_view what);

class SimSession {
 public:
  explicit SimSession(SimSessionConfig config);
  ~SimSession();

  rig::EventLoop& loop() { return *loop_; }
  sim::SimRig& rig() { return *rig_; }
  SimFaultInjector& faults() { return *faults_; }
  /// What the engine needs for this rig; the caller adds the analysis options.
  EngineConfig engine_config() const;
  /// An engine on this rig, the fault injector subscribed.
  std::unique_ptr<CampaignEngine> make_engine(db::Store& store, EngineConfig config);

 private:
  SimSessionConfig config_;
  std::unique_ptr<rig::EventLoop> loop_;
  std::unique_ptr<sim::SimRig> rig_;
  std::unique_ptr<SimFaultInjector> faults_;
};

}  // namespace imurig::campaign
