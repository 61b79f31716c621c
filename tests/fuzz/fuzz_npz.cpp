// libFuzzer harness: bytes as a .npz archive (libzip + our npy reader), and
// as a bare .npy. Only motion::Error may escape.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "motion/error.h"
#include "motion/npz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ainb::motion;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    ParseNpz(bytes, "fuzz.npz");
  } catch (const Error&) {
  }
  try {
    ParseNpy(bytes, "fuzz.npy");
  } catch (const Error&) {
  }
  return 0;
}
