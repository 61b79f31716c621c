// libFuzzer harness: bytes as a .glb or .gltf (tinygltf + our importer,
// with the JSON depth guard). Only motion::Error may escape.
#include <cstddef>
#include <cstdint>
#include <string>

#include "motion/error.h"
#include "motion/gltf_import.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    ainb::motion::ParseGltfAnimations(bytes, "fuzz.glb");
  } catch (const ainb::motion::Error&) {
  }
  return 0;
}
