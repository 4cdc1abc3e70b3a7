// Connection strings: every form, the canonical text round trip, strict errors that name the key
// and the string, and usb: resolution against synthetic port lists.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <variant>

#include "rig/transport/connection_string.hpp"

namespace imurig::rig {
namespace {

// The message of the std::invalid_argument that parsing `text` throws ("" if none).
std::string parse_error(const std::string& text) {
  try {
    parse_connection_string(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ConnectionString, SerialUrlWithEverySetting) {
  const auto target = parse_connection_string(
      "serial:///dev/ttyACM0?baud=230400&data=7&parity=even&stop=2&flow=hardware&dtr=0");
  const auto* serial = std::get_if<SerialTarget>(&target);
  ASSERT_NE(serial, nullptr);
  const SerialSettings& s = serial->settings;
  EXPECT_EQ(s.path, "/dev/ttyACM0");
  EXPECT_EQ(s.baud, 230400u);
  EXPECT_EQ(s.data_bits, 7u);
  EXPECT_EQ(s.parity, Parity::kEven);
  EXPECT_EQ(s.stop_bits, StopBits::kTwo);
  EXPECT_EQ(s.flow, FlowControl::kHardware);
  EXPECT_FALSE(s.dtr);
}

TEST(ConnectionString, DefaultsAreTheZaberLineWithDtr) {
  const auto target = parse_connection_string("serial:///dev/ttyUSB1");
  const SerialSettings& s = std::get<SerialTarget>(target).settings;
  EXPECT_EQ(s.path, "/dev/ttyUSB1");
  EXPECT_EQ(s.baud, 115200u);
  EXPECT_EQ(s.data_bits, 8u);
  EXPECT_EQ(s.parity, Parity::kNone);
  EXPECT_EQ(s.stop_bits, StopBits::kOne);
  EXPECT_EQ(s.flow, FlowControl::kNone);
  EXPECT_TRUE(s.dtr);
}

TEST(ConnectionString, PlainPathAndSingleSlashFormAreShorthand) {
  const auto expected = parse_connection_string("serial:///dev/ttyUSB0?baud=9600");
  EXPECT_EQ(parse_connection_string("/dev/ttyUSB0?baud=9600"), expected);
  EXPECT_EQ(parse_connection_string("serial:/dev/ttyUSB0?baud=9600"), expected);
  EXPECT_EQ(std::get<SerialTarget>(parse_connection_string("/dev/ttyUSB0")).settings.baud, 115200u);
}

TEST(ConnectionString, AliasesForFlowParityAndDtr) {
  const auto s =
      std::get<SerialTarget>(parse_connection_string("/dev/x?flow=xonxoff&parity=o&dtr=off"))
          .settings;
  EXPECT_EQ(s.flow, FlowControl::kSoftware);
  EXPECT_EQ(s.parity, Parity::kOdd);
  EXPECT_FALSE(s.dtr);
  EXPECT_EQ(std::get<SerialTarget>(parse_connection_string("/dev/x?flow=rtscts")).settings.flow,
            FlowControl::kHardware);
}

TEST(ConnectionString, PercentEscapesInPathsRoundTrip) {
  SerialSettings s;
  s.path = "/dev/serial/by-id/usb-Arduino LLC_Due?x&y=1";
  s.parity = Parity::kOdd;
  const std::string text = to_connection_string(s);
  EXPECT_EQ(text,
            "serial:///dev/serial/by-id/usb-Arduino%20LLC_Due%3Fx%26y%3D1?baud=115200&parity=odd");
  EXPECT_EQ(std::get<SerialTarget>(parse_connection_string(text)).settings, s);
}

TEST(ConnectionString, CanonicalTextRoundTripsForEveryKind) {
  for (const std::string text :
       {"serial:///dev/ttyACM0?baud=115200",
        "serial:///dev/ttyACM0?baud=57600&data=7&parity=even&stop=2&flow=software&dtr=0",
        "usb:2341:003e?baud=115200", "usb:0403:6001?serial=A12B&baud=115200&dtr=0",
        "sim:", "sim:module", "sim:zaber?seed=7&stall_at=12.5"}) {
    EXPECT_EQ(to_connection_string(parse_connection_string(text)), text);
  }
}

TEST(ConnectionString, UsbTargetWithSerialAndLineSettings) {
  const auto target =
      parse_connection_string("usb:2341:003E?serial=75330303035351B0E1F1&baud=9600");
  const auto* usb = std::get_if<UsbTarget>(&target);
  ASSERT_NE(usb, nullptr);
  EXPECT_EQ(usb->id, (VidPid{0x2341, 0x003e}));
  EXPECT_EQ(usb->serial_number, "75330303035351B0E1F1");
  EXPECT_EQ(usb->settings.baud, 9600u);
  EXPECT_TRUE(usb->settings.path.empty());
}

TEST(ConnectionString, SimTargetsPassTheirOptionsThrough) {
  const auto plain = std::get<SimTarget>(parse_connection_string("sim:"));
  EXPECT_EQ(plain.name, "");
  EXPECT_TRUE(plain.options.empty());
  const auto sim = std::get<SimTarget>(parse_connection_string("sim:module?corrupt=1e-3&seed=4"));
  EXPECT_EQ(sim.name, "module");
  ASSERT_EQ(sim.options.size(), 2u);
  EXPECT_EQ(sim.option("corrupt"), "1e-3");
  EXPECT_EQ(sim.option("seed"), "4");
  EXPECT_EQ(sim.option("baud"), std::nullopt);
}

TEST(ConnectionString, RefusesTwelveHundredBaudExplainingTheDueErase) {
  const std::string message = parse_error("serial:///dev/ttyACM0?baud=1200");
  EXPECT_NE(message.find("'baud'"), std::string::npos) << message;
  EXPECT_NE(message.find("serial:///dev/ttyACM0?baud=1200"), std::string::npos) << message;
  EXPECT_NE(message.find("erases"), std::string::npos) << message;
  EXPECT_NE(message.find("Arduino Due"), std::string::npos) << message;
  EXPECT_NE(parse_error("usb:2341:003d?baud=1200").find("erases"), std::string::npos);
}

TEST(ConnectionString, ErrorsNameTheKeyAndTheString) {
  struct Case {
    const char* text;
    const char* must_contain;
  };
  for (const Case& c : {
           Case{"serial:///dev/ttyACM0?speed=115200", "unknown key 'speed'"},
           Case{"serial:///dev/ttyACM0?baud=fast", "'fast' for key 'baud'"},
           Case{"serial:///dev/ttyACM0?baud=115201", "'115201' for key 'baud'"},
           Case{"serial:///dev/ttyACM0?baud=0", "'0' for key 'baud'"},
           Case{"serial:///dev/ttyACM0?data=9", "'9' for key 'data'"},
           Case{"serial:///dev/ttyACM0?parity=mark", "'mark' for key 'parity'"},
           Case{"serial:///dev/ttyACM0?stop=1.5", "'1.5' for key 'stop'"},
           Case{"serial:///dev/ttyACM0?flow=auto", "'auto' for key 'flow'"},
           Case{"serial:///dev/ttyACM0?dtr=yes", "'yes' for key 'dtr'"},
           Case{"serial:///dev/ttyACM0?baud=9600&baud=19200", "key 'baud' given twice"},
           Case{"serial:///dev/ttyACM0?baud", "'baud' is not key=value"},
           Case{"serial:///dev/ttyACM0?baud=9600&", "is not key=value"},
           Case{"serial://dev/ttyACM0", "absolute device path"},
           Case{"serial://", "absolute device path"},
           Case{"serial:///dev/tty%4", "percent escape"},
           Case{"usb:2341", "usb:VID:PID"},
           Case{"usb:2341:xyz", "usb:VID:PID"},
           Case{"usb:12345:0001", "usb:VID:PID"},
           Case{"usb:2341:003e?serial=", "for key 'serial'"},
           Case{"usb:2341:003e?port=3", "unknown key 'port'"},
           Case{"tcp://localhost:4000", "unknown kind"},
           Case{"", "unknown kind"},
           Case{"ttyACM0", "unknown kind"},
       }) {
    const std::string message = parse_error(c.text);
    EXPECT_NE(message.find(c.must_contain), std::string::npos)
        << c.text << " -> '" << message << "'";
    EXPECT_NE(message.find(std::string("'") + c.text + "'"), std::string::npos) << message;
  }
}

std::vector<PortInfo> two_dues_and_a_bridge() {
  PortInfo due_a{"/dev/ttyACM0",
                 PortTransport::kUsb,
                 VidPid{0x2341, 0x003e},
                 "A1",
                 "Arduino LLC",
                 "Arduino Due",
                 "Arduino Due",
                 1,
                 4,
                 ""};
  PortInfo due_b = due_a;
  due_b.path = "/dev/ttyACM1";
  due_b.serial_number = "B2";
  PortInfo ftdi{"/dev/ttyUSB0",
                PortTransport::kUsb,
                VidPid{0x0403, 0x6001},
                "FT1",
                "FTDI",
                "FT232R USB UART",
                "FT232R USB UART",
                1,
                5,
                ""};
  return {due_a, due_b, ftdi};
}

TEST(ConnectionString, UsbResolvesToTheOnePortWithThatId) {
  const auto ports = two_dues_and_a_bridge();
  const auto target = std::get<UsbTarget>(parse_connection_string("usb:0403:6001?baud=9600"));
  const SerialSettings s = resolve_usb(target, ports);
  EXPECT_EQ(s.path, "/dev/ttyUSB0");
  EXPECT_EQ(s.baud, 9600u);
  const auto by_serial = std::get<UsbTarget>(parse_connection_string("usb:2341:003e?serial=B2"));
  EXPECT_EQ(resolve_usb(by_serial, ports).path, "/dev/ttyACM1");
}

TEST(ConnectionString, UsbResolutionErrorsListWhatIsThere) {
  const auto ports = two_dues_and_a_bridge();
  const auto resolve_error = [&](const std::string& text, const std::vector<PortInfo>& list) {
    try {
      resolve_usb(std::get<UsbTarget>(parse_connection_string(text)), list);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string ambiguous = resolve_error("usb:2341:003e", ports);
  EXPECT_NE(ambiguous.find("several ports match"), std::string::npos) << ambiguous;
  EXPECT_NE(ambiguous.find("/dev/ttyACM0 (serial A1)"), std::string::npos) << ambiguous;
  EXPECT_NE(ambiguous.find("?serial="), std::string::npos) << ambiguous;
  const std::string missing = resolve_error("usb:2341:003d", ports);
  EXPECT_NE(missing.find("no serial port with USB ID 2341:003d"), std::string::npos) << missing;
  EXPECT_NE(missing.find("/dev/ttyUSB0 (0403:6001, serial FT1)"), std::string::npos) << missing;
  EXPECT_NE(resolve_error("usb:2341:003e?serial=ZZ", ports).find("serial number ZZ"),
            std::string::npos);
  EXPECT_NE(resolve_error("usb:2341:003e", {}).find("no serial ports present"), std::string::npos);
}

TEST(ConnectionString, SerialSettingsOfASimTargetIsAnError) {
  EXPECT_THROW(serial_settings(parse_connection_string("sim:module")), std::invalid_argument);
  EXPECT_EQ(serial_settings(parse_connection_string("/dev/ttyS0?baud=9600")).path, "/dev/ttyS0");
}

TEST(SerialSettings, ValidateRefusesTwelveHundredAndOddRates) {
  SerialSettings s;
  s.path = "/dev/ttyACM0";
  EXPECT_NO_THROW(validate(s));
  s.baud = kDueEraseBaud;
  try {
    validate(s);
    ADD_FAILURE() << "1200 baud accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/ttyACM0"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("erases"), std::string::npos);
  }
  s.baud = 12345;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s.baud = 9600;
  s.data_bits = 4;
  EXPECT_THROW(validate(s), std::invalid_argument);
  s.data_bits = 8;
  s.path.clear();
  EXPECT_THROW(validate(s), std::invalid_argument);
  for (const unsigned rate : supported_baud_rates()) EXPECT_NE(rate, kDueEraseBaud);
}

}  // namespace
}  // namespace imurig::rig
