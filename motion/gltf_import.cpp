#include "motion/gltf_import.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <tiny_gltf.h>

#include "motion/error.h"
#include "motion/file_util.h"

namespace ainb::motion {
namespace {

constexpr size_t kMaxJsonDepth = 256;  // the tool's own files nest 8 deep

// External buffers and images of a .gltf: regular files only, at most
// kMaxGltfExternalFileBytes each (a uri naming /dev/zero or a huge file is an
// error, not a hang or a memory bomb); paths are taken as written, never
// shell-expanded (tinygltf's default expands `~` and `$VAR` with wordexp).
constexpr uint64_t kMaxGltfExternalFileBytes = uint64_t{1} << 30;

bool ReadBoundedFile(std::vector<unsigned char>* out, std::string* err, const std::string& file, void*) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    if (err) *err += "external file '" + file + "' is missing or not a regular file";
    return false;
  }
  const uint64_t size = std::filesystem::file_size(file, ec);
  if (ec || size > kMaxGltfExternalFileBytes) {
    if (err) *err += "external file '" + file + "' is larger than 1 GiB";
    return false;
  }
  std::ifstream in(file, std::ios::binary);
  out->resize(static_cast<size_t>(size));
  if (!in.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(size))) {
    if (err) *err += "cannot read external file '" + file + "'";
    return false;
  }
  return true;
}

bool FileExistsAsWritten(const std::string& file, void*) {
  std::error_code ec;
  return std::filesystem::exists(file, ec);
}

std::string PathAsWritten(const std::string& path, void*) { return path; }

// Float data of an accessor (tightly packed or strided); throws on misuse.
std::vector<float> ReadFloats(const tinygltf::Model& m, int accessor_index, int components, const std::string& path) {
  if (accessor_index < 0 || accessor_index >= static_cast<int>(m.accessors.size()))
    throw FileError(path, "animation refers to a missing accessor");
  const tinygltf::Accessor& a = m.accessors[accessor_index];
  if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || a.bufferView < 0 ||
      a.bufferView >= static_cast<int>(m.bufferViews.size()))
    throw FileError(path, "animation accessor is not float data in a buffer view");
  const tinygltf::BufferView& v = m.bufferViews[a.bufferView];
  if (v.buffer < 0 || v.buffer >= static_cast<int>(m.buffers.size())) throw FileError(path, "buffer view without a buffer");
  const auto& data = m.buffers[v.buffer].data;
  const size_t stride = v.byteStride ? v.byteStride : components * sizeof(float);
  const size_t start = v.byteOffset + a.byteOffset;
  if (a.count == 0 || start + (a.count - 1) * stride + components * sizeof(float) > data.size())
    throw FileError(path, "accessor runs past its buffer");
  std::vector<float> out(a.count * components);
  for (size_t i = 0; i < a.count; ++i) std::memcpy(&out[i * components], &data[start + i * stride], components * sizeof(float));
  for (float f : out)
    if (!std::isfinite(f)) throw FileError(path, "animation data contains NaN or infinity");
  return out;
}

// The deepest nesting of arrays and objects in JSON text (strings skipped),
// so that a hostile file is refused before the recursive parser sees it.
size_t JsonDepth(const char* p, size_t n) {
  size_t depth = 0, deepest = 0;
  bool in_string = false;
  for (size_t i = 0; i < n; ++i) {
    const char c = p[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

// The JSON text of a .gltf (the whole file) or a .glb (its first chunk).
std::pair<const char*, size_t> JsonText(const std::string& bytes, bool binary) {
  if (!binary) return {bytes.data(), bytes.size()};
  if (bytes.size() < 20) return {bytes.data(), 0};
  uint32_t chunk = 0;
  std::memcpy(&chunk, bytes.data() + 12, 4);
  return {bytes.data() + 20, std::min<size_t>(chunk, bytes.size() - 20)};
}

}  // namespace

std::vector<ImportedAnimation> ReadGltfAnimations(const std::string& path) { return ParseGltfAnimations(ReadFileBytes(path), path); }

std::vector<ImportedAnimation> ParseGltfAnimations(const std::string& bytes, const std::string& path) {
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks({&FileExistsAsWritten, &PathAsWritten, &ReadBoundedFile, &tinygltf::WriteWholeFile, nullptr});
  tinygltf::Model m;
  std::string err, warn;
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  const auto [json, json_size] = JsonText(bytes, binary);
  if (JsonDepth(json, json_size) > kMaxJsonDepth)
    throw FileError(path, "glTF JSON nests deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  const bool ok = binary ? loader.LoadBinaryFromMemory(&m, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                                       static_cast<unsigned>(bytes.size()))
                         : loader.LoadASCIIFromString(&m, &err, &warn, bytes.data(), static_cast<unsigned>(bytes.size()),
                                                      std::filesystem::path(path).parent_path().string());
  if (!ok) throw FileError(path, "not a readable glTF file (" + (err.empty() ? std::string("unknown error") : err.substr(0, 200)) + ")");

  const Skeleton& canon = CanonicalSkeleton();
  std::vector<int> node_of(kCanonicalJointCount, -1);
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    const int j = canon.Find(m.nodes[i].name);
    if (j >= 0 && node_of[j] < 0) node_of[j] = static_cast<int>(i);
  }
  for (int j = 0; j < kCanonicalJointCount; ++j)
    if (node_of[j] < 0) throw FileError(path, "glTF lacks the canonical joint node '" + canon.names[j] + "'");
  Skeleton skel = canon;
  for (int j = 0; j < kCanonicalJointCount; ++j) {
    const auto& t = m.nodes[node_of[j]].translation;
    if (t.size() == 3) skel.rest_offsets_m[j] = glm::vec3(t[0], t[1], t[2]);
  }
  if (m.animations.empty()) throw FileError(path, "glTF has no animation");

  std::vector<ImportedAnimation> out;
  for (const tinygltf::Animation& anim : m.animations) {
    float fps = 30.0f;
    std::vector<GltfAnimation::Segment> segments;
    if (anim.extras.IsObject()) {
      if (anim.extras.Has("fps") && anim.extras.Get("fps").IsNumber()) fps = static_cast<float>(anim.extras.Get("fps").GetNumberAsDouble());
      if (anim.extras.Has("segments") && anim.extras.Get("segments").IsArray()) {
        const auto& arr = anim.extras.Get("segments");
        for (size_t i = 0; i < arr.ArrayLen(); ++i) {
          const auto& s = arr.Get(static_cast<int>(i));
          if (!s.IsObject() || !s.Get("name").IsString()) continue;
          segments.push_back({SegmentKindNamed(s.Get("name").Get<std::string>()), s.Get("first").GetNumberAsInt(), s.Get("count").GetNumberAsInt()});
        }
      }
    }
    if (!(fps > 0.0f) || fps > 1000.0f) throw FileError(path, "animation '" + anim.name + "' has a bad fps");
    const bool fps_given = anim.extras.IsObject() && anim.extras.Has("fps");
    int frames = -1;
    std::vector<float> key_times;
    ClipData d;
    d.fps = fps;
    d.skeleton = skel;
    std::vector<std::vector<float>> rot(kCanonicalJointCount);
    std::vector<float> root;
    for (const tinygltf::AnimationChannel& ch : anim.channels) {
      int j = -1;
      for (int k = 0; k < kCanonicalJointCount; ++k)
        if (node_of[k] == ch.target_node) j = k;
      if (j < 0 || ch.sampler < 0 || ch.sampler >= static_cast<int>(anim.samplers.size())) continue;
      const tinygltf::AnimationSampler& s = anim.samplers[ch.sampler];
      const std::vector<float> times = ReadFloats(m, s.input, 1, path);
      if (frames < 0) frames = static_cast<int>(times.size()), key_times = times;
      if (static_cast<int>(times.size()) != frames)
        throw FileError(path, "animation '" + anim.name + "' mixes channels of different lengths (resample it first)");
      std::vector<float>* target = ch.target_path == "rotation" ? &rot[j] : (ch.target_path == "translation" && j == 0) ? &root : nullptr;
      if (!target) continue;
      const int width = target == &root ? 3 : 4;
      *target = ReadFloats(m, s.output, width, path);
      if (target->size() != static_cast<size_t>(frames) * width)
        throw FileError(path, "animation '" + anim.name + "': a sampler has " + std::to_string(target->size() / width) +
                                  " output keys for " + std::to_string(frames) + " input times");
    }
    if (frames <= 0) throw FileError(path, "animation '" + anim.name + "' animates no canonical joint");
    // Without an fps in extras the key times give it; they must be uniform.
    if (frames >= 2) {
      const double step = (static_cast<double>(key_times.back()) - key_times.front()) / (frames - 1);
      if (!(step > 0.0)) throw FileError(path, "animation '" + anim.name + "': key times do not increase");
      for (int f = 1; f < frames; ++f)
        if (std::fabs((key_times[f] - key_times[f - 1]) - step) > 0.01 * step + 1e-6)
          throw FileError(path, "animation '" + anim.name + "': key times are not evenly spaced (resample it first)");
      if (!fps_given) d.fps = fps = static_cast<float>(1.0 / step);
      if (!(fps > 0.0f) || fps > 1000.0f) throw FileError(path, "animation '" + anim.name + "' has a bad frame rate");
    }
    d.root_translation_m.resize(frames);
    d.local_rotations.resize(static_cast<size_t>(frames) * kCanonicalJointCount);
    for (int f = 0; f < frames; ++f) {
      d.root_translation_m[f] = root.empty() ? skel.rest_offsets_m[0] : glm::vec3(root[3 * f], root[3 * f + 1], root[3 * f + 2]);
      for (int j = 0; j < kCanonicalJointCount; ++j) {
        glm::quat q(1, 0, 0, 0);
        if (!rot[j].empty()) q = glm::quat(rot[j][4 * f + 3], rot[j][4 * f], rot[j][4 * f + 1], rot[j][4 * f + 2]);
        else if (m.nodes[node_of[j]].rotation.size() == 4) {
          const auto& r = m.nodes[node_of[j]].rotation;
          q = glm::quat(static_cast<float>(r[3]), static_cast<float>(r[0]), static_cast<float>(r[1]), static_cast<float>(r[2]));
        }
        d.local_rotations[static_cast<size_t>(f) * kCanonicalJointCount + j] = q;
      }
    }
    out.push_back({anim.name, Clip::Create(std::move(d), path + " (" + anim.name + ")"), segments});
  }
  return out;
}

}  // namespace ainb::motion
