#include "renderer/body.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <unordered_map>

#include "motion/error.h"
#include "motion/npz.h"

namespace ainb::renderer {
namespace {

using motion::kCanonicalJointCount;

float SmoothMin(float a, float b, float k) {
  const float h = std::max(k - std::fabs(a - b), 0.0f) / k;
  return std::min(a, b) - h * h * k * 0.25f;
}

// Distance to a capsule whose radius tapers linearly from ra to rb (an
// approximation of the exact round-cone distance, good for level sets).
float TaperedCapsule(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b, float ra, float rb) {
  const glm::vec3 ab = b - a;
  const float l2 = glm::dot(ab, ab);
  const float t = l2 > 0.0f ? std::clamp(glm::dot(p - a, ab) / l2, 0.0f, 1.0f) : 0.0f;
  return glm::length(p - (a + t * ab)) - (ra + (rb - ra) * t);
}

// Approximate distance to an axis-aligned ellipsoid.
float Ellipsoid(const glm::vec3& p, const glm::vec3& c, const glm::vec3& r) {
  const glm::vec3 q = (p - c) / r;
  return (glm::length(q) - 1.0f) * std::min(r.x, std::min(r.y, r.z));
}

struct Primitive {
  enum Kind { kCapsule, kEllipsoid } kind;
  glm::vec3 a, b;  // capsule ends, or ellipsoid centre (a) and radii (b)
  float ra = 0, rb = 0;
  float blend = 0.03f;
};

// The body as primitives on the rest skeleton; s scales thicknesses.
std::vector<Primitive> BodyPrimitives(const std::vector<glm::vec3>& P, float s) {
  using namespace motion;
  std::vector<Primitive> out;
  auto capsule = [&](glm::vec3 a, glm::vec3 b, float ra, float rb, float k = 0.03f) {
    out.push_back({Primitive::kCapsule, a, b, ra * s, rb * s, k * s});
  };
  auto ellipsoid = [&](glm::vec3 c, glm::vec3 r, float k = 0.04f) {
    out.push_back({Primitive::kEllipsoid, c, r * s, 0, 0, k * s});
  };
  // Torso and head, placed along the pelvis -> neck span (skeletons
  // distribute their spine joints differently; the torso should not).
  const glm::vec3 pelvis = P[kPelvis], neck = P[kNeck];
  const float torso = glm::length(neck - pelvis) / 0.51f;  // 1 for the canonical skeleton
  auto along = [&](float t) { return glm::mix(pelvis, neck, t); };
  ellipsoid(pelvis + glm::vec3(0, 0.0f, -0.005f) * s, glm::vec3(0.150f, 0.105f * torso, 0.105f), 0.08f);
  ellipsoid(along(0.33f), glm::vec3(0.138f, 0.13f * torso, 0.098f), 0.12f);
  ellipsoid(along(0.66f) + glm::vec3(0, 0, 0.005f) * s, glm::vec3(0.158f, 0.15f * torso, 0.108f), 0.12f);
  capsule(P[kLeftCollar] + glm::vec3(0, 0.01f, 0) * s, P[kRightCollar] + glm::vec3(0, 0.01f, 0) * s, 0.06f, 0.06f, 0.05f);
  capsule(P[kNeck] - glm::vec3(0, 0.04f, 0) * s, P[kHead] + glm::vec3(0, 0.02f, 0) * s, 0.052f, 0.048f, 0.03f);
  ellipsoid(P[kHead] + glm::vec3(0, 0.085f, 0.02f) * s, {0.082f, 0.108f, 0.098f}, 0.03f);
  ellipsoid(P[kHead] + glm::vec3(0, 0.07f, 0.10f) * s, {0.018f, 0.022f, 0.02f}, 0.015f);  // nose
  for (int side = 0; side < 2; ++side) {
    const int hip = side ? kRightHip : kLeftHip, knee = side ? kRightKnee : kLeftKnee;
    const int ankle = side ? kRightAnkle : kLeftAnkle, toe = side ? kRightFoot : kLeftFoot;
    const int collar = side ? kRightCollar : kLeftCollar, shoulder = side ? kRightShoulder : kLeftShoulder;
    const int elbow = side ? kRightElbow : kLeftElbow, wrist = side ? kRightWrist : kLeftWrist;
    const int hand = side ? kRightHand : kLeftHand;
    const float sx = side ? -1.0f : 1.0f;
    // Legs: thigh, calf (with a calf bulge), foot from heel to toe tip.
    capsule(P[hip] + glm::vec3(0, 0.02f, 0) * s, P[knee], 0.085f, 0.056f, 0.025f);
    capsule(P[knee], P[ankle], 0.054f, 0.036f, 0.03f);
    ellipsoid(glm::mix(P[knee], P[ankle], 0.3f) + glm::vec3(0, 0, -0.012f) * s, {0.052f, 0.10f, 0.055f}, 0.03f);
    const glm::vec3 heel = P[ankle] + glm::vec3(0, -0.045f, -0.035f) * s;
    const glm::vec3 tip = P[toe] + glm::normalize(P[toe] - P[ankle]) * 0.02f * s + glm::vec3(0, -0.012f, 0.04f) * s;
    capsule(heel, P[toe] + glm::vec3(0, -0.005f, 0) * s, 0.035f, 0.036f, 0.03f);
    capsule(P[toe] + glm::vec3(0, -0.005f, 0) * s, tip, 0.034f, 0.024f, 0.02f);
    capsule(P[ankle], heel, 0.038f, 0.035f, 0.03f);
    // Arms: shoulder cap, upper arm, forearm, flat hand.
    capsule(P[collar], P[shoulder], 0.055f, 0.055f, 0.04f);
    capsule(P[shoulder], P[elbow], 0.050f, 0.038f, 0.03f);
    capsule(P[elbow], P[wrist], 0.037f, 0.027f, 0.02f);
    const glm::vec3 hand_dir = glm::normalize(P[hand] - P[wrist]);
    ellipsoid(P[wrist] + hand_dir * 0.075f * s, {0.075f, 0.020f, 0.043f}, 0.025f);
    capsule(P[wrist] + glm::vec3(0, 0, 0.04f) * s, P[wrist] + glm::vec3(0.06f * sx, -0.01f, 0.07f) * s, 0.014f, 0.012f, 0.015f);  // thumb
  }
  return out;
}

float Field(const std::vector<Primitive>& prims, const glm::vec3& p) {
  float d = 1e9f;
  for (const Primitive& q : prims) {
    const float v = q.kind == Primitive::kCapsule ? TaperedCapsule(p, q.a, q.b, q.ra, q.rb) : Ellipsoid(p, q.a, q.b);
    d = d > 1e8f ? v : SmoothMin(d, v, q.blend);
  }
  return d;
}

glm::vec3 FieldGradient(const std::vector<Primitive>& prims, const glm::vec3& p, float h) {
  const glm::vec3 g(Field(prims, p + glm::vec3(h, 0, 0)) - Field(prims, p - glm::vec3(h, 0, 0)),
                    Field(prims, p + glm::vec3(0, h, 0)) - Field(prims, p - glm::vec3(0, h, 0)),
                    Field(prims, p + glm::vec3(0, 0, h)) - Field(prims, p - glm::vec3(0, 0, h)));
  const float l = glm::length(g);
  return l > 0.0f ? g / l : glm::vec3(0, 1, 0);
}

float SegmentDistance(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b) {
  const glm::vec3 ab = b - a;
  const float l2 = glm::dot(ab, ab);
  const float t = l2 > 0.0f ? std::clamp(glm::dot(p - a, ab) / l2, 0.0f, 1.0f) : 0.0f;
  return glm::length(p - (a + t * ab));
}

}  // namespace

motion::Skeleton BodySkeletonFor(const motion::Skeleton& clip) {
  using namespace motion;
  Skeleton s = clip;
  s.rest_offsets_m[0] = glm::vec3(0.0f);
  if (!IsCanonicalTopology(s)) return s;
  const Skeleton& c = CanonicalSkeleton();
  const float leg = glm::length(s.rest_offsets_m[kLeftKnee]) + glm::length(s.rest_offsets_m[kLeftAnkle]);
  const float canon_leg = glm::length(c.rest_offsets_m[kLeftKnee]) + glm::length(c.rest_offsets_m[kLeftAnkle]);
  const float k = leg / canon_leg;
  for (int j : {kLeftHip, kRightHip, kLeftCollar, kRightCollar, kLeftShoulder, kRightShoulder}) {
    glm::vec3& o = s.rest_offsets_m[j];
    const float want = std::fabs(c.rest_offsets_m[j].x) * k;
    if (std::fabs(o.x) < want) o.x = std::copysign(want, c.rest_offsets_m[j].x);
  }
  return s;
}

std::vector<glm::vec3> RestJointPositions(const motion::Skeleton& s) {
  std::vector<glm::vec3> p(s.JointCount());
  for (int j = 0; j < s.JointCount(); ++j)
    p[j] = s.parents[j] < 0 ? s.rest_offsets_m[j] : p[s.parents[j]] + s.rest_offsets_m[j];
  return p;
}

motion::GltfSkinnedMesh ToGltfMesh(const BodyMesh& mesh) {
  motion::GltfSkinnedMesh g;
  g.skeleton = mesh.skeleton;
  g.positions_m = mesh.rest_positions_m;
  g.normals = mesh.rest_normals;
  g.indices = mesh.indices;
  g.joints.resize(mesh.joints.size());
  g.weights.resize(mesh.weights.size());
  for (size_t v = 0; v < mesh.joints.size(); ++v)
    for (int k = 0; k < 4; ++k) {
      g.joints[v][k] = k < kMaxInfluences ? mesh.joints[v][k] : 0;
      g.weights[v][k] = k < kMaxInfluences ? mesh.weights[v][k] : 0.0f;
    }
  return g;
}

std::string BodyMesh::Validate() const {
  const size_t n = rest_positions_m.size();
  if (n == 0 || indices.empty() || indices.size() % 3) return "mesh has no triangles";
  if (rest_normals.size() != n || joints.size() != n || weights.size() != n) return "per-vertex arrays differ in length";
  for (uint32_t i : indices)
    if (i >= n) return "triangle index out of range";
  for (size_t v = 0; v < n; ++v) {
    float sum = 0.0f;
    for (int k = 0; k < kMaxInfluences; ++k) {
      if (joints[v][k] >= skeleton.JointCount()) return "skinning joint index out of range";
      sum += weights[v][k];
    }
    if (std::fabs(sum - 1.0f) > 1e-3f) return "skinning weights of vertex " + std::to_string(v) + " do not sum to 1";
  }
  return {};
}

uint64_t NewTopologyId() {
  static std::atomic<uint64_t> next{1};
  return next.fetch_add(1);
}

BodyMesh MakeBuiltinBody(const motion::Skeleton& skeleton, const BuiltinBodyParams& params) {
  if (!motion::IsCanonicalTopology(skeleton)) throw motion::Error("built-in body: needs the canonical 24-joint skeleton");
  const std::vector<glm::vec3> P = RestJointPositions(skeleton);
  const std::vector<glm::vec3> C = RestJointPositions(motion::CanonicalSkeleton());
  const float scale = (P[motion::kHead].y - P[motion::kLeftAnkle].y) / (C[motion::kHead].y - C[motion::kLeftAnkle].y);
  const std::vector<Primitive> prims = BodyPrimitives(P, scale);

  // Grid over the rest pose's bounds.
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (const glm::vec3& p : P) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  if (!(scale > 0.0f) || !std::isfinite(scale)) throw motion::Error("built-in body: the skeleton has no height (head to ankle)");
  float h = params.cell_m * scale;
  lo -= glm::vec3(0.25f * scale);
  hi += glm::vec3(0.25f * scale);
  const glm::vec3 extent = hi - lo;
  if (!std::isfinite(extent.x + extent.y + extent.z)) throw motion::Error("built-in body: the skeleton's rest pose is not finite");
  // Bones far out of proportion (a 3000x arm) would make the grid, sized by
  // the body's height, enormous: the cell grows instead, so the grid never
  // holds more than kMaxBodyGridCells (a coarser body, not a memory bomb).
  const double cells = (static_cast<double>(extent.x) / h + 2) * (extent.y / h + 2) * (extent.z / h + 2);
  if (cells > kMaxBodyGridCells) h *= static_cast<float>(std::cbrt(cells / kMaxBodyGridCells)) * 1.01f;
  const int nx = static_cast<int>(extent.x / h) + 2, ny = static_cast<int>(extent.y / h) + 2,
            nz = static_cast<int>(extent.z / h) + 2;
  auto idx = [&](int i, int j, int k) { return (static_cast<size_t>(k) * ny + j) * nx + i; };
  std::vector<float> value(static_cast<size_t>(nx) * ny * nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) value[idx(i, j, k)] = Field(prims, lo + glm::vec3(i, j, k) * h);

  // Surface nets: one vertex per sign-changing cell, at the mean of its edge crossings.
  BodyMesh mesh;
  mesh.skeleton = skeleton;
  std::vector<int32_t> cell_vertex(value.size(), -1);
  static const int kEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                    {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        float c[8];
        int inside = 0;
        for (int n = 0; n < 8; ++n) {
          c[n] = value[idx(i + (n & 1), j + ((n >> 1) & 1), k + ((n >> 2) & 1))];
          inside += c[n] < 0.0f;
        }
        if (inside == 0 || inside == 8) continue;
        glm::vec3 sum(0.0f);
        int crossings = 0;
        for (const auto& e : kEdges) {
          const float a = c[e[0]], b = c[e[1]];
          if ((a < 0.0f) == (b < 0.0f)) continue;
          const glm::vec3 pa(e[0] & 1, (e[0] >> 1) & 1, (e[0] >> 2) & 1), pb(e[1] & 1, (e[1] >> 1) & 1, (e[1] >> 2) & 1);
          sum += pa + (pb - pa) * (a / (a - b));
          ++crossings;
        }
        cell_vertex[idx(i, j, k)] = static_cast<int32_t>(mesh.rest_positions_m.size());
        mesh.rest_positions_m.push_back(lo + (glm::vec3(i, j, k) + sum / static_cast<float>(crossings)) * h);
      }
  // One quad per sign-changing grid edge, joining the four cells around it.
  auto emit = [&](int32_t a, int32_t b, int32_t c, int32_t d) {
    if (a < 0 || b < 0 || c < 0 || d < 0) return;
    for (const auto& tri : {std::array<int32_t, 3>{a, b, c}, std::array<int32_t, 3>{a, c, d}}) {
      const glm::vec3 &p0 = mesh.rest_positions_m[tri[0]], &p1 = mesh.rest_positions_m[tri[1]],
                      &p2 = mesh.rest_positions_m[tri[2]];
      const glm::vec3 n = glm::cross(p1 - p0, p2 - p0);
      const glm::vec3 g = FieldGradient(prims, (p0 + p1 + p2) / 3.0f, h * 0.5f);
      if (glm::dot(n, g) >= 0.0f) {
        mesh.indices.insert(mesh.indices.end(), {uint32_t(tri[0]), uint32_t(tri[1]), uint32_t(tri[2])});
      } else {
        mesh.indices.insert(mesh.indices.end(), {uint32_t(tri[0]), uint32_t(tri[2]), uint32_t(tri[1])});
      }
    }
  };
  for (int k = 1; k + 1 < nz; ++k)
    for (int j = 1; j + 1 < ny; ++j)
      for (int i = 1; i + 1 < nx; ++i) {
        const bool in0 = value[idx(i, j, k)] < 0.0f;
        if (in0 != (value[idx(i + 1, j, k)] < 0.0f))  // x edge: cells around in y, z
          emit(cell_vertex[idx(i, j - 1, k - 1)], cell_vertex[idx(i, j, k - 1)], cell_vertex[idx(i, j, k)],
               cell_vertex[idx(i, j - 1, k)]);
        if (in0 != (value[idx(i, j + 1, k)] < 0.0f))  // y edge
          emit(cell_vertex[idx(i - 1, j, k - 1)], cell_vertex[idx(i, j, k - 1)], cell_vertex[idx(i, j, k)],
               cell_vertex[idx(i - 1, j, k)]);
        if (in0 != (value[idx(i, j, k + 1)] < 0.0f))  // z edge
          emit(cell_vertex[idx(i - 1, j - 1, k)], cell_vertex[idx(i, j - 1, k)], cell_vertex[idx(i, j, k)],
               cell_vertex[idx(i - 1, j, k)]);
      }

  // Normals from the field; skinning weights from distances to bones.
  const int nj = skeleton.JointCount();
  std::vector<std::vector<int>> children(nj);
  for (int j = 1; j < nj; ++j) children[skeleton.parents[j]].push_back(j);
  struct Bone {
    glm::vec3 a, b;
    int joint;
  };
  std::vector<Bone> bones;
  for (int j = 0; j < nj; ++j) {
    if (j == motion::kPelvis) {  // the pelvis owns the hip region and lower belly
      bones.push_back({P[j] + glm::vec3(-0.08f, 0, 0) * scale, P[j] + glm::vec3(0.08f, 0, 0) * scale, j});
      continue;
    }
    for (int c : children[j]) bones.push_back({P[j], P[c], j});
    if (children[j].empty()) {
      const glm::vec3 dir = glm::normalize(skeleton.rest_offsets_m[j]);
      const float len = (j == motion::kHead ? 0.18f : j == motion::kLeftFoot || j == motion::kRightFoot ? 0.06f : 0.10f) * scale;
      bones.push_back({P[j], P[j] + (j == motion::kHead ? glm::vec3(0, 1, 0) : dir) * len, j});
    }
  }
  const size_t nv = mesh.rest_positions_m.size();
  mesh.rest_normals.resize(nv);
  mesh.joints.resize(nv);
  mesh.weights.resize(nv);
  for (size_t v = 0; v < nv; ++v) {
    const glm::vec3& p = mesh.rest_positions_m[v];
    mesh.rest_normals[v] = FieldGradient(prims, p, h * 0.5f);
    std::vector<float> dist(nj, 1e9f);
    for (const Bone& b : bones) dist[b.joint] = std::min(dist[b.joint], SegmentDistance(p, b.a, b.b));
    const int nearest = static_cast<int>(std::min_element(dist.begin(), dist.end()) - dist.begin());
    // Only the nearest bone's joint and its hierarchy neighbours may pull a
    // vertex: no bleeding from the other leg or the torso into an arm.
    std::vector<std::pair<float, int>> cand;
    auto allow = [&](int j) {
      if (j >= 0) cand.push_back({dist[j], j});
    };
    allow(nearest);
    allow(skeleton.parents[nearest]);
    for (int c : children[nearest]) allow(c);
    std::sort(cand.begin(), cand.end());
    const float d0 = std::max(cand[0].first, 1e-4f);
    float total = 0.0f;
    std::array<float, kMaxInfluences> w{};
    std::array<uint8_t, kMaxInfluences> ji{};
    for (int k = 0; k < kMaxInfluences && k < static_cast<int>(cand.size()); ++k) {
      // Falls off fast once a bone is 1.5x farther than the nearest one.
      const float r = std::max(cand[k].first, 1e-4f) / d0;
      w[k] = std::pow(r, -8.0f);
      ji[k] = static_cast<uint8_t>(cand[k].second);
      total += w[k];
    }
    for (int k = 0; k < kMaxInfluences; ++k) w[k] /= total;
    mesh.joints[v] = ji;
    mesh.weights[v] = w;
  }
  mesh.topology_id = NewTopologyId();
  return mesh;
}

bool SkinningJob::Validate() const {
  if (!mesh) return false;
  const size_t nv = mesh->rest_positions_m.size(), nj = mesh->skeleton.names.size();
  return joint_rotations.size() == nj && joint_positions_m.size() == nj && rest_joint_positions_m.size() == nj &&
         out_positions_m.size() == nv && (out_normals.empty() || out_normals.size() == nv) &&
         (rest_offsets_m.empty() || rest_offsets_m.size() == nv);
}

bool SkinningJob::Run() const {
  if (!Validate()) return false;
  // Per joint: rotation matrix and translation of rest-space -> posed-space.
  constexpr int kMaxJoints = 64;
  const int nj = mesh->skeleton.JointCount();
  if (nj > kMaxJoints) return false;
  glm::mat3 rot[kMaxJoints];
  glm::vec3 shift[kMaxJoints];
  for (int j = 0; j < nj; ++j) {
    rot[j] = glm::mat3_cast(joint_rotations[j]);
    shift[j] = joint_positions_m[j] - rot[j] * rest_joint_positions_m[j];
  }
  const size_t nv = mesh->rest_positions_m.size();
  for (size_t v = 0; v < nv; ++v) {
    glm::vec3 rest = mesh->rest_positions_m[v];
    if (!rest_offsets_m.empty()) rest += rest_offsets_m[v];
    glm::mat3 m(0.0f);
    glm::vec3 t(0.0f);
    for (int k = 0; k < kMaxInfluences; ++k) {
      const float w = mesh->weights[v][k];
      if (w == 0.0f) continue;
      const int j = mesh->joints[v][k];
      m += w * rot[j];
      t += w * shift[j];
    }
    out_positions_m[v] = m * rest + t;
    if (!out_normals.empty()) {
      const glm::vec3 n = m * mesh->rest_normals[v];
      const float l = glm::length(n);
      out_normals[v] = l > 0.0f ? n / l : glm::vec3(0, 1, 0);
    }
  }
  return true;
}

SmplModel SmplModel::Load(const std::string& path) {
  const auto arrays = motion::ReadNpz(path);
  auto get = [&](const char* key, size_t dims) -> const motion::NpyArray& {
    auto it = arrays.find(key);
    if (it == arrays.end()) throw motion::FileError(path, std::string("SMPL model lacks the '") + key + "' array");
    if (it->second.shape.size() != dims)
      throw motion::FileError(path, std::string("SMPL array '") + key + "' must have " + std::to_string(dims) + " dimensions");
    for (double v : it->second.data)
      if (!std::isfinite(v)) throw motion::FileError(path, std::string("SMPL array '") + key + "' has non-finite values");
    return it->second;
  };
  const auto& vt = get("v_template", 2);
  const int64_t V = vt.shape[0];
  if (V < 4 || vt.shape[1] != 3) throw motion::FileError(path, "'v_template' must be V x 3");
  const auto& sd = get("shapedirs", 3);
  const auto& pd = get("posedirs", 3);
  const auto& jr = get("J_regressor", 2);
  const auto& w = get("weights", 2);
  const auto& kt = get("kintree_table", 2);
  const auto& f = get("f", 2);
  if (sd.shape[0] != V || sd.shape[1] != 3) throw motion::FileError(path, "'shapedirs' must be V x 3 x B");
  if (pd.shape[0] != V || pd.shape[1] != 3 || pd.shape[2] != 207) throw motion::FileError(path, "'posedirs' must be V x 3 x 207");
  if (jr.shape[0] != kCanonicalJointCount || jr.shape[1] != V) throw motion::FileError(path, "'J_regressor' must be 24 x V");
  if (w.shape[0] != V || w.shape[1] != kCanonicalJointCount) throw motion::FileError(path, "'weights' must be V x 24");
  if (kt.shape[0] != 2 || kt.shape[1] != kCanonicalJointCount) throw motion::FileError(path, "'kintree_table' must be 2 x 24");
  if (f.shape[1] != 3) throw motion::FileError(path, "'f' must be F x 3");
  SmplModel m;
  m.vertex_count = static_cast<int>(V);
  m.shape_count = static_cast<int>(sd.shape[2]);
  for (int64_t v = 0; v < V; ++v) m.v_template.emplace_back(vt.data[3 * v], vt.data[3 * v + 1], vt.data[3 * v + 2]);
  m.shapedirs.assign(sd.data.begin(), sd.data.end());
  m.posedirs.assign(pd.data.begin(), pd.data.end());
  m.j_regressor.assign(jr.data.begin(), jr.data.end());
  m.weights.assign(w.data.begin(), w.data.end());
  for (double v : f.data) {
    if (v < 0 || v >= V) throw motion::FileError(path, "'f' has a vertex index out of range");
    m.faces.push_back(static_cast<uint32_t>(v));
  }
  m.parents.resize(kCanonicalJointCount);
  for (int j = 0; j < kCanonicalJointCount; ++j) {
    const double p = kt.data[j];
    m.parents[j] = j == 0 ? -1 : static_cast<int>(p);
    if (j > 0 && m.parents[j] != motion::CanonicalParents()[j])
      throw motion::FileError(path, "'kintree_table' is not SMPL's 24-joint tree");
  }
  return m;
}

BodyMesh SmplModel::ShapedMesh(const std::vector<float>& betas) const {
  BodyMesh mesh;
  std::vector<glm::vec3> shaped = v_template;
  const int nb = std::min<int>(static_cast<int>(betas.size()), shape_count);
  for (int v = 0; v < vertex_count; ++v)
    for (int c = 0; c < 3; ++c)
      for (int b = 0; b < nb; ++b) shaped[v][c] += shapedirs[(static_cast<size_t>(v) * 3 + c) * shape_count + b] * betas[b];
  std::vector<glm::vec3> J(kCanonicalJointCount, glm::vec3(0.0f));
  for (int j = 0; j < kCanonicalJointCount; ++j)
    for (int v = 0; v < vertex_count; ++v) J[j] += j_regressor[static_cast<size_t>(j) * vertex_count + v] * shaped[v];
  mesh.skeleton = motion::CanonicalSkeleton();
  for (int j = 0; j < kCanonicalJointCount; ++j)
    mesh.skeleton.rest_offsets_m[j] = parents[j] < 0 ? J[j] : J[j] - J[parents[j]];
  mesh.rest_positions_m = shaped;
  mesh.indices = faces;
  mesh.joints.resize(vertex_count);
  mesh.weights.resize(vertex_count);
  for (int v = 0; v < vertex_count; ++v) {
    std::vector<std::pair<float, int>> w;
    for (int j = 0; j < kCanonicalJointCount; ++j) w.push_back({weights[static_cast<size_t>(v) * kCanonicalJointCount + j], j});
    std::partial_sort(w.begin(), w.begin() + kMaxInfluences, w.end(), std::greater<>());
    float total = 0.0f;
    for (int k = 0; k < kMaxInfluences; ++k) total += w[k].first;
    for (int k = 0; k < kMaxInfluences; ++k) {
      mesh.joints[v][k] = static_cast<uint8_t>(w[k].second);
      mesh.weights[v][k] = total > 0.0f ? w[k].first / total : (k == 0 ? 1.0f : 0.0f);
    }
  }
  // Smooth vertex normals from the faces.
  mesh.rest_normals.assign(vertex_count, glm::vec3(0.0f));
  for (size_t t = 0; t + 2 < faces.size(); t += 3) {
    const glm::vec3 n = glm::cross(shaped[faces[t + 1]] - shaped[faces[t]], shaped[faces[t + 2]] - shaped[faces[t]]);
    for (int k = 0; k < 3; ++k) mesh.rest_normals[faces[t + k]] += n;
  }
  for (glm::vec3& n : mesh.rest_normals) n = glm::length(n) > 0.0f ? glm::normalize(n) : glm::vec3(0, 1, 0);
  mesh.topology_id = NewTopologyId();
  return mesh;
}

void SmplModel::PoseOffsets(motion::Span<const glm::quat> local_rotations, std::vector<glm::vec3>& out) const {
  float feature[207];
  for (int j = 1; j < kCanonicalJointCount; ++j) {
    const glm::mat3 r = glm::mat3_cast(local_rotations[j]);
    for (int row = 0; row < 3; ++row)
      for (int col = 0; col < 3; ++col) feature[(j - 1) * 9 + row * 3 + col] = r[col][row] - (row == col ? 1.0f : 0.0f);
  }
  out.assign(vertex_count, glm::vec3(0.0f));
  for (int v = 0; v < vertex_count; ++v)
    for (int c = 0; c < 3; ++c) {
      const float* d = &posedirs[(static_cast<size_t>(v) * 3 + c) * 207];
      float s = 0.0f;
      for (int k = 0; k < 207; ++k) s += d[k] * feature[k];
      out[v][c] = s;
    }
}

}  // namespace ainb::renderer
