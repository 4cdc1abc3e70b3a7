// Unique ids of campaigns and runs (RFC 9562 UUID text form, 36 lowercase characters), so a run
// is named the same in every database, export and report, whatever its local row id.
//
// Decision: real campaigns get random version-4 UUIDs from the OS (std::random_device, i.e.
// getrandom(2)/urandom on Linux): unique across machines without coordination. A campaign that
// asks for deterministic ids (NewCampaign::id_seed, used by simulated campaigns so that the same
// seed twice gives identical databases) gets version-8 UUIDs (RFC 9562 §5.8, "custom")
// whose 122 free bits are the first bits of SHA-256 over a description of what is named, e.g.
// "imurig campaign seed=7 ordinal=1". The version nibble (4 or 8) tells the two kinds apart.
#pragma once

#include <string>
#include <string_view>

namespace imurig::db {

/// Version-4 UUID from the operating system's random source.
std::string random_uuid();

/// Version-8 UUID from SHA-256(name): the same name always gives the same id.
std::string name_based_uuid(std::string_view name);

/// True for 8-4-4-4-12 lowercase hex with the RFC 9562 variant bits.
bool is_uuid(std::string_view text);

}  // namespace imurig::db
