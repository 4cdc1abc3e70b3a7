#include "sequences/mounting_toml.hpp"

#include <array>

#include <fmt/format.h>

#include "sequences/suggest.hpp"

namespace imurig::seq {

MountingOrientation parse_mounting_orientation(const TomlReader& in, const toml::node& node,
                                               std::string_view what) {
  using namespace std::string_view_literals;
  static constexpr std::array kKeys{"roll_deg"sv, "pitch_deg"sv, "yaw_deg"sv};
  if (const auto* s = node.as_string()) {
    if (const auto named = named_orientation(s->get())) return *named;
    in.fail(node, fmt::format("unknown mounting orientation '{}' for {}{}", s->get(), what,
                              suggestion_suffix(s->get(), orientation_names())));
  }
  if (const auto* t = node.as_table()) {
    in.check_keys(*t, kKeys, what);
    MountingOrientation o{0.0, 0.0, 0.0};
    if (const toml::node* v = t->get("roll_deg")) o.roll_deg = in.number(*v, "'roll_deg'");
    if (const toml::node* v = t->get("pitch_deg")) o.pitch_deg = in.number(*v, "'pitch_deg'");
    if (const toml::node* v = t->get("yaw_deg")) o.yaw_deg = in.number(*v, "'yaw_deg'");
    return o;
  }
  in.fail(node, fmt::format("{} must be \"chip-up\", \"chip-down\" or a table {{ roll_deg, "
                            "pitch_deg, yaw_deg }}, not {}",
                            what, TomlReader::type_name(node)));
}

}  // namespace imurig::seq
