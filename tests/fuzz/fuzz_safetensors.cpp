// libFuzzer harness: bytes as a safetensors file (ml/safetensors.h, the
// torch-free reader every model load goes through). Only motion::Error may
// escape.
#include <cstddef>
#include <cstdint>
#include <string>

#include "ml/safetensors.h"
#include "motion/error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const ainb::ml::SafetensorsFile f = ainb::ml::ParseSafetensors(bytes, "fuzz.safetensors");
    (void)ainb::ml::TensorFingerprint(f);
  } catch (const ainb::motion::Error&) {
  }
  return 0;
}
