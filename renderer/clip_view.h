// Builds Scenes from clips: posed bodies coloured by segment, foot-contact
// markers, sliding footprints, root trajectory with heading ticks, skeleton
// overlay, ghosts and filmstrips. No GL: testable on its own.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "motion/clip.h"
#include "motion/contacts.h"
#include "motion/segment.h"
#include "renderer/body.h"
#include "renderer/scene.h"

namespace ainb::renderer {

// The segment type is motion's (motion/segment.h); a clip's segments tint
// its bodies.
using motion::SegmentKind;
using motion::SegmentKindNamed;
using motion::SegmentName;
using ClipSegment = motion::Segment;
// Body tints (linear RGB) as in the paper's figures: history blue,
// transition grey, target orange; plain clips a neutral clay.
glm::vec4 SegmentColor(SegmentKind kind);

// What to draw besides the bodies.
struct OverlayOptions {
  bool contacts = false;    // contact marker under each foot
  bool slide = false;       // footprints coloured by sliding speed + colour bar
  bool trajectory = false;  // root path with heading ticks
  bool skeleton = false;    // bones drawn over the body
  int ghost_count = 0;      // onion skin: earlier poses, translucent
  int ghost_step = 6;       // frames between ghosts
  float slide_max_cm_s = 20.0f;  // red end of the slide colour scale
};
// Parses "contacts,slide,trajectory,skeleton,ghosts" (any subset, or "all",
// or "none"); throws motion::Error naming an unknown item.
OverlayOptions ParseOverlays(const std::string& csv);

// Colour of a footprint sliding at cm_s: planted = neutral blue-grey,
// through yellow, to red at max_cm_s and above.
glm::vec4 SlideColor(float cm_s, float max_cm_s);

// Level of detail of the built-in body. Translucent figures (onion-skin
// ghosts, the other samples) are drawn light: llvmpipe's cost is per
// triangle and a ghost at ~4k triangles looks the same as at ~23k.
enum class BodyDetail { kFull, kLight };

// Body meshes per skeleton (built-in bodies are generated once per distinct
// skeleton and detail), or the SMPL model for every clip when one is given.

class BodyLibrary {
 public:
  // smpl may be null (built-in body). Not owned; must outlive the library.
  explicit BodyLibrary(const SmplModel* smpl = nullptr, std::vector<float> betas = {});
  // The body for a skeleton, made on first use and kept for the library's
  // life (the reference stays valid). SMPL has one detail level.
  const BodyMesh& For(const motion::Skeleton& skeleton, BodyDetail detail = BodyDetail::kFull);
  bool UsesSmpl() const { return smpl_ != nullptr; }
  const SmplModel* Smpl() const { return smpl_; }

 private:
  const SmplModel* smpl_;
  std::vector<float> betas_;
  std::unique_ptr<BodyMesh> smpl_mesh_;
  std::map<std::vector<float>, std::unique_ptr<BodyMesh>> builtin_;
};

// A clip prepared for drawing: FK and contact analysis done once.
struct PreparedClip {
  const motion::Clip* clip = nullptr;
  std::vector<ClipSegment> segments;   // empty = one plain segment
  glm::vec3 offset_m{0.0f};            // placement (side by side)
  float opacity = 1.0f;
  std::vector<glm::vec3> positions_m;  // frames x joints, with offset
  std::vector<glm::quat> rotations;    // frames x joints (global)
  motion::ContactAnalysis contacts;

  // clip must outlive this. Throws when the clip is not canonical.
  // contact_params: the contact overlay's thresholds (a loaded clip's own:
  // motion::ContactParamsForClip; generated motion keeps the defaults).
  static PreparedClip Make(const motion::Clip& clip, std::vector<ClipSegment> segments = {},
                           glm::vec3 offset_m = glm::vec3(0.0f), float opacity = 1.0f,
                           const motion::ContactParams& contact_params = {});
  SegmentKind KindAt(int frame) const;
};

// Adds the pose at `frame` (clamped) with the chosen overlays.
void AddFrame(Scene& scene, const PreparedClip& clip, int frame, const OverlayOptions& overlays, BodyLibrary& bodies);
// Adds every k-th pose (k >= 1) along the clip's path, like the paper's
// figures. spread_m > 0 also moves pose i by i * spread_m to the body's
// initial right, for motions that stay in place (overlays are then left
// out: they would not line up); spread_m < 0 chooses (AutoFilmstripSpread):
// 0.55 m when FilmstripInPlace, else 0. Returns the spread used.
float AddFilmstrip(Scene& scene, const PreparedClip& clip, int every_k, const OverlayOptions& overlays,
                   BodyLibrary& bodies, float spread_m = -1.0f);
// The spread AddFilmstrip(..., -1) picks for this clip.
float AutoFilmstripSpread(const PreparedClip& clip, int every_k);
// The length (m) of the root's ground path through every k-th pose.
float FilmstripPathLengthM(const motion::Clip& clip, int every_k);
// Whether a filmstrip of every k-th pose shows a motion in place: that path
// is under 0.3 m per pose and under 1 m in all.
bool FilmstripInPlace(const motion::Clip& clip, int every_k);
// Where the rows of a filmstrip of several clips go: clip i moved by
// offsets[i] so that the rows lie side by side across the first clip's
// path (or, for motions in place, one behind the other), apart by the
// widest row's extent across that direction plus 1 m; clip 0 stays.
std::vector<glm::vec3> FilmstripRowOffsets(const std::vector<const motion::Clip*>& clips, int every_k);
// Fills the legend (segments present) and bounds.
void FinishScene(Scene& scene, const std::vector<const PreparedClip*>& clips, const OverlayOptions& overlays);

}  // namespace ainb::renderer
