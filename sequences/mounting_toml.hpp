// Reading a mounting orientation from TOML, shared by sequence files ([rig]
// mounting_orientation) and the rig configuration ([mounting] orientation).
#pragma once

#include <string_view>

#include "sequences/mounting.hpp"
#include "sequences/toml_reader.hpp"

namespace imurig::seq {

/// A named orientation ("chip-up", "chip-down") or a table { roll_deg, pitch_deg, yaw_deg }
/// (missing angles are 0). Throws ParseError at the value; `what` names it in messages.
MountingOrientation parse_mounting_orientation(const TomlReader& in, const toml::node& node,
                                               std::string_view what);

}  // namespace imurig::seq
