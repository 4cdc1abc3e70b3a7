#include "rig/sim/qemu/qemu_module.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fmt/format.h>

namespace imurig::sim {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// QEMU announces each pty on stderr: "char device redirected to /dev/pts/3 (label serial0)".
std::optional<std::string> announced_pty(const std::string& log, int uart) {
  const std::regex re(fmt::format(R"(redirected to (/dev/pts/[0-9]+) \(label serial{}\))", uart));
  std::smatch m;
  if (std::regex_search(log, m, re)) return m[1].str();
  return std::nullopt;
}

}  // namespace

std::filesystem::path default_qemu_image() {
  if (const char* env = std::getenv("IMURIG_QEMU_IMAGE"); env != nullptr && *env != '\0') {
    return env;
  }
#ifdef IMURIG_DEFAULT_QEMU_IMAGE
  return IMURIG_DEFAULT_QEMU_IMAGE;
#else
  return {};
#endif
}

std::optional<std::filesystem::path> find_program(const std::string& program) {
  if (program.find('/') != std::string::npos) {
    if (::access(program.c_str(), X_OK) == 0) return std::filesystem::path(program);
    return std::nullopt;
  }
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::filesystem::path candidate = std::filesystem::path(dir) / program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

QemuModule::QemuModule(QemuModuleConfig config) : config_(std::move(config)) {
  if (config_.work_dir.empty()) {
    std::string dir = (std::filesystem::temp_directory_path() / "imurig-qemu-XXXXXX").string();
    if (::mkdtemp(dir.data()) == nullptr) {
      throw std::runtime_error(dir + ": cannot create a directory for QEMU's log and console");
    }
    config_.work_dir = dir;
    owns_work_dir_ = true;
  }
  const auto qemu = find_program(config_.qemu);
  if (!qemu) {
    throw std::runtime_error(
        fmt::format("{} not found: the QEMU module needs it; {}", config_.qemu, kQemuInstallHint));
  }
  if (config_.image.empty()) config_.image = default_qemu_image();
  if (config_.image.empty() || !std::filesystem::is_regular_file(config_.image)) {
    throw std::runtime_error(fmt::format(
        "the QEMU firmware image '{}' does not exist: build it with `cmake --build build/dev "
        "--target qemu_mps2_image` (needs gcc-arm-none-eabi), or name it with $IMURIG_QEMU_IMAGE",
        config_.image.string()));
  }
  std::filesystem::create_directories(config_.work_dir);
  log_path_ = config_.work_dir / "qemu.log";
  console_path_ = config_.work_dir / "console.log";
  std::filesystem::remove(console_path_);

  const std::vector<std::string> args = {qemu->string(), "-M",
                                         "mps2-an385",   "-nographic",
                                         "-monitor",     "none",
                                         "-kernel",      config_.image.string(),
                                         "-serial",      "pty",
                                         "-serial",      "pty",
                                         "-serial",      "file:" + console_path_.string()};
  const int log_fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) {
    throw std::runtime_error(fmt::format("{}: cannot create QEMU's log", log_path_.string()));
  }
  pid_ = ::fork();
  if (pid_ < 0) {
    ::close(log_fd);
    throw std::runtime_error("fork failed: cannot start " + qemu->string());
  }
  if (pid_ == 0) {
    // QEMU ends with its parent, even one that crashed or was killed: no orphan keeps the ptys.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (null_fd >= 0) ::dup2(null_fd, STDIN_FILENO);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(log_fd);

  const auto deadline = std::chrono::steady_clock::now() + config_.start_timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string log = slurp(log_path_);
    if (link_pty_.empty()) link_pty_ = announced_pty(log, 0).value_or("");
    if (feed_pty_.empty()) feed_pty_ = announced_pty(log, 1).value_or("");
    if (!running()) {
      throw std::runtime_error(fmt::format("{} exited while starting: {}", qemu->string(), log));
    }
    if (!link_pty_.empty() && !feed_pty_.empty() &&
        console().find("module ready") != std::string::npos) {
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const std::string log = slurp(log_path_);
  stop();
  remove_own_files();
  throw std::runtime_error(fmt::format(
      "{} did not start the module within {} ms (ptys '{}', '{}'; console: '{}'; QEMU said: '{}')",
      qemu->string(), config_.start_timeout.count(), link_pty_, feed_pty_, slurp(console_path_),
      log));
}

QemuModule::~QemuModule() {
  stop();
  remove_own_files();
}

void QemuModule::remove_own_files() {
  if (!owns_work_dir_) return;  // a directory the caller gave is the caller's
  // Only what this module made: its log, its console file and the directory it made by mkdtemp
  // (remove() of a directory that is not empty fails, so nothing else can go with it).
  std::error_code ec;
  std::filesystem::remove(log_path_, ec);
  std::filesystem::remove(console_path_, ec);
  std::filesystem::remove(config_.work_dir, ec);
}

bool QemuModule::running() {
  if (pid_ <= 0) return false;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) == pid_) {
    pid_ = -1;
    return false;
  }
  return true;
}

void QemuModule::stop() noexcept {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  for (int i = 0; i < 200; ++i) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ::kill(pid_, SIGKILL);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
}

std::string QemuModule::console() const {
  return slurp(console_path_);
}

std::optional<std::uint64_t> QemuModule::console_stat(const std::string& key) const {
  const std::string text = console();
  const std::size_t line = text.rfind("stats ");
  if (line == std::string::npos) return std::nullopt;
  const std::string needle = " " + key + "=";
  const std::size_t at = text.find(needle, line);
  const std::size_t end = text.find('\n', line);
  if (at == std::string::npos || (end != std::string::npos && at > end)) return std::nullopt;
  return std::strtoull(text.c_str() + at + needle.size(), nullptr, 10);
}

}  // namespace imurig::sim
