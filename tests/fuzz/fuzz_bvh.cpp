// libFuzzer harness: any bytes through the BVH parser and, when it parses,
// retargeting and FK. Only motion::Error may escape the parser.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "motion/bvh.h"
#include "motion/error.h"
#include "motion/retarget.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ainb::motion;
  try {
    const RawClip raw = ParseBvh(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.bvh");
    std::vector<glm::vec3> p;
    std::vector<glm::quat> r;
    raw.GlobalPose(0, p, r);
    if (raw.frame_count < 2000 && raw.joints.size() < 200) {
      const JointMap m = ResolveJointMap(raw);
      Retarget(raw, m);
    }
  } catch (const Error&) {
  }
  return 0;
}
