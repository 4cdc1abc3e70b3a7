#include "firmware-protocol/firmware/module_ram.hpp"

namespace imurig::fw {
namespace {

// The Due has 96 KiB of SRAM (64 + 32 KiB banks); leave room for the stack, the USB and SD
// libraries' buffers and the Arduino core.
static_assert(sizeof(Module) <= 48 * 1024, "the module's buffers must leave half the Due's RAM");

alignas(Module) unsigned char g_module_ram[sizeof(Module)];

}  // namespace

unsigned char* module_ram() {
  return g_module_ram;
}

}  // namespace imurig::fw
