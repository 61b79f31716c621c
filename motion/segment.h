// The one segment type: a named frame range of a clip (a prediction's
// history / transition / target, as the predictor makes them, the renderer
// tints them and glTF extras record them).
#pragma once

#include <string>

namespace ainb::motion {

enum class SegmentKind { kPlain, kHistory, kTransition, kTarget };

// "history", "transition", "target"; kPlain is "clip".
const char* SegmentName(SegmentKind kind);
// The inverse of SegmentName; any other name is kPlain.
SegmentKind SegmentKindNamed(const std::string& name);

struct Segment {
  SegmentKind kind = SegmentKind::kPlain;
  int first = 0;  // first frame
  int count = 0;  // frames
};

}  // namespace ainb::motion
