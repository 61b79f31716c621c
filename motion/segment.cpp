#include "motion/segment.h"

namespace ainb::motion {

const char* SegmentName(SegmentKind k) {
  switch (k) {
    case SegmentKind::kHistory: return "history";
    case SegmentKind::kTransition: return "transition";
    case SegmentKind::kTarget: return "target";
    default: return "clip";
  }
}

SegmentKind SegmentKindNamed(const std::string& name) {
  for (SegmentKind k : {SegmentKind::kHistory, SegmentKind::kTransition, SegmentKind::kTarget})
    if (name == SegmentName(k)) return k;
  return SegmentKind::kPlain;
}

}  // namespace ainb::motion
