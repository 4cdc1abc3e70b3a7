#include "estimators/registry.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <type_traits>

#include "estimators/eskf.hpp"
#include "estimators/eskf_adaptive.hpp"
#include "estimators/eskf_lever.hpp"
#include "estimators/mahony.hpp"
#include "estimators/param_binder.hpp"
#include "estimators/rcf.hpp"

namespace imurig::est {
namespace {

constexpr std::array<std::string_view, 6> kNames = {"dcf",           "pcf",        "eskf",
                                                    "eskf-adaptive", "eskf-lever", "rcf"};

// Applies the overrides that concern `name`: plain keys, or "name.key".
void apply_overrides(std::string_view name, const ParamOverrides& overrides, ParamBinder& binder) {
  for (const auto& [key, value] : overrides) {
    const std::size_t dot = key.find('.');
    std::string_view target = name;
    std::string_view field = key;
    if (dot != std::string::npos) {
      target = std::string_view(key).substr(0, dot);
      field = std::string_view(key).substr(dot + 1);
      if (!is_estimator_name(target)) {
        throw std::invalid_argument("parameter '" + key + "': no estimator named '" +
                                    std::string(target) + "'");
      }
    }
    if (target != name) continue;
    try {
      binder.set(field, value);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string(name) + ": " + e.what());
    }
  }
}

void set_reference_field(MahonyParams& p, const Vec3& b0) {
  p.b0_world_uT = b0;
}
void set_reference_field(EskfBaseParams& p, const Vec3& b0) {
  p.b0 = b0;
}
void set_reference_field(RcfParams& p, const Vec3& b0) {
  p.b0_world_uT = b0;
}

// Builds the Params of one estimator type (defaults, reference field, overrides) and hands them
// with their binder to `use`.
template <typename Params, typename Use>
auto with_params(std::string_view name, const EstimatorSetup& setup, Use& use) {
  Params params;
  set_reference_field(params, setup.b0_world_uT);
  ParamBinder binder;
  bind_params(params, binder);
  apply_overrides(name, setup.overrides, binder);
  return use(params, binder);
}

template <typename Use>
auto dispatch(std::string_view name, const EstimatorSetup& setup, Use use) {
  if (name == "dcf" || name == "pcf") return with_params<MahonyParams>(name, setup, use);
  if (name == "eskf") return with_params<EskfParams>(name, setup, use);
  if (name == "eskf-adaptive") return with_params<EskfAdaptiveParams>(name, setup, use);
  if (name == "eskf-lever") return with_params<EskfLeverParams>(name, setup, use);
  if (name == "rcf") return with_params<RcfParams>(name, setup, use);
  std::string known;
  for (std::string_view n : kNames) known += (known.empty() ? "" : ", ") + std::string(n);
  throw std::invalid_argument("unknown estimator '" + std::string(name) + "' (known: " + known +
                              ")");
}

}  // namespace

std::span<const std::string_view> estimator_names() {
  return kNames;
}

bool is_estimator_name(std::string_view name) {
  return std::find(kNames.begin(), kNames.end(), name) != kNames.end();
}

std::unique_ptr<AttitudeEstimator> make_estimator(std::string_view name,
                                                  const EstimatorSetup& setup) {
  return dispatch(
      name, setup, [&](auto& params, ParamBinder&) -> std::unique_ptr<AttitudeEstimator> {
        using P = std::decay_t<decltype(params)>;
        try {
          if constexpr (std::is_same_v<P, MahonyParams>) {
            return std::make_unique<MahonyFilter>(
                name == "dcf" ? MahonyVariant::kDirect : MahonyVariant::kPassive, params);
          } else if constexpr (std::is_same_v<P, EskfParams>) {
            return std::make_unique<Eskf>(params);
          } else if constexpr (std::is_same_v<P, EskfAdaptiveParams>) {
            return std::make_unique<EskfAdaptive>(params);
          } else if constexpr (std::is_same_v<P, EskfLeverParams>) {
            return std::make_unique<EskfLever>(params);
          } else {
            return std::make_unique<Rcf>(params);
          }
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument(std::string(name) + ": " + e.what());
        }
      });
}

std::vector<ParamDescription> describe_params(std::string_view name, const EstimatorSetup& setup) {
  return dispatch(name, setup, [](auto&, ParamBinder& binder) {
    std::vector<ParamDescription> out;
    for (const ParamBinder::Entry& e : binder.entries()) {
      out.push_back({e.key, binder.get(e.key), e.doc});
    }
    return out;
  });
}

std::string params_fingerprint(std::string_view name, const EstimatorSetup& setup) {
  std::string out;
  for (const ParamDescription& d : describe_params(name, setup)) {
    out += (out.empty() ? "" : ";") + d.key + "=" + d.value;
  }
  return out;
}

}  // namespace imurig::est
