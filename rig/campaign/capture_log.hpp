// The host's log of a run (RunCapture without the recording bytes): read-backs, motion commands,
// time-sync exchanges, the fault. It is raw data like the recording, so the store keeps it beside
// the recording in the same transaction (db rig_logs): the truth can be reconstructed again later,
// and a run killed after its recording was stored resumes at the truth stage.
//
// Format "imurig-rig-log/1": CBOR (RFC 8949) of a JSON-shaped document; host times are integer
// nanoseconds on the rig clock, read-back times delta-encoded, so 50 Hz read-backs cost about
// 16 bytes each. Lossless: decode(encode(c)) reproduces every field the truth uses, bit for bit.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "rig/campaign/run_capture.hpp"

namespace imurig::campaign {

inline constexpr std::string_view kRigLogFormat = "imurig-rig-log/1";

std::vector<std::uint8_t> encode_rig_log(const RunCapture& capture);

/// The capture without recording bytes (RunCapture::recording empty, downloaded as logged).
/// Throws std::invalid_argument naming the field when the bytes are not a valid log.
RunCapture decode_rig_log(std::span<const std::uint8_t> bytes);

}  // namespace imurig::campaign
