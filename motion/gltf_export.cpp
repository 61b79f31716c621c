#include "motion/gltf_export.h"

#include <cstring>
#include <sstream>

#include <tiny_gltf.h>

#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/kinematics.h"

namespace ainb::motion {
namespace {

// Appends raw bytes to the single buffer as a new view (4-byte aligned).
int AddView(tinygltf::Model& m, const void* bytes, size_t size, int target) {
  tinygltf::Buffer& buf = m.buffers[0];
  while (buf.data.size() % 4) buf.data.push_back(0);
  const size_t offset = buf.data.size();
  buf.data.resize(offset + size);
  std::memcpy(buf.data.data() + offset, bytes, size);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = size;
  view.target = target;
  m.bufferViews.push_back(view);
  return static_cast<int>(m.bufferViews.size()) - 1;
}

// Appends raw floats to the single buffer as a new view + accessor.
int AddAccessor(tinygltf::Model& m, const std::vector<float>& values, int type, int components, bool min_max,
                int target = 0) {
  tinygltf::Accessor acc;
  acc.bufferView = AddView(m, values.data(), values.size() * sizeof(float), target);
  acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  acc.count = values.size() / components;
  acc.type = type;
  if (min_max) {
    acc.minValues.assign(components, 1e300);
    acc.maxValues.assign(components, -1e300);
    for (size_t i = 0; i < values.size(); ++i) {
      acc.minValues[i % components] = std::min(acc.minValues[i % components], static_cast<double>(values[i]));
      acc.maxValues[i % components] = std::max(acc.maxValues[i % components], static_cast<double>(values[i]));
    }
  }
  m.accessors.push_back(acc);
  return static_cast<int>(m.accessors.size()) - 1;
}

void CheckMesh(const GltfSkinnedMesh& mesh, const Skeleton& skel) {
  const size_t n = mesh.positions_m.size();
  if (mesh.skeleton.names != skel.names || mesh.skeleton.parents != skel.parents)
    throw Error("glb export: the body mesh is bound to a different skeleton");
  if (n == 0 || mesh.indices.empty() || mesh.indices.size() % 3)
    throw Error("glb export: the body mesh has no triangles");
  if (mesh.normals.size() != n || mesh.joints.size() != n || mesh.weights.size() != n)
    throw Error("glb export: the body mesh's per-vertex arrays differ in length");
  for (uint32_t i : mesh.indices)
    if (i >= n) throw Error("glb export: a body mesh index is out of range");
  for (const auto& js : mesh.joints)
    for (uint8_t j : js)
      if (j >= skel.JointCount()) throw Error("glb export: a body mesh joint index is out of range");
}

// The skinned body: a root node beside the skeleton (glTF wants skinned
// mesh nodes untransformed and outside the joint hierarchy).
void AddSkinnedMesh(tinygltf::Model& m, const GltfSkinnedMesh& mesh, tinygltf::Scene& scene) {
  const int n = mesh.skeleton.JointCount();
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = AddAccessor(m, FlattenPoints(mesh.positions_m), TINYGLTF_TYPE_VEC3, 3, true,
                                            TINYGLTF_TARGET_ARRAY_BUFFER);
  prim.attributes["NORMAL"] = AddAccessor(m, FlattenPoints(mesh.normals), TINYGLTF_TYPE_VEC3, 3, false,
                                          TINYGLTF_TARGET_ARRAY_BUFFER);
  // Unused influence slots: weight 0 and a joint index not used elsewhere
  // in the vertex would be ideal; glTF only requires the weights to sum to
  // 1, and zero-weight slots point at joint 0.
  std::vector<uint8_t> joints(mesh.joints.size() * 4);
  std::vector<float> weights(mesh.weights.size() * 4);
  for (size_t v = 0; v < mesh.joints.size(); ++v) {
    float sum = 0.0f;
    for (int k = 0; k < 4; ++k) sum += mesh.weights[v][k];
    for (int k = 0; k < 4; ++k) {
      const float w = sum > 0.0f ? mesh.weights[v][k] / sum : (k == 0 ? 1.0f : 0.0f);
      weights[4 * v + k] = w;
      joints[4 * v + k] = w > 0.0f ? mesh.joints[v][k] : 0;
    }
  }
  tinygltf::Accessor ja;
  ja.bufferView = AddView(m, joints.data(), joints.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
  ja.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  ja.count = mesh.joints.size();
  ja.type = TINYGLTF_TYPE_VEC4;
  m.accessors.push_back(ja);
  prim.attributes["JOINTS_0"] = static_cast<int>(m.accessors.size()) - 1;
  prim.attributes["WEIGHTS_0"] = AddAccessor(m, weights, TINYGLTF_TYPE_VEC4, 4, false, TINYGLTF_TARGET_ARRAY_BUFFER);
  tinygltf::Accessor ia;
  ia.bufferView = AddView(m, mesh.indices.data(), mesh.indices.size() * sizeof(uint32_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  ia.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
  ia.count = mesh.indices.size();
  ia.type = TINYGLTF_TYPE_SCALAR;
  m.accessors.push_back(ia);
  prim.indices = static_cast<int>(m.accessors.size()) - 1;
  tinygltf::Material mat;
  mat.name = "body";
  mat.pbrMetallicRoughness.baseColorFactor = {0.80, 0.72, 0.62, 1.0};
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 0.7;
  m.materials.push_back(mat);
  prim.material = static_cast<int>(m.materials.size()) - 1;
  tinygltf::Mesh gm;
  gm.name = "body";
  gm.primitives.push_back(prim);
  m.meshes.push_back(gm);

  // Inverse bind matrices: translate by minus each joint's rest position.
  std::vector<float> ibm(static_cast<size_t>(n) * 16, 0.0f);
  std::vector<glm::vec3> rest(n);
  for (int j = 0; j < n; ++j) {
    const int p = mesh.skeleton.parents[j];
    rest[j] = (p < 0 ? glm::vec3(0.0f) : rest[p]) + mesh.skeleton.rest_offsets_m[j];
    float* M = ibm.data() + 16 * j;  // column-major
    M[0] = M[5] = M[10] = M[15] = 1.0f;
    M[12] = -rest[j].x;
    M[13] = -rest[j].y;
    M[14] = -rest[j].z;
  }
  tinygltf::Skin skin;
  skin.name = "body_skin";
  skin.inverseBindMatrices = AddAccessor(m, ibm, TINYGLTF_TYPE_MAT4, 16, false);
  skin.skeleton = 0;
  for (int j = 0; j < n; ++j) skin.joints.push_back(j);
  m.skins.push_back(skin);
  tinygltf::Node body;
  body.name = "body";
  body.mesh = static_cast<int>(m.meshes.size()) - 1;
  body.skin = static_cast<int>(m.skins.size()) - 1;
  m.nodes.push_back(body);
  scene.nodes.push_back(static_cast<int>(m.nodes.size()) - 1);
}

}  // namespace

std::string WriteGlb(const std::vector<GltfAnimation>& animations, const GltfExportOptions& options) {
  if (animations.empty() || !animations[0].clip) throw Error("glb export: nothing to write");
  const Skeleton& skel = animations[0].clip->GetSkeleton();
  for (const GltfAnimation& a : animations)
    if (!a.clip || a.clip->GetSkeleton().names != skel.names || a.clip->GetSkeleton().parents != skel.parents)
      throw Error("glb export: animation '" + a.name + "' is on a different skeleton");

  if (options.mesh) CheckMesh(*options.mesh, skel);
  // With a body, the joints take its skeleton's offsets (it is bound to them).
  const Skeleton& node_skel = options.mesh ? options.mesh->skeleton : skel;
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "AinB Studio";
  m.buffers.resize(1);
  const int n = skel.JointCount();
  const Clip& first = *animations[0].clip;
  for (int j = 0; j < n; ++j) {
    tinygltf::Node node;
    node.name = skel.names[j];
    const glm::vec3 t = j == 0 ? first.RootTranslation(0) : node_skel.rest_offsets_m[j];
    node.translation = {t.x, t.y, t.z};
    const glm::quat q = first.Rotation(0, j);
    node.rotation = {q.x, q.y, q.z, q.w};
    m.nodes.push_back(node);
  }
  for (int j = 1; j < n; ++j) m.nodes[skel.parents[j]].children.push_back(j);
  tinygltf::Scene scene;
  scene.name = "AinB Studio export";
  scene.nodes.push_back(0);
  if (options.mesh) AddSkinnedMesh(m, *options.mesh, scene);
  m.scenes.push_back(scene);
  m.defaultScene = 0;

  for (const GltfAnimation& a : animations) {
    const Clip& c = *a.clip;
    std::vector<float> times(c.FrameCount());
    for (int f = 0; f < c.FrameCount(); ++f) times[f] = f / c.Fps();
    const int time_acc = AddAccessor(m, times, TINYGLTF_TYPE_SCALAR, 1, true);
    tinygltf::Animation anim;
    anim.name = a.name;
    auto add_channel = [&](int node, const char* path, const std::vector<float>& values, int type, int comps) {
      tinygltf::AnimationSampler s;
      s.input = time_acc;
      s.output = AddAccessor(m, values, type, comps, false);
      s.interpolation = "LINEAR";
      anim.samplers.push_back(s);
      tinygltf::AnimationChannel ch;
      ch.sampler = static_cast<int>(anim.samplers.size()) - 1;
      ch.target_node = node;
      ch.target_path = path;
      anim.channels.push_back(ch);
    };
    std::vector<float> root(static_cast<size_t>(c.FrameCount()) * 3);
    for (int f = 0; f < c.FrameCount(); ++f) {
      const glm::vec3 t = c.RootTranslation(f);
      root[3 * f] = t.x;
      root[3 * f + 1] = t.y;
      root[3 * f + 2] = t.z;
    }
    add_channel(0, "translation", root, TINYGLTF_TYPE_VEC3, 3);
    for (int j = 0; j < n; ++j) {
      std::vector<float> rot(static_cast<size_t>(c.FrameCount()) * 4);
      glm::quat prev(1, 0, 0, 0);
      for (int f = 0; f < c.FrameCount(); ++f) {
        glm::quat q = c.Rotation(f, j);
        if (f > 0 && glm::dot(q, prev) < 0.0f) q = -q;  // keep one hemisphere for smooth LINEAR
        prev = q;
        rot[4 * f] = q.x;
        rot[4 * f + 1] = q.y;
        rot[4 * f + 2] = q.z;
        rot[4 * f + 3] = q.w;
      }
      add_channel(j, "rotation", rot, TINYGLTF_TYPE_VEC4, 4);
    }
    // The frame rate always travels in extras (the key times carry it too).
    tinygltf::Value::Object extras;
    extras["fps"] = tinygltf::Value(static_cast<double>(c.Fps()));
    if (!a.segments.empty()) {
      tinygltf::Value::Array segs;
      for (const auto& s : a.segments) {
        tinygltf::Value::Object o;
        o["name"] = tinygltf::Value(std::string(SegmentName(s.kind)));
        o["first"] = tinygltf::Value(s.first);
        o["count"] = tinygltf::Value(s.count);
        segs.emplace_back(o);
      }
      extras["segments"] = tinygltf::Value(segs);
    }
    anim.extras = tinygltf::Value(extras);
    m.animations.push_back(anim);
  }
  m.buffers[0].data.resize((m.buffers[0].data.size() + 3) / 4 * 4, 0);

  tinygltf::TinyGLTF writer;
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&m, out, false, true)) throw Error("glb export: tinygltf failed to serialise");
  return out.str();
}

void WriteGlbFile(const std::string& path, const std::vector<GltfAnimation>& animations,
                  const GltfExportOptions& options) {
  WriteFileAtomic(path, WriteGlb(animations, options));
}

}  // namespace ainb::motion
