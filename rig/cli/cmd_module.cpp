// `rig module --port URL …`: talks to the IMU module (a serial port at the bench, or `sim:` for an
// in-process simulated module on virtual time) through the module protocol.
//
// A `sim:` module lives as long as the command: give it --sim-dir so that separate invocations
// share its SD card (its recordings), e.g. `record` in one and `list`/`pull` in the next.
#include <fmt/format.h>

#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/common/log.hpp"
#include "rig/devices/module/download.hpp"
#include "rig/devices/module/module_client.hpp"
#include "rig/devices/module/module_port_policy.hpp"
#include "rig/io/json_output.hpp"
#include "rig/sim/module/sd_card_dir.hpp"
#include "rig/sim/module/simulated_module.hpp"
#include "rig/transport/connection_string.hpp"
#include "rig/transport/memory_pipe.hpp"
#include "rig/transport/port_discovery.hpp"
#include "rig/transport/serial_stream.hpp"

namespace imurig::cli {
namespace {

using namespace imurig::rig;
using namespace imurig::rig::module;

struct ModuleOptions {
  std::string port = "sim:";
  std::string sim_dir;
  bool allow_reset = false;
  std::string format = "table";
  int timeout_ms = 250;
  std::string name;
  double duration_s = 0.0;
  std::string out;
  double stream_seconds = 2.0;
};

// The open link: a serial port or a simulated module behind an in-process pipe.
struct ModuleSession {
  std::unique_ptr<EventLoop> loop;
  std::unique_ptr<MemoryPipe> pipe;
  std::unique_ptr<sim::SimulatedModule> simulated;
  std::unique_ptr<ByteStream> stream;
  std::unique_ptr<ModuleClient> client;
  bool simulated_link = false;
};

ModuleSession open_session(const ModuleOptions& options) {
  ModuleSession s;
  const auto target = parse_connection_string(options.port);
  if (const auto* sim_target = std::get_if<SimTarget>(&target)) {
    set_time_mode(TimeMode::kVirtual);
    s.loop = std::make_unique<EventLoop>();
    s.pipe = std::make_unique<MemoryPipe>(*s.loop, PipeConfig{});
    sim::SimulatedModuleConfig config;
    config.storage_dir = options.sim_dir.empty() ? sim::default_sd_card_dir("imurig-sim-module")
                                                 : std::filesystem::path(options.sim_dir);
    sim::claim_sd_card_dir(config.storage_dir,
                           options.sim_dir.empty() ? "the default sim: card" : "--sim-dir");
    if (auto seed = sim_target->option("seed")) config.seed = std::stoull(*seed);
    s.simulated = std::make_unique<sim::SimulatedModule>(*s.loop, s.pipe->device_end(), config);
    s.simulated->start();
    // Wait for the firmware's boot (BNO055 power-on reset, configuration, card scan) as a host
    // waits for a board that was just plugged in: before it, requests are answered `busy`.
    if (!s.loop->run_until([&] { return s.simulated->ready(); },
                           RigClock::now() + std::chrono::seconds(10))) {
      throw std::runtime_error(options.port + ": the simulated module did not finish booting");
    }
    s.stream = s.pipe->host_end();
    s.simulated_link = true;
  } else {
    set_time_mode(TimeMode::kScaledWall, 1.0);
    s.loop = std::make_unique<EventLoop>();
    const SerialSettings settings = serial_settings(target);
    if (!options.allow_reset) {
      if (auto refusal = module_port_refusal(settings.path, list_ports(), true)) {
        throw std::runtime_error(*refusal);
      }
    }
    s.stream = open_serial(*s.loop, settings);
  }
  ClientOptions client_options;
  client_options.answer_timeout = std::chrono::milliseconds(options.timeout_ms);
  s.client = std::make_unique<ModuleClient>(*s.loop, *s.stream, client_options);
  return s;
}

// By value: callers bind the result of a temporary Result (a reference would dangle).
template <class T>
T checked(Result<T> r) {
  if (!r) throw std::runtime_error(r.error().message);
  return std::move(r).value();
}

std::string hex_id(const fw::ModuleId& id) {
  std::string s;
  for (auto b : id) s += fmt::format("{:02x}", b);
  return s;
}

nlohmann::ordered_json to_json(const fw::RecordingInfo& r) {
  return {{"name", std::string(r.name.view())},
          {"size_bytes", r.size_bytes},
          {"imu_samples", r.imu_samples},
          {"mag_samples", r.mag_samples},
          {"crc32c", fmt::format("{:08x}", r.crc32c)},
          {"active", (r.flags & fw::kRecordingActive) != 0},
          {"interrupted", (r.flags & fw::kRecordingInterrupted) != 0}};
}

void print(const ModuleOptions& options, const nlohmann::ordered_json& j) {
  if (options.format != "table") {
    io::write_json_result(std::cout, j, io::parse_output_format(options.format));
    return;
  }
  for (const auto& [key, value] : j.items()) {
    std::cout << fmt::format("{:<22} {}\n", key,
                             value.is_string() ? value.get<std::string>() : value.dump());
  }
}

void run_identify(const ModuleOptions& options) {
  auto s = open_session(options);
  const auto& id = checked(s.client->identify());
  print(options, {{"port", s.client->port()},
                  {"protocol_version", id.protocol_version},
                  {"firmware", fmt::format("{}.{}.{}", id.firmware.major, id.firmware.minor,
                                           id.firmware.patch)},
                  {"module_id", hex_id(id.module_id)},
                  {"bno055_chip_id", fmt::format("0x{:02x}", id.sensor.chip_id)},
                  {"bno055_sw_revision", fmt::format("0x{:04x}", id.sensor.sw_revision)},
                  {"storage_capacity_bytes", id.storage_capacity_bytes},
                  {"storage_free_bytes", id.storage_free_bytes},
                  {"max_block_size", id.max_block_size},
                  {"session", fmt::format("0x{:08x}", id.session)}});
}

void run_status(const ModuleOptions& options) {
  auto s = open_session(options);
  const auto& st = checked(s.client->status());
  print(options, {{"state", st.state == fw::ModuleState::kRecording ? "recording" : "idle"},
                  {"recording", std::string(st.recording.view())},
                  {"elapsed_ms", st.elapsed_ms},
                  {"imu_samples", st.imu_samples},
                  {"mag_samples", st.mag_samples},
                  {"bytes_written", st.bytes_written},
                  {"dropped_samples", st.dropped_samples},  // storage lagged
                  {"missed_samples", st.missed_samples},    // the sampler came late
                  {"sensor_ok", (st.flags & fw::kStatusSensorOk) != 0},
                  {"storage_ok", (st.flags & fw::kStatusStorageOk) != 0},
                  {"sensor_errors", st.sensor_errors},
                  {"storage_errors", st.storage_errors}});
}

void run_config(const ModuleOptions& options) {
  auto s = open_session(options);
  const auto& c = checked(s.client->read_config());
  print(options, {{"opr_mode", c.opr_mode},
                  {"acc_range_code", static_cast<int>(c.acc_range)},
                  {"acc_bandwidth_code", static_cast<int>(c.acc_bandwidth)},
                  {"gyr_range_code", static_cast<int>(c.gyr_range)},
                  {"gyr_bandwidth_code", static_cast<int>(c.gyr_bandwidth)},
                  {"mag_output_rate_code", static_cast<int>(c.mag_rate)},
                  {"mag_mode_code", static_cast<int>(c.mag_mode)},
                  {"imu_period_us", c.imu_period_us},
                  {"mag_period_us", c.mag_period_us},
                  {"temp_period_us", c.temp_period_us}});
}

void run_record(const ModuleOptions& options) {
  auto s = open_session(options);
  const auto duration_ms = static_cast<std::uint32_t>(options.duration_s * 1000.0);
  const auto& started = checked(s.client->start_recording(options.name, duration_ms));
  std::cout << fmt::format("recording '{}' started (id {}, {})\n", started.name.view(),
                           started.recording_id,
                           duration_ms ? fmt::format("{} s", options.duration_s) : "until stopped");
  if (s.simulated_link && duration_ms > 0) {
    // The simulated module exists only in this process: let the recording run to its end.
    s.loop->run_for(std::chrono::milliseconds(duration_ms + 1000));
    const auto& st = checked(s.client->status());
    std::cout << fmt::format("finished: {} IMU samples, {} magnetometer samples, {} bytes\n",
                             st.imu_samples, st.mag_samples, st.bytes_written);
  }
}

void run_stop(const ModuleOptions& options) {
  auto s = open_session(options);
  const auto& stopped = checked(s.client->stop_recording());
  if (!stopped.was_recording) {
    std::cout << "no recording was running\n";
    return;
  }
  print(options, to_json(stopped.recording));
}

void run_list(const ModuleOptions& options) {
  auto s = open_session(options);
  const auto& all = checked(s.client->list_recordings());
  if (options.format != "table") {
    nlohmann::ordered_json j = nlohmann::ordered_json::array();
    for (const auto& r : all) j.push_back(to_json(r));
    io::write_json_result(std::cout, j, io::parse_output_format(options.format));
    return;
  }
  if (all.empty()) {
    std::cout << "no recordings\n";
    return;
  }
  std::cout << fmt::format("{:<32} {:>10} {:>9} {:>9} {:>8}  {}\n", "name", "bytes", "imu", "mag",
                           "crc32c", "flags");
  for (const auto& r : all) {
    std::string flags;
    if (r.flags & fw::kRecordingActive) flags += "active ";
    if (r.flags & fw::kRecordingInterrupted) flags += "interrupted";
    std::cout << fmt::format("{:<32} {:>10} {:>9} {:>9} {:08x}  {}\n", r.name.view(), r.size_bytes,
                             r.imu_samples, r.mag_samples, r.crc32c, flags);
  }
}

void run_pull(const ModuleOptions& options) {
  auto s = open_session(options);
  DownloadOptions download;
  const bool tty = ::isatty(2) != 0;
  download.progress = [tty](const DownloadProgress& p) {
    if (!tty) return;
    std::cerr << fmt::format("\r{:>10} / {} bytes  {:7.1f} kB/s  ETA {:5.1f} s", p.bytes_received,
                             p.total_bytes, p.rate_bytes_per_s / 1000.0, p.eta_s)
              << std::flush;
  };
  const auto& report = checked(download_recording(*s.client, options.name, options.out, download));
  if (tty) std::cerr << '\n';
  std::cout << fmt::format(
      "{}: {} bytes, CRC-32C {:08x} verified, {} requests, {:.2f} s{}\n", options.out, report.size,
      report.crc32c, report.requests, report.seconds,
      report.bytes_resumed ? fmt::format(" (resumed with {} bytes)", report.bytes_resumed) : "");
}

void run_delete(const ModuleOptions& options) {
  auto s = open_session(options);
  checked(s.client->delete_recording(options.name));
  std::cout << fmt::format("deleted '{}'\n", options.name);
}

void run_stream(const ModuleOptions& options) {
  auto s = open_session(options);
  std::size_t bytes = 0;
  const auto& frames = checked(s.client->stream(
      std::chrono::duration_cast<RigClock::duration>(
          std::chrono::duration<double>(options.stream_seconds)),
      10, [&](std::span<const std::uint8_t> records) { bytes += records.size(); }));
  std::cout << fmt::format("{} stream frames, {} record bytes in {} s: the sensor is {}\n", frames,
                           bytes, options.stream_seconds, frames > 0 ? "alive" : "silent");
  if (frames == 0) throw std::runtime_error(s.client->port() + ": no samples streamed");
}

void add_module_command(CLI::App& app) {
  auto options = std::make_shared<ModuleOptions>();
  auto* cmd = app.add_subcommand("module", "Talk to the IMU module (serial port or sim:)");
  cmd->require_subcommand(1);
  cmd->add_option("--port", options->port,
                  "serial:///dev/ttyACM0?baud=115200, usb:2341:003e, or sim: (default)");
  cmd->add_option("--sim-dir", options->sim_dir,
                  "sim: storage directory (the simulated SD card), shared between invocations");
  cmd->add_flag("--allow-reset", options->allow_reset,
                "open the Due's programming port although it resets the board");
  add_format_option(cmd, options->format);
  cmd->add_flag_callback(
         "--json",
         [options] {
           log::warn("--json is deprecated: use --format json");
           options->format = "json";
         },
         "Deprecated: --format json")
      ->group("");
  cmd->add_option("--timeout-ms", options->timeout_ms, "answer timeout per attempt")
      ->check(CLI::Range(10, 60000));

  cmd->add_subcommand("identify", "protocol/firmware version, module id, sensor ids, storage")
      ->callback([options] { run_identify(*options); });
  cmd->add_subcommand("status", "state, samples written, dropped samples, errors")
      ->callback([options] { run_status(*options); });
  cmd->add_subcommand("config", "the active sensor configuration")->callback([options] {
    run_config(*options);
  });
  auto* record = cmd->add_subcommand("record", "start a recording");
  record->add_option("name", options->name, "recording name")->required();
  record->add_option("--duration", options->duration_s, "seconds (0: until `stop`)")
      ->check(finite_in(0.0, 604800.0))
      ->check(CLI::Range(0.0, 86400.0 * 7));
  record->callback([options] { run_record(*options); });
  cmd->add_subcommand("stop", "stop the running recording")->callback([options] {
    run_stop(*options);
  });
  cmd->add_subcommand("list", "recordings on the module")->callback([options] {
    run_list(*options);
  });
  auto* pull = cmd->add_subcommand("pull", "download a recording, CRC-32C-verified");
  pull->add_option("name", options->name, "recording name")->required();
  pull->add_option("--out", options->out, "output file")->required();
  pull->callback([options] { run_pull(*options); });
  auto* del = cmd->add_subcommand("delete", "delete a recording");
  del->add_option("name", options->name, "recording name")->required();
  del->callback([options] { run_delete(*options); });
  auto* stream = cmd->add_subcommand("stream", "stream live samples: is the sensor alive?");
  stream->add_option("--seconds", options->stream_seconds, "how long")
      ->check(finite_in(0.1, 3600.0))
      ->check(CLI::Range(0.1, 3600.0));
  stream->callback([options] { run_stream(*options); });
}

const CommandRegistration kModuleRegistration{55, add_module_command};

}  // namespace
}  // namespace imurig::cli
