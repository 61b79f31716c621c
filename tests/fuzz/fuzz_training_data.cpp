// libFuzzer harness: bytes as an exported training-data file
// (motion/training_data.h: header, xz stream, clips). Only motion::Error
// may escape.
#include <cstddef>
#include <cstdint>
#include <string>

#include "motion/error.h"
#include "motion/training_data.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    ainb::motion::ParseTrainingData(std::string(reinterpret_cast<const char*>(data), size), "fuzz.ainbtd");
  } catch (const ainb::motion::Error&) {
  }
  return 0;
}
