// The IMU module firmware on an emulated Cortex-M3: QEMU's mps2-an385 board running the image of
// firmware-protocol/qemu-mps2/ (docs/firmware.md, "The QEMU image"). QemuModule starts
// `qemu-system-arm -M mps2-an385 -nographic` with the board's UART0 (the module protocol) and
// UART1 (the motion feed) on pseudo-terminals and UART2 (the console) in a file, and reads the
// pty paths QEMU announces, so the host's real serial drivers reach the firmware exactly as they
// reach a board: `serial:///dev/pts/N`. QEMU runs on wall time.
//
// The process is QEMU's own child: the destructor ends it (SIGTERM, then SIGKILL after 2 s) and
// reaps it. Everything the image recorded lives in its RAM and is gone with it.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <sys/types.h>

namespace imurig::sim {

/// How to get QEMU where it is missing (the one sentence every error about it ends with).
inline constexpr const char* kQemuInstallHint =
    "install it with `apt-get install qemu-system-arm` (scripts/setup.sh does)";

struct QemuModuleConfig {
  std::filesystem::path image;     // the ELF; empty: default_qemu_image()
  std::filesystem::path work_dir;  // QEMU's log and the console file; empty: a fresh temporary
                                   // directory, removed with the module
  std::string qemu = "qemu-system-arm";             // program name or path
  std::chrono::milliseconds start_timeout{10'000};  // for the pty announcements and the boot
};

/// The image the build made (IMURIG_DEFAULT_QEMU_IMAGE), unless $IMURIG_QEMU_IMAGE names another.
/// Empty when neither is known.
std::filesystem::path default_qemu_image();

/// The full path of `program` on $PATH (or `program` itself if it holds a '/' and exists).
std::optional<std::filesystem::path> find_program(const std::string& program);

class QemuModule {
 public:
  /// Starts QEMU and waits until the firmware printed that it booted. Throws std::runtime_error
  /// naming what is missing (QEMU, with kQemuInstallHint; the image, with the build target) or
  /// what QEMU said when it did not start.
  explicit QemuModule(QemuModuleConfig config);
  ~QemuModule();
  QemuModule(const QemuModule&) = delete;
  QemuModule& operator=(const QemuModule&) = delete;

  /// UART0: the module protocol ("/dev/pts/N").
  const std::string& link_pty() const { return link_pty_; }
  /// UART1: the motion feed.
  const std::string& feed_pty() const { return feed_pty_; }
  /// Everything the firmware printed on its console so far.
  std::string console() const;
  /// The newest `stats` line's value of `key` (mps2 main.cpp), if the console has one.
  std::optional<std::uint64_t> console_stat(const std::string& key) const;
  const std::filesystem::path& console_path() const { return console_path_; }
  const std::filesystem::path& image() const { return config_.image; }
  pid_t pid() const { return pid_; }
  /// True while QEMU runs.
  bool running();

 private:
  /// Removes the log, the console file and the work directory when this module made them.
  void remove_own_files();
  void stop() noexcept;

  QemuModuleConfig config_;
  bool owns_work_dir_ = false;
  std::filesystem::path log_path_;
  std::filesystem::path console_path_;
  std::string link_pty_;
  std::string feed_pty_;
  pid_t pid_ = -1;
};

}  // namespace imurig::sim
