#include "motion/training_data.h"

#include <lzma.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>

#include "motion/byte_io.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/half.h"

namespace ainb::motion {
namespace {

constexpr char kMagic[8] = {'A', 'I', 'N', 'B', 'T', 'R', 'D', '1'};
constexpr uint32_t kVersion = 1;
constexpr size_t kHeaderBytes = 8 + 8 + 8;
constexpr int kQuatPlanes = kCanonicalJointCount * 4;

// The payload's reader: ByteReader plus the checks on floats.
struct Reader : ByteReader {
  float Finite(const char* field) {
    const float v = Get<float>();
    if (!std::isfinite(v)) throw FileError(what, std::string("non-finite ") + field);
    return v;
  }
  // x, y, z in this order (a function's arguments are evaluated in any order).
  glm::vec3 Vec3(const char* field) {
    glm::vec3 v;
    for (int k = 0; k < 3; ++k) v[k] = Finite(field);
    return v;
  }
};

std::string XzCompress(const std::string& payload, int preset, const std::string& path) {
  std::string out(lzma_stream_buffer_bound(payload.size()), '\0');
  size_t out_pos = 0;
  const lzma_ret r = lzma_easy_buffer_encode(static_cast<uint32_t>(preset), LZMA_CHECK_CRC64, nullptr,
                                             reinterpret_cast<const uint8_t*>(payload.data()), payload.size(),
                                             reinterpret_cast<uint8_t*>(out.data()), &out_pos, out.size());
  if (r != LZMA_OK) throw FileError(path, "xz compression failed (liblzma code " + std::to_string(static_cast<int>(r)) + ")");
  out.resize(out_pos);
  return out;
}

// Decodes exactly `expected` bytes from one xz stream (more, fewer or a
// damaged stream is an error).
std::string XzDecompress(const char* data, size_t size, uint64_t expected, const std::string& what) {
  lzma_stream s = LZMA_STREAM_INIT;
  if (lzma_stream_decoder(&s, uint64_t{512} << 20, 0) != LZMA_OK) throw FileError(what, "cannot start the xz decoder");
  std::string out(static_cast<size_t>(expected), '\0');
  s.next_in = reinterpret_cast<const uint8_t*>(data);
  s.avail_in = size;
  s.next_out = reinterpret_cast<uint8_t*>(out.data());
  s.avail_out = out.size();
  lzma_ret r = LZMA_OK;
  while (r == LZMA_OK && s.avail_out > 0) r = lzma_code(&s, LZMA_FINISH);
  const size_t produced = out.size() - s.avail_out;
  bool longer = false;
  if (r == LZMA_OK) {  // every declared byte is in: the stream must end now
    uint8_t spare = 0;
    s.next_out = &spare;
    s.avail_out = 1;
    r = lzma_code(&s, LZMA_FINISH);
    longer = s.avail_out == 0;
  }
  lzma_end(&s);
  if (longer) throw FileError(what, "training data holds more than the " + std::to_string(expected) + " bytes its header says");
  if (r != LZMA_STREAM_END) {
    const char* why = r == LZMA_MEMLIMIT_ERROR ? "needs too much memory to decompress"
                      : r == LZMA_FORMAT_ERROR  ? "is not an xz stream"
                      : r == LZMA_BUF_ERROR     ? "is truncated"
                                                : "is damaged (xz check failed)";
    throw FileError(what, std::string("training data ") + why);
  }
  if (produced != expected)
    throw FileError(what, "training data holds " + std::to_string(produced) + " bytes, its header says " + std::to_string(expected));
  return out;
}

}  // namespace

void WriteTrainingData(const std::string& path, const Dataset& d, int preset) {
  if (preset < 0 || preset > 9) throw FileError(path, "xz preset must be 0-9");
  ByteWriter w;
  w.Put(kVersion);
  const float fps = d.clips.empty() ? 30.0f : d.clips[0].clip.Fps();
  w.Put(fps);
  w.Put<uint32_t>(static_cast<uint32_t>(d.clips.size()));
  std::vector<uint16_t> plane;
  for (const DatasetClip& c : d.clips) {
    const Clip& clip = c.clip;
    if (clip.JointCount() != kCanonicalJointCount || clip.Fps() != fps)
      throw FileError(path, c.path + " is not on the canonical skeleton at " + std::to_string(fps) + " fps");
    w.Str(c.path);
    w.Str(c.dataset);
    w.Str(c.content);
    w.Str(c.style);
    const int frames = clip.FrameCount();
    w.Put<uint32_t>(static_cast<uint32_t>(frames));
    for (const glm::vec3& o : clip.GetSkeleton().rest_offsets_m) w.buf.append(reinterpret_cast<const char*>(&o), 12);
    for (int f = 0; f < frames; ++f) w.buf.append(reinterpret_cast<const char*>(&clip.RootTranslation(f)), 12);
    plane.resize(static_cast<size_t>(frames));
    for (int k = 0; k < kQuatPlanes; ++k) {
      const int joint = k / 4, comp = k % 4;
      for (int f = 0; f < frames; ++f) {
        const glm::quat& q = clip.Rotation(f, joint);
        plane[static_cast<size_t>(f)] = FloatToHalf(comp == 0 ? q.w : comp == 1 ? q.x : comp == 2 ? q.y : q.z);
      }
      w.buf.append(reinterpret_cast<const char*>(plane.data()), plane.size() * 2);
    }
  }
  const std::string xz = XzCompress(w.buf, preset, path);
  ByteWriter file;
  file.buf.assign(kMagic, 8);
  file.Put<uint64_t>(w.buf.size());
  file.Put<uint64_t>(xz.size());
  file.buf += xz;
  WriteFileAtomic(path, file.buf);
}

Dataset ParseTrainingData(const std::string& bytes, const std::string& what) {
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw FileError(what, "not an ainb training-data file (ainb train --export-windows writes them)");
  uint64_t payload_bytes, xz_bytes;
  std::memcpy(&payload_bytes, bytes.data() + 8, 8);
  std::memcpy(&xz_bytes, bytes.data() + 16, 8);
  if (xz_bytes != bytes.size() - kHeaderBytes)
    throw FileError(what, "training data is " + std::to_string(bytes.size() - kHeaderBytes) + " bytes after its header, which says " +
                              std::to_string(xz_bytes) + " (truncated or appended to)");
  if (payload_bytes > kTrainingDataMaxPayloadBytes || payload_bytes / kTrainingDataMaxRatio > xz_bytes)
    throw FileError(what, "declares " + std::to_string(payload_bytes) + " bytes of data in " + std::to_string(xz_bytes) +
                              " compressed (more than " + std::to_string(kTrainingDataMaxRatio) + "x or 8 GiB): refused");
  const std::string payload = XzDecompress(bytes.data() + kHeaderBytes, bytes.size() - kHeaderBytes, payload_bytes, what);
  Reader r{{payload, what}};
  if (const uint32_t v = r.Get<uint32_t>(); v != kVersion)
    throw FileError(what, "training data version " + std::to_string(v) + " (this ainb reads " + std::to_string(kVersion) + ")");
  const float fps = r.Finite("frame rate");
  if (fps <= 0.0f || fps > 1000.0f) throw FileError(what, "frame rate " + std::to_string(fps) + " outside (0, 1000]");
  const uint32_t count = r.Get<uint32_t>();
  Dataset d;
  d.root = what;
  std::vector<uint16_t> plane;
  for (uint32_t i = 0; i < count; ++i) {
    std::string path = r.Str(4096), dataset = r.Str(4096), content = r.Str(4096), style = r.Str(4096);
    const uint32_t frames = r.Get<uint32_t>();
    if (frames == 0) throw FileError(what, path + ": no frames");
    // Everything this clip still needs must be in the payload before any allocation.
    r.Need(uint64_t{kCanonicalJointCount} * 12 + uint64_t{frames} * (12 + 2 * kQuatPlanes));
    ClipData data;
    data.fps = fps;
    data.skeleton = CanonicalSkeleton();
    for (int j = 0; j < kCanonicalJointCount; ++j)
      data.skeleton.rest_offsets_m[j] = r.Vec3("offset");
    data.root_translation_m.resize(frames);
    for (glm::vec3& p : data.root_translation_m) p = r.Vec3("root translation");
    data.local_rotations.resize(static_cast<size_t>(frames) * kCanonicalJointCount);
    plane.resize(frames);
    for (int k = 0; k < kQuatPlanes; ++k) {
      std::memcpy(plane.data(), payload.data() + r.pos, size_t{frames} * 2);
      r.pos += size_t{frames} * 2;
      const int joint = k / 4, comp = k % 4;
      for (uint32_t f = 0; f < frames; ++f) {
        glm::quat& q = data.local_rotations[size_t{f} * kCanonicalJointCount + joint];
        const float v = HalfToFloat(plane[f]);
        (comp == 0 ? q.w : comp == 1 ? q.x : comp == 2 ? q.y : q.z) = v;
      }
    }
    for (glm::quat& q : data.local_rotations) {
      const float n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
      if (!std::isfinite(n) || n < 0.5f || n > 1.5f) throw FileError(what, path + ": a rotation is not a unit quaternion");
      q = q / n;
    }
    Clip clip = Clip::Create(std::move(data), what + ": " + path);
    const std::optional<Gait> gait = GaitForContent(content);
    const Split split = SplitForClip(dataset, style, TakeNumber(path));
    d.clips.push_back(DatasetClip{std::move(path), std::move(dataset), std::move(content), std::move(style), gait, split,
                                  std::move(clip)});
  }
  if (r.pos != payload.size()) throw FileError(what, "training data has " + std::to_string(payload.size() - r.pos) + " bytes after its last clip");
  return d;
}

Dataset ReadTrainingData(const std::string& path) { return ParseTrainingData(ReadFileBytes(path), path); }

bool IsTrainingDataFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  return in.read(magic, 8) && std::memcmp(magic, kMagic, 8) == 0;
}

}  // namespace ainb::motion
