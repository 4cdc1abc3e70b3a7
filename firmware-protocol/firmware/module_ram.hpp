// Static storage for the one Module of a board (the Due sketch constructs it there with placement
// new, so no heap is ever used). Living in the core, it makes check_cortex_m3.sh's .bss total the
// firmware's real static RAM. Host code (the simulator, tests) does not use it.
#pragma once

#include "firmware-protocol/firmware/module.hpp"

namespace imurig::fw {

/// sizeof(Module) bytes, aligned for a Module.
unsigned char* module_ram();

}  // namespace imurig::fw
