// Compile-time checks of the register helpers; the translation unit also anchors the library.
#include "firmware-protocol/bno055.hpp"

namespace imurig::fw::bno055 {

static_assert(to_counts(16.0 * 500.0, 8000.0) == 8000);
static_assert(to_counts(16.0 * 600.0, 8000.0) == 8000, "saturates at range");
static_assert(to_counts(-0.5, 100.0) == -1, "rounds half away from zero");
static_assert(to_counts(0.49, 100.0) == 0);
static_assert(le_int16(0x34, 0x12) == 0x1234);
static_assert(le_int16(0xFF, 0xFF) == -1);

}  // namespace imurig::fw::bno055
