#include "motion/gltf_export.h"

#include <cstring>
#include <sstream>

#include <tiny_gltf.h>

#include "motion/error.h"
#include "motion/file_util.h"

namespace ainb::motion {
namespace {

// Appends raw floats to the single buffer as a new view + accessor.
int AddAccessor(tinygltf::Model& m, const std::vector<float>& values, int type, int components, bool min_max) {
  tinygltf::Buffer& buf = m.buffers[0];
  while (buf.data.size() % 4) buf.data.push_back(0);
  const size_t offset = buf.data.size();
  buf.data.resize(offset + values.size() * sizeof(float));
  std::memcpy(buf.data.data() + offset, values.data(), values.size() * sizeof(float));
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = values.size() * sizeof(float);
  m.bufferViews.push_back(view);
  tinygltf::Accessor acc;
  acc.bufferView = static_cast<int>(m.bufferViews.size()) - 1;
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

}  // namespace

std::string WriteGlb(const std::vector<GltfAnimation>& animations) {
  if (animations.empty() || !animations[0].clip) throw Error("glb export: nothing to write");
  const Skeleton& skel = animations[0].clip->GetSkeleton();
  for (const GltfAnimation& a : animations)
    if (!a.clip || a.clip->GetSkeleton().names != skel.names || a.clip->GetSkeleton().parents != skel.parents)
      throw Error("glb export: animation '" + a.name + "' is on a different skeleton");

  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "AinB Studio";
  m.buffers.resize(1);
  const int n = skel.JointCount();
  const Clip& first = *animations[0].clip;
  for (int j = 0; j < n; ++j) {
    tinygltf::Node node;
    node.name = skel.names[j];
    const glm::vec3 t = j == 0 ? first.RootTranslation(0) : skel.rest_offsets_m[j];
    node.translation = {t.x, t.y, t.z};
    const glm::quat q = first.Rotation(0, j);
    node.rotation = {q.x, q.y, q.z, q.w};
    m.nodes.push_back(node);
  }
  for (int j = 1; j < n; ++j) m.nodes[skel.parents[j]].children.push_back(j);
  tinygltf::Scene scene;
  scene.name = "AinB Studio export";
  scene.nodes.push_back(0);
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
    if (!a.segments.empty()) {
      tinygltf::Value::Array segs;
      for (const auto& s : a.segments) {
        tinygltf::Value::Object o;
        o["name"] = tinygltf::Value(s.name);
        o["first"] = tinygltf::Value(s.first);
        o["count"] = tinygltf::Value(s.count);
        segs.emplace_back(o);
      }
      tinygltf::Value::Object extras;
      extras["segments"] = tinygltf::Value(segs);
      extras["fps"] = tinygltf::Value(static_cast<double>(c.Fps()));
      anim.extras = tinygltf::Value(extras);
    }
    m.animations.push_back(anim);
  }
  m.buffers[0].data.resize((m.buffers[0].data.size() + 3) / 4 * 4, 0);

  tinygltf::TinyGLTF writer;
  std::ostringstream out;
  if (!writer.WriteGltfSceneToStream(&m, out, false, true)) throw Error("glb export: tinygltf failed to serialise");
  return out.str();
}

void WriteGlbFile(const std::string& path, const std::vector<GltfAnimation>& animations) {
  WriteFileAtomic(path, WriteGlb(animations));
}

}  // namespace ainb::motion
