// libFuzzer harness: bytes as a joint-map JSON file. Only motion::Error may
// escape.
#include <cstddef>
#include <cstdint>
#include <string>

#include "motion/error.h"
#include "motion/retarget.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    ainb::motion::ParseJointMap(text, "fuzz.json");
  } catch (const ainb::motion::Error&) {
  }
  return 0;
}
