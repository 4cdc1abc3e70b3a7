// `rig ports`: every serial port on this machine with its transport, USB identity and what the rig
// knows it to be (docs/transport.md, "Port discovery"). No ports is a normal answer (exit 0).
#include <algorithm>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/common/log.hpp"
#include "rig/io/json_output.hpp"
#include "rig/transport/port_discovery.hpp"

namespace imurig::cli {
namespace {

struct PortsOptions {
  std::string format = "table";
  bool known_only = false;
  std::string vid_pid;
};

std::string or_dash(const std::string& text) {
  return text.empty() ? "-" : text;
}

void print_table(const std::vector<rig::PortListing>& listings) {
  struct Row {
    std::string path, transport, id, serial, product, known;
  };
  std::vector<Row> rows;
  rows.push_back({"PATH", "TRANSPORT", "VID:PID", "SERIAL", "PRODUCT", "KNOWN AS"});
  for (const rig::PortListing& l : listings) {
    const rig::PortInfo& p = l.port;
    std::string product = !p.product.empty() ? p.product : p.description;
    if (!p.manufacturer.empty() && product.find(p.manufacturer) == std::string::npos) {
      product = p.manufacturer + (product.empty() ? "" : " " + product);
    }
    std::string known = "-";
    if (l.known) {
      known = std::string(l.known->name) + " [" + std::string(rig::to_string(l.known->role)) + "]";
      if (l.known->assumed) known += " (assumed)";
    }
    rows.push_back({p.path, std::string(rig::to_string(p.transport)),
                    p.usb_id ? rig::to_string(*p.usb_id) : "-", or_dash(p.serial_number),
                    or_dash(product), known});
  }
  std::size_t w[5] = {0, 0, 0, 0, 0};
  for (const Row& r : rows) {
    w[0] = std::max(w[0], r.path.size());
    w[1] = std::max(w[1], r.transport.size());
    w[2] = std::max(w[2], r.id.size());
    w[3] = std::max(w[3], r.serial.size());
    w[4] = std::max(w[4], r.product.size());
  }
  const auto pad = [](const std::string& s, std::size_t width) {
    return s + std::string(width - s.size() + 2, ' ');
  };
  for (const Row& r : rows) {
    std::cout << pad(r.path, w[0]) << pad(r.transport, w[1]) << pad(r.id, w[2])
              << pad(r.serial, w[3]) << pad(r.product, w[4]) << r.known << '\n';
  }
  for (const rig::PortListing& l : listings) {
    if (!l.known) continue;
    std::cout << '\n' << l.port.path << ": " << l.known->note << '\n';
    if (!l.known->warning.empty()) std::cout << "  warning: " << l.known->warning << '\n';
    std::cout << "  connect: " << rig::suggested_connection(l) << '\n';
  }
}

void run_ports(const PortsOptions& o) {
  rig::PortFilter filter;
  filter.known_only = o.known_only;
  if (!o.vid_pid.empty()) {
    filter.vid_pid = rig::parse_vid_pid(o.vid_pid);
    if (!filter.vid_pid) {
      throw UsageError("--vid-pid '" + o.vid_pid +
                       "': expected VID:PID in hexadecimal, e.g. 2341:003e");
    }
  }
  const std::vector<rig::PortInfo> ports = rig::list_ports();
  const std::vector<rig::PortListing> listings = rig::select_ports(ports, filter);
  if (o.format != "table") {
    io::write_json_result(std::cout, nlohmann::ordered_json::parse(rig::to_json(listings).dump()),
                          io::parse_output_format(o.format));
    return;
  }
  if (ports.empty()) {
    std::cout << "no serial ports found (pseudo-terminals, such as those of `rig sim`, are not "
                 "listed: connect to them by path)\n";
    return;
  }
  if (listings.empty()) {
    std::cout << "no serial ports match the filter (" << ports.size()
              << " present; `rig ports` without filters lists them)\n";
    return;
  }
  print_table(listings);
}

void add_ports_command(CLI::App& app) {
  auto options = std::make_shared<PortsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "ports", "List serial ports: transport, USB VID:PID, serial number, known devices");
  add_format_option(cmd, options->format, "Output format (json: an array, empty: [])");
  cmd->add_flag_callback(
         "--json",
         [options] {
           log::warn("--json is deprecated: use --format json");
           options->format = "json";
         },
         "Deprecated: --format json")
      ->group("");
  cmd->add_flag("--known", options->known_only, "Only ports the rig recognises");
  cmd->add_option("--vid-pid", options->vid_pid, "Only ports with this USB ID, e.g. 2341:003e");
  cmd->callback([options] { run_ports(*options); });
}

const CommandRegistration kPortsRegistration{50, add_ports_command};

}  // namespace
}  // namespace imurig::cli
