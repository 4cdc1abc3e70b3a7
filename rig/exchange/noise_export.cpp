#include "rig/exchange/noise_export.hpp"

#include <optional>
#include <stdexcept>
#include <string>

#include "rig/analysis/stored_run.hpp"
#include "rig/io/noise_model_io.hpp"

namespace imurig::exchange {

est::NoiseModel stored_noise_model(db::Store& store, const db::RunRecord& run) {
  const std::string who = analysis::describe_run(run);
  std::optional<db::NoiseModelRecord> gyr;
  std::optional<db::NoiseModelRecord> acc;
  for (const db::NoiseModelRecord& m : store.load_noise_models(run.id)) {  // oldest first
    if (m.sensor == "gyr" && (!gyr || m.id > gyr->id)) gyr = m;
    if (m.sensor == "acc" && (!acc || m.id > acc->id)) acc = m;
  }
  if (!gyr && !acc) {
    throw std::runtime_error(who + " has no noise model (analyse a static run first: rig analyze)");
  }
  if (!gyr || !acc) {
    throw std::runtime_error(who + " has a noise model of the " + (gyr ? "gyro" : "accelerometer") +
                             " only; the export needs both");
  }
  nlohmann::json merged = gyr->model;
  merged.erase("tau0_s");
  merged.erase("samples");
  if (!acc->model.contains("acc")) {
    throw std::runtime_error(who + ": stored accelerometer noise model " + std::to_string(acc->id) +
                             " has no 'acc' terms");
  }
  merged["acc"] = acc->model.at("acc");
  try {
    return io::parse_noise_json(merged.dump(), who + " noise models " + std::to_string(gyr->id) +
                                                   "+" + std::to_string(acc->id));
  } catch (const std::exception& e) {
    throw std::runtime_error(e.what());
  }
}

}  // namespace imurig::exchange
