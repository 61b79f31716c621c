#include <map>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "motion/builtin_clip.h"
#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/npz.h"
#include "renderer/body.h"
#include "renderer/camera.h"
#include "renderer/clip_view.h"
#include "test_support.h"

using namespace ainb;
using namespace ainb::renderer;

TEST(BuiltinBody, ClosedSmoothHumanSizedMesh) {
  const BodyMesh m = MakeBuiltinBody(motion::CanonicalSkeleton());
  EXPECT_EQ(m.Validate(), "");
  EXPECT_GE(m.TriangleCount(), 10000);
  EXPECT_LE(m.TriangleCount(), 30000);
  // Closed: (almost) every edge is shared by exactly two triangles.
  std::map<std::pair<uint32_t, uint32_t>, int> edges;
  for (size_t t = 0; t < m.indices.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      uint32_t a = m.indices[t + k], b = m.indices[t + (k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}]++;
    }
  int open = 0;
  for (const auto& [e, n] : edges) open += n != 2;
  EXPECT_LT(open, 10) << "surface must be closed";
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (const glm::vec3& p : m.rest_positions_m) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  EXPECT_NEAR(hi.y - lo.y, 1.70f, 0.12f) << "about 1.7 m tall";
  EXPECT_NEAR(lo.y, 0.0f, 0.03f) << "soles on the floor in the rest pose";
  EXPECT_GT(hi.x - lo.x, 1.4f) << "T-pose arm span";
  // Smooth weights around the knee: vertices there blend thigh and shin.
  const auto rest = RestJointPositions(m.skeleton);
  int blended = 0;
  for (size_t v = 0; v < m.rest_positions_m.size(); ++v) {
    if (glm::length(m.rest_positions_m[v] - rest[motion::kLeftKnee]) > 0.07f) continue;
    float w_hip = 0, w_knee = 0;
    for (int k = 0; k < kMaxInfluences; ++k) {
      if (m.joints[v][k] == motion::kLeftHip) w_hip += m.weights[v][k];
      if (m.joints[v][k] == motion::kLeftKnee) w_knee += m.weights[v][k];
    }
    blended += (w_hip > 0.1f && w_knee > 0.1f);
    EXPECT_GT(w_hip + w_knee, 0.95f) << "knee vertices belong to the leg";
  }
  EXPECT_GT(blended, 10);
}

// A skeleton with arms 3000x too long (a hostile file) gets a coarse body in
// bounded memory, not a 20 GB grid; one without height is refused.
TEST(BuiltinBody, OutOfProportionSkeletonsStayBounded) {
  motion::Skeleton s = motion::CanonicalSkeleton();
  for (int j : {motion::kLeftElbow, motion::kRightElbow, motion::kLeftWrist, motion::kRightWrist})
    s.rest_offsets_m[j] *= 3000.0f;
  const BodyMesh m = MakeBuiltinBody(s);
  EXPECT_EQ(m.Validate(), "");
  EXPECT_GT(m.TriangleCount(), 0);
  EXPECT_LT(m.rest_positions_m.size(), 2000000u);
  motion::Skeleton flat = motion::CanonicalSkeleton();
  for (auto& o : flat.rest_offsets_m) o = glm::vec3(0.0f);
  EXPECT_THROW(MakeBuiltinBody(flat), motion::Error);
}

TEST(Skinning, LinearBlendHandComputed) {
  // Two joints: root at the origin, child 1 m up. A vertex halfway up with
  // weights 0.5/0.5; rotate the child 90 degrees about Z.
  BodyMesh m;
  m.skeleton.names = {"root", "child"};
  m.skeleton.parents = {-1, 0};
  m.skeleton.rest_offsets_m = {glm::vec3(0.0f), glm::vec3(0, 1, 0)};
  m.rest_positions_m = {glm::vec3(0.1f, 1.5f, 0.0f)};
  m.rest_normals = {glm::vec3(1, 0, 0)};
  m.indices = {0, 0, 0};
  m.joints = {{0, 1, 0, 0}};
  m.weights = {{0.5f, 0.5f, 0.0f, 0.0f}};
  ASSERT_EQ(m.Validate(), "");
  const std::vector<glm::quat> rot = {glm::quat(1, 0, 0, 0), glm::angleAxis(1.5707963f, glm::vec3(0, 0, 1))};
  const std::vector<glm::vec3> pos = {glm::vec3(0.0f), glm::vec3(0, 1, 0)};
  const std::vector<glm::vec3> rest = RestJointPositions(m.skeleton);
  std::vector<glm::vec3> out(1), normals(1);
  SkinningJob job;
  job.mesh = &m;
  job.joint_rotations = rot;
  job.joint_positions_m = pos;
  job.rest_joint_positions_m = rest;
  job.out_positions_m = out;
  job.out_normals = normals;
  ASSERT_TRUE(job.Run());
  // Root: unchanged (0.1, 1.5, 0). Child: rotate (0.1, 0.5, 0) by 90 about Z
  // -> (-0.5, 0.1, 0), plus (0, 1, 0) = (-0.5, 1.1, 0). Blend: (-0.2, 1.3, 0).
  EXPECT_NEAR(out[0].x, -0.2f, 1e-5f);
  EXPECT_NEAR(out[0].y, 1.3f, 1e-5f);
  EXPECT_NEAR(glm::length(normals[0]), 1.0f, 1e-5f);
  std::vector<glm::vec3> wrong(2);
  job.out_positions_m = wrong;
  EXPECT_FALSE(job.Run());
}

namespace {
// A synthetic model with the official arrays' layout: an 8-vertex box per
// joint is overkill; 24 vertices, one at each joint, plus a few faces.
std::map<std::string, motion::NpyArray> SyntheticSmpl() {
  const auto rest = RestJointPositions(motion::CanonicalSkeleton());
  const int V = 24;
  motion::NpyArray vt, sd, pd, jr, w, kt, f;
  vt.shape = {V, 3};
  for (const glm::vec3& p : rest) vt.data.insert(vt.data.end(), {p.x, p.y + 0.01, p.z});
  sd.shape = {V, 3, 2};
  sd.data.assign(V * 3 * 2, 0.0);
  for (int v = 0; v < V; ++v) sd.data[(v * 3 + 1) * 2 + 0] = 0.1 * rest[v].y;  // beta 0 stretches height
  pd.shape = {V, 3, 207};
  pd.data.assign(static_cast<size_t>(V) * 3 * 207, 0.0);
  pd.data[(static_cast<size_t>(motion::kLeftElbow) * 3 + 0) * 207 + 0] = 1.0;  // x of elbow vertex follows R_hip[0][0]-1
  jr.shape = {24, V};
  jr.data.assign(24 * V, 0.0);
  for (int j = 0; j < 24; ++j) jr.data[j * V + j] = 1.0;
  w.shape = {V, 24};
  w.data.assign(V * 24, 0.0);
  for (int v = 0; v < V; ++v) w.data[v * 24 + v] = 1.0;
  kt.shape = {2, 24};
  for (int j = 0; j < 24; ++j) kt.data.push_back(j == 0 ? 4294967295.0 : motion::CanonicalParents()[j]);
  for (int j = 0; j < 24; ++j) kt.data.push_back(j);
  f.shape = {2, 3};
  f.data = {0, 1, 2, 3, 4, 5};
  return {{"v_template", vt}, {"shapedirs", sd}, {"posedirs", pd}, {"J_regressor", jr},
          {"weights", w},     {"kintree_table", kt}, {"f", f}};
}
}  // namespace

TEST(Smpl, SyntheticModelShapesAndPoses) {
  const std::string dir = test::ScratchDir("smpl");
  motion::WriteNpz(dir + "/model.npz", SyntheticSmpl());
  const SmplModel m = SmplModel::Load(dir + "/model.npz");
  EXPECT_EQ(m.vertex_count, 24);
  EXPECT_EQ(m.shape_count, 2);
  const BodyMesh flat = m.ShapedMesh({});
  const BodyMesh tall = m.ShapedMesh({1.0f});
  EXPECT_EQ(flat.Validate(), "");
  const auto rest = RestJointPositions(motion::CanonicalSkeleton());
  // Beta 0 scales heights by 1.1 (J_regressor picks the vertices).
  EXPECT_NEAR(tall.rest_positions_m[motion::kHead].y, (rest[motion::kHead].y + 0.01f) + 0.1f * rest[motion::kHead].y, 1e-5f);
  EXPECT_NEAR(RestJointPositions(tall.skeleton)[motion::kHead].y, tall.rest_positions_m[motion::kHead].y, 1e-5f);
  // Pose blend shape: feature 0 is R_left_hip[0][0] - 1.
  std::vector<glm::quat> local(24, glm::quat(1, 0, 0, 0));
  local[motion::kLeftHip] = glm::angleAxis(1.5707963f, glm::vec3(0, 1, 0));  // R[0][0] = cos 90 = 0
  std::vector<glm::vec3> offsets;
  m.PoseOffsets(local, offsets);
  EXPECT_NEAR(offsets[motion::kLeftElbow].x, -1.0f, 1e-5f);
  EXPECT_NEAR(offsets[motion::kHead].x, 0.0f, 1e-6f);
}

TEST(Smpl, PosedThroughTheSceneBuilder) {
  const std::string dir = test::ScratchDir("smpl_scene");
  motion::WriteNpz(dir + "/model.npz", SyntheticSmpl());
  const SmplModel m = SmplModel::Load(dir + "/model.npz");
  BodyLibrary lib(&m, {0.5f});
  EXPECT_TRUE(lib.UsesSmpl());
  const motion::Clip walk = motion::MakeBuiltinWalk();
  const PreparedClip pc = PreparedClip::Make(walk);
  Scene s;
  AddFrame(s, pc, 50, OverlayOptions{}, lib);
  ASSERT_EQ(s.bodies.size(), 1u);
  ASSERT_EQ(s.bodies[0].positions_m.size(), 24u);
  // Each synthetic vertex sits 1 cm above its joint with weight 1 on it:
  // the posed vertex is the joint's posed frame applied to that offset.
  const auto rots = motion::GlobalRotations(walk);
  const glm::vec3 root = s.bodies[0].positions_m[motion::kPelvis];
  EXPECT_LT(glm::length(root - (walk.RootTranslation(50) + rots[50 * 24] * glm::vec3(0, 0.01f, 0))), 0.02f);
}

TEST(Smpl, MalformedModelNamesTheArray) {
  const std::string dir = test::ScratchDir("smpl_bad");
  auto arrays = SyntheticSmpl();
  arrays.erase("posedirs");
  motion::WriteNpz(dir + "/a.npz", arrays);
  try {
    SmplModel::Load(dir + "/a.npz");
    FAIL();
  } catch (const motion::Error& e) {
    EXPECT_NE(std::string(e.what()).find("posedirs"), std::string::npos);
  }
  arrays = SyntheticSmpl();
  arrays["weights"].shape = {12, 48};
  motion::WriteNpz(dir + "/b.npz", arrays);
  EXPECT_THROW(SmplModel::Load(dir + "/b.npz"), motion::Error);
  EXPECT_THROW(SmplModel::Load(dir + "/missing.npz"), motion::Error);
}

TEST(Camera, ProjectionOrbitAndFraming) {
  Camera c;
  c.target = glm::vec3(1, 1, 2);
  c.distance_m = 5.0f;
  const glm::vec3 px = ProjectToPixels(c, c.target, 640, 480);
  EXPECT_NEAR(px.x, 320.0f, 1e-3f);
  EXPECT_NEAR(px.y, 240.0f, 1e-3f);
  EXPECT_NEAR(glm::length(c.Eye() - c.target), 5.0f, 1e-5f);
  c.Orbit(1.0f, 10.0f);
  EXPECT_NEAR(glm::length(c.Eye() - c.target), 5.0f, 1e-5f);
  EXPECT_LE(c.pitch_rad, 1.5f) << "pitch is clamped short of the pole";
  // A point above the target projects above the centre (y down in pixels).
  c.pitch_rad = 0.2f;
  EXPECT_LT(ProjectToPixels(c, c.target + glm::vec3(0, 0.5f, 0), 640, 480).y, 240.0f);
  c.Zoom(2.0f);
  EXPECT_NEAR(c.distance_m, 2.5f, 1e-5f);
  const glm::vec3 before = c.target;
  c.Pan(0.1f, 0.0f);
  EXPECT_NEAR(glm::length(c.target - before), 0.25f, 1e-4f);
  // Framing keeps every corner of the box inside the image.
  c.Frame(glm::vec3(-2, 0, -1), glm::vec3(3, 2, 1), 16.0f / 9.0f);
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 corner(i & 1 ? 3 : -2, i & 2 ? 2 : 0, i & 4 ? 1 : -1);
    const glm::vec3 p = ProjectToPixels(c, corner, 1280, 720);
    EXPECT_GE(p.x, 0.0f);
    EXPECT_LE(p.x, 1280.0f);
    EXPECT_GE(p.y, 0.0f);
    EXPECT_LE(p.y, 720.0f);
  }
}

TEST(ClipView, SceneHasSegmentsOverlaysAndFootprints) {
  const motion::Clip walk = motion::MakeBuiltinWalk();
  const PreparedClip pc = PreparedClip::Make(
      walk, {{SegmentKind::kHistory, 0, 60}, {SegmentKind::kTransition, 60, 40}, {SegmentKind::kTarget, 100, 81}});
  BodyLibrary lib;
  Scene s;
  OverlayOptions o = ParseOverlays("all");
  o.ghost_count = 2;
  AddFrame(s, pc, 80, o, lib);
  FinishScene(s, {&pc}, o);
  ASSERT_EQ(s.bodies.size(), 3u);  // two ghosts + the body
  EXPECT_EQ(s.bodies.back().color, SegmentColor(SegmentKind::kTransition));
  EXPECT_LT(s.bodies.front().color.a, 1.0f);
  EXPECT_EQ(s.legend.size(), 3u);
  EXPECT_TRUE(s.color_bar.visible);
  EXPECT_FALSE(s.decal_triangles.empty()) << "footprints up to frame 80";
  EXPECT_FALSE(s.lines_on_top.empty()) << "skeleton overlay";
  EXPECT_NE(s.captions[0].find("slide L"), std::string::npos);
  EXPECT_THROW(ParseOverlays("contacts,sparkles"), motion::Error);
  EXPECT_EQ(SlideColor(0.0f, 20.0f), SlideColor(-1.0f, 20.0f));
  EXPECT_GT(SlideColor(40.0f, 20.0f).r, SlideColor(0.0f, 20.0f).r);
}

// One name <-> kind conversion for segments (predictions, glTF extras, UI).
TEST(ClipView, SegmentNamesRoundTrip) {
  using ainb::renderer::SegmentKind;
  for (SegmentKind k : {SegmentKind::kHistory, SegmentKind::kTransition, SegmentKind::kTarget})
    EXPECT_EQ(ainb::renderer::SegmentKindNamed(ainb::renderer::SegmentName(k)), k);
  EXPECT_EQ(ainb::renderer::SegmentKindNamed("walk"), SegmentKind::kPlain);
}
