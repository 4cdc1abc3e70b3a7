// Names every estimator and builds it with its Params: the one place that knows the list, so the
// pipeline, the CLI and the benchmarks run exactly the same set.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "estimators/estimator.hpp"
#include "estimators/types.hpp"

namespace imurig::est {

/// "dcf", "pcf", "eskf", "eskf-adaptive", "eskf-lever", "rcf", in the order results are printed.
std::span<const std::string_view> estimator_names();

/// True when `name` is one of estimator_names().
bool is_estimator_name(std::string_view name);

/// key=value overrides of Params fields (`rig estimate --param key=value`).
using ParamOverrides = std::vector<std::pair<std::string, std::string>>;

struct EstimatorSetup {
  Vec3 b0_world_uT = Vec3(5.0, 8.0, 18.5);  // reference field in the world frame the truth uses
  ParamOverrides overrides;                 // applied after b0; "name.key" applies to one filter
};

/// Builds and validates the named estimator. Throws std::invalid_argument naming the estimator,
/// the parameter or the value at fault.
std::unique_ptr<AttitudeEstimator> make_estimator(std::string_view name,
                                                  const EstimatorSetup& setup = {});

struct ParamDescription {
  std::string key;
  std::string value;  // the value in effect (defaults plus overrides)
  std::string doc;
};

/// Every parameter of the named estimator with the value `setup` gives it.
std::vector<ParamDescription> describe_params(std::string_view name,
                                              const EstimatorSetup& setup = {});

/// "key=value;key=value" of describe_params(), for logs and the results database.
std::string params_fingerprint(std::string_view name, const EstimatorSetup& setup = {});

}  // namespace imurig::est
