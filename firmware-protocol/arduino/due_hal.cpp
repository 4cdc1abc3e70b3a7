#include "due_hal.hpp"

#include <Wire.h>

namespace imurig::fw::due {
namespace {

constexpr std::uint32_t kTimerHz = VARIANT_MCK / 2;  // TIMER_CLOCK1: 42 MHz
constexpr std::uint8_t kBnoAddress = bno055::kI2cAddress;

char g_name[hal::kMaxFileNameLength + 1];

const char* c_name(std::string_view name) {
  const std::size_t n =
      name.size() < hal::kMaxFileNameLength ? name.size() : hal::kMaxFileNameLength;
  for (std::size_t i = 0; i < n; ++i) g_name[i] = name[i];
  g_name[n] = '\0';
  return g_name;
}

}  // namespace

void DueClock::delay_us(std::uint32_t us) {
  while (us > 1000) {
    delay(1);
    us -= 1000;
  }
  delayMicroseconds(us);
}

void DueSampleTimer::begin() {
  pmc_set_writeprotect(false);
  pmc_enable_periph_clk(ID_TC0);
  // Waveform mode, stop the counter at RC compare (one-shot), count MCK/2.
  TC_Configure(TC0, 0,
               TC_CMR_WAVE | TC_CMR_WAVSEL_UP_RC | TC_CMR_CPCSTOP | TC_CMR_TCCLKS_TIMER_CLOCK1);
  TC0->TC_CHANNEL[0].TC_IER = TC_IER_CPCS;
  NVIC_SetPriority(TC0_IRQn, 1);  // above the SD (polled SPI) and the main loop
  NVIC_EnableIRQ(TC0_IRQn);
}

void DueSampleTimer::arm(std::uint32_t tick) {
  const auto delta = static_cast<std::int32_t>(tick - micros());
  TC_Stop(TC0, 0);
  if (delta <= 1) {  // due (or late): fire now
    NVIC_SetPendingIRQ(TC0_IRQn);
    return;
  }
  TC_SetRC(TC0, 0, static_cast<std::uint32_t>(delta) * (kTimerHz / 1'000'000));
  TC_Start(TC0, 0);
}

void DueSampleTimer::disarm() {
  TC_Stop(TC0, 0);
  NVIC_ClearPendingIRQ(TC0_IRQn);
}

void DueBno055::begin() {
  Wire.begin();
  Wire.setClock(400'000);
}

hal::Status DueBno055::read(std::uint8_t reg, std::span<std::uint8_t> out) {
  // The TWI's internal-address mode: register address, repeated start, burst read.
  const std::uint8_t n = Wire.requestFrom(kBnoAddress, static_cast<std::uint8_t>(out.size()),
                                          static_cast<std::uint32_t>(reg), 1, 1);
  if (n == 0) return hal::Status::kNack;
  if (n != out.size()) return hal::Status::kIoError;
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<std::uint8_t>(Wire.read());
  return hal::Status::kOk;
}

hal::Status DueBno055::write(std::uint8_t reg, std::span<const std::uint8_t> data) {
  Wire.beginTransmission(kBnoAddress);
  Wire.write(reg);
  for (std::uint8_t b : data) Wire.write(b);
  const std::uint8_t e = Wire.endTransmission();
  if (e == 0) return hal::Status::kOk;
  return e == 2 || e == 3 ? hal::Status::kNack : hal::Status::kIoError;
}

bool DueStorage::begin(std::uint8_t cs_pin) {
  mounted_ = SD.begin(cs_pin);
  if (!mounted_) return false;
  // Card size from a second driver instance, as in the SD library's CardInfo example.
  Sd2Card card;
  SdVolume volume;
  if (card.init(SPI_HALF_SPEED, cs_pin) && volume.init(card)) {
    cluster_bytes_ = static_cast<std::uint32_t>(volume.blocksPerCluster()) * 512u;
    capacity_ = static_cast<std::uint64_t>(volume.clusterCount()) * cluster_bytes_;
  }
  return true;
}

std::uint64_t DueStorage::free_bytes() {
  // Capacity minus what the files hold (cluster-rounded); the core calls this rarely and
  // tracks its own writes in between.
  std::uint64_t used = 0;
  hal::FileName name;
  std::uint32_t size = 0;
  for (std::uint16_t i = 0; list(i, name, size) == hal::Status::kOk; ++i) {
    used +=
        (static_cast<std::uint64_t>(size) + cluster_bytes_ - 1) / cluster_bytes_ * cluster_bytes_;
  }
  return used >= capacity_ ? 0 : capacity_ - used;
}

hal::Status DueStorage::create(std::string_view name) {
  if (writing_) return hal::Status::kBusy;
  const char* n = c_name(name);
  if (SD.exists(n)) return hal::Status::kExists;
  writer_ = SD.open(n, FILE_WRITE);
  if (!writer_) return hal::Status::kIoError;
  writing_ = true;
  return hal::Status::kOk;
}

hal::Status DueStorage::append(std::span<const std::uint8_t> data) {
  if (!writing_) return hal::Status::kIoError;
  const std::size_t n = writer_.write(data.data(), data.size());
  if (n == data.size()) return hal::Status::kOk;
  return free_bytes() < data.size() ? hal::Status::kNoSpace : hal::Status::kIoError;
}

hal::Status DueStorage::sync() {
  if (!writing_) return hal::Status::kIoError;
  writer_.flush();  // directory entry and FAT: the data so far survives a power loss
  return hal::Status::kOk;
}

hal::Status DueStorage::close() {
  if (!writing_) return hal::Status::kIoError;
  writer_.close();
  writing_ = false;
  return hal::Status::kOk;
}

File& DueStorage::reader(std::string_view name) {
  if (!reader_ || reader_name_.view() != name) {
    close_reader();
    reader_ = SD.open(c_name(name), FILE_READ);
    reader_name_.assign(name);
  }
  return reader_;
}

void DueStorage::close_reader() {
  if (reader_) reader_.close();
  reader_name_.assign("");
}

hal::Status DueStorage::read(std::string_view name, std::uint32_t offset,
                             std::span<std::uint8_t> out, std::size_t& got) {
  got = 0;
  File& f = reader(name);
  if (!f) return hal::Status::kNotFound;
  if (offset >= f.size()) return hal::Status::kOk;
  if (!f.seek(offset)) return hal::Status::kIoError;
  const int n = f.read(out.data(), out.size());
  if (n < 0) return hal::Status::kIoError;
  got = static_cast<std::size_t>(n);
  return hal::Status::kOk;
}

hal::Status DueStorage::file_size(std::string_view name, std::uint32_t& size) {
  File& f = reader(name);
  if (!f) return hal::Status::kNotFound;
  size = f.size();
  return hal::Status::kOk;
}

hal::Status DueStorage::remove(std::string_view name) {
  if (reader_name_.view() == name) close_reader();
  const char* n = c_name(name);
  if (!SD.exists(n)) return hal::Status::kNotFound;
  return SD.remove(n) ? hal::Status::kOk : hal::Status::kIoError;
}

hal::Status DueStorage::list(std::uint16_t index, hal::FileName& name, std::uint32_t& size) {
  File root = SD.open("/");
  if (!root) return hal::Status::kIoError;
  root.rewindDirectory();
  std::uint16_t i = 0;
  for (File e = root.openNextFile(); e; e = root.openNextFile()) {
    const bool file = !e.isDirectory();
    if (file && i++ == index) {
      name.assign(e.name());
      size = e.size();
      e.close();
      root.close();
      return hal::Status::kOk;
    }
    e.close();
  }
  root.close();
  return hal::Status::kNotFound;
}

std::size_t DueLink::read(std::span<std::uint8_t> out) {
  std::size_t n = 0;
  while (n < out.size() && SerialUSB.available() > 0) {
    out[n++] = static_cast<std::uint8_t>(SerialUSB.read());
  }
  return n;
}

std::size_t DueLink::write(std::span<const std::uint8_t> data) {
  // The native port sends only while the host holds DTR: without a listener the frames are
  // dropped (the host retries when it comes back).
  if (!SerialUSB) return data.size();
  return SerialUSB.write(data.data(), data.size());
}

// Runs from RAM: while the flash is in unique-identifier mode it cannot be executed from.
__attribute__((section(".ramfunc"), noinline)) static void read_uid_words(std::uint32_t* out) {
  EFC0->EEFC_FCR = EEFC_FCR_FKEY(0x5A) | EEFC_FCR_FCMD(0x0E);  // STUI
  while ((EFC0->EEFC_FSR & EEFC_FSR_FRDY) == EEFC_FSR_FRDY) {
  }
  const volatile std::uint32_t* flash =
      reinterpret_cast<const volatile std::uint32_t*>(IFLASH0_ADDR);
  for (int i = 0; i < 4; ++i) out[i] = flash[i];
  EFC0->EEFC_FCR = EEFC_FCR_FKEY(0x5A) | EEFC_FCR_FCMD(0x0F);  // SPUI
  while ((EFC0->EEFC_FSR & EEFC_FSR_FRDY) != EEFC_FSR_FRDY) {
  }
}

ModuleId read_unique_id() {
  std::uint32_t words[4] = {};
  noInterrupts();
  read_uid_words(words);
  interrupts();
  ModuleId id{};
  for (std::size_t i = 0; i < 16; ++i) {
    id[i] = static_cast<std::uint8_t>(words[i / 4] >> (8 * (i % 4)));
  }
  return id;
}

}  // namespace imurig::fw::due
