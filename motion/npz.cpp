#include "motion/npz.h"

#include <cmath>
#include <cstring>

#include <zip.h>

#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"

namespace ainb::motion {
namespace {

// Caps on what one small file may make this reader allocate: a member is
// read whole, then decoded to doubles, so both its bytes and its value count
// are bounded (512 MiB of doubles at most, far above any real AMASS file).
constexpr uint64_t kMaxMemberBytes = 512ull << 20;
constexpr int64_t kMaxValues = static_cast<int64_t>(kMaxMemberBytes / sizeof(double));

// Finds `'key':` in a numpy header dict and returns the text after it.
std::string_view AfterKey(std::string_view header, std::string_view key, const std::string& what) {
  const std::string quoted1 = "'" + std::string(key) + "'", quoted2 = "\"" + std::string(key) + "\"";
  size_t p = header.find(quoted1);
  size_t len = quoted1.size();
  if (p == std::string_view::npos) {
    p = header.find(quoted2);
    len = quoted2.size();
  }
  if (p == std::string_view::npos) throw Error(what + ": npy header lacks '" + std::string(key) + "'");
  std::string_view rest = header.substr(p + len);
  size_t i = 0;
  while (i < rest.size() && (rest[i] == ' ' || rest[i] == ':')) ++i;
  return rest.substr(i);
}

template <typename T>
T Load(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

}  // namespace

int64_t NpyArray::Count() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

NpyArray ParseNpy(std::string_view b, const std::string& what) {
  if (b.size() < 10 || std::memcmp(b.data(), "\x93NUMPY", 6) != 0) throw Error(what + ": not a .npy array (bad magic)");
  const int major = static_cast<unsigned char>(b[6]);
  size_t header_len, header_start;
  if (major == 1) {
    header_len = static_cast<unsigned char>(b[8]) | (static_cast<unsigned char>(b[9]) << 8);
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (b.size() < 12) throw Error(what + ": truncated npy header");
    header_len = Load<uint32_t>(b.data() + 8);
    header_start = 12;
  } else {
    throw Error(what + ": unsupported npy version " + std::to_string(major));
  }
  if (header_len > b.size() - header_start) throw Error(what + ": truncated npy header");
  const std::string_view header = b.substr(header_start, header_len);
  NpyArray a;
  {
    std::string_view d = AfterKey(header, "descr", what);
    if (d.empty() || (d[0] != '\'' && d[0] != '"')) throw Error(what + ": npy 'descr' is not a simple dtype string");
    const size_t end = d.find(d[0], 1);
    if (end == std::string_view::npos) throw Error(what + ": malformed npy 'descr'");
    a.dtype = std::string(d.substr(1, end - 1));
  }
  {
    std::string_view f = AfterKey(header, "fortran_order", what);
    if (f.substr(0, 4) == "True") throw Error(what + ": fortran_order arrays are not supported (save with C order)");
    if (f.substr(0, 5) != "False") throw Error(what + ": malformed npy 'fortran_order'");
  }
  {
    std::string_view s = AfterKey(header, "shape", what);
    if (s.empty() || s[0] != '(') throw Error(what + ": malformed npy 'shape'");
    const size_t end = s.find(')');
    if (end == std::string_view::npos) throw Error(what + ": malformed npy 'shape'");
    std::string_view inner = s.substr(1, end - 1);
    size_t i = 0;
    while (i < inner.size()) {
      while (i < inner.size() && (inner[i] == ' ' || inner[i] == ',')) ++i;
      if (i >= inner.size()) break;
      int64_t v = 0;
      size_t digits = 0;
      while (i < inner.size() && inner[i] >= '0' && inner[i] <= '9') {
        if (v > (int64_t{1} << 40)) throw Error(what + ": npy shape is too large");
        v = v * 10 + (inner[i] - '0');
        ++i;
        ++digits;
      }
      if (digits == 0) throw Error(what + ": malformed npy 'shape'");
      a.shape.push_back(v);
      if (a.shape.size() > 8) throw Error(what + ": npy array has too many dimensions");
    }
  }
  size_t item;
  const std::string& t = a.dtype;
  if (t == "<f8" || t == "<i8" || t == "<u8") item = 8;
  else if (t == "<f4" || t == "<i4" || t == "<u4") item = 4;
  else if (t == "|u1" || t == "|b1" || t == "|i1") item = 1;
  else throw Error(what + ": unsupported npy dtype '" + t + "' (need little-endian float or int)");
  int64_t count = 1;
  for (int64_t d : a.shape) {
    if (d != 0 && count > kMaxValues / d)
      throw Error(what + ": npy array has more than " + std::to_string(kMaxValues) + " values (a cap of this reader)");
    count *= d;
  }
  const size_t data_start = header_start + header_len;
  const size_t have = b.size() - data_start;
  if (static_cast<uint64_t>(count) * item != have)
    throw Error(what + ": npy data is " + std::to_string(have) + " bytes but shape and dtype need " +
                std::to_string(static_cast<uint64_t>(count) * item));
  a.data.resize(static_cast<size_t>(count));
  const char* p = b.data() + data_start;
  for (int64_t i = 0; i < count; ++i, p += item) {
    double v;
    if (t == "<f8") v = Load<double>(p);
    else if (t == "<f4") v = Load<float>(p);
    else if (t == "<i8") v = static_cast<double>(Load<int64_t>(p));
    else if (t == "<u8") v = static_cast<double>(Load<uint64_t>(p));
    else if (t == "<i4") v = Load<int32_t>(p);
    else if (t == "<u4") v = Load<uint32_t>(p);
    else if (t == "|i1") v = static_cast<int8_t>(*p);
    else v = static_cast<unsigned char>(*p);
    a.data[static_cast<size_t>(i)] = v;
  }
  return a;
}

std::string WriteNpy(const std::vector<int64_t>& shape, const std::vector<double>& data, bool float32) {
  std::string shape_s = "(";
  for (size_t i = 0; i < shape.size(); ++i) shape_s += std::to_string(shape[i]) + (shape.size() == 1 || i + 1 < shape.size() ? "," : "");
  shape_s += ")";
  std::string header = std::string("{'descr': '") + (float32 ? "<f4" : "<f8") + "', 'fortran_order': False, 'shape': " + shape_s + ", }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>((header.size() >> 8) & 0xff);
  out += header;
  for (double v : data) {
    if (float32) {
      float f = static_cast<float>(v);
      out.append(reinterpret_cast<const char*>(&f), 4);
    } else {
      out.append(reinterpret_cast<const char*>(&v), 8);
    }
  }
  return out;
}

std::map<std::string, NpyArray> ParseNpz(std::string_view bytes, const std::string& what) {
  zip_error_t zerr;
  zip_error_init(&zerr);
  zip_source_t* src = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &zerr);
  if (!src) throw Error(what + ": cannot read zip data");
  zip_t* za = zip_open_from_source(src, ZIP_RDONLY, &zerr);
  if (!za) {
    zip_source_free(src);
    const std::string why = zip_error_strerror(&zerr);
    zip_error_fini(&zerr);
    throw Error(what + ": not a valid .npz (zip) file (" + why + ")");
  }
  zip_error_fini(&zerr);
  std::map<std::string, NpyArray> out;
  try {
    const zip_int64_t n = zip_get_num_entries(za, 0);
    for (zip_int64_t i = 0; i < n; ++i) {
      zip_stat_t st;
      if (zip_stat_index(za, i, 0, &st) != 0 || !(st.valid & ZIP_STAT_SIZE) || !(st.valid & ZIP_STAT_NAME))
        throw Error(what + ": unreadable zip entry " + std::to_string(i));
      std::string name = st.name;
      if (name.size() < 4 || name.compare(name.size() - 4, 4, ".npy") != 0) continue;
      if (st.size > kMaxMemberBytes) throw Error(what + ": member " + name + " inflates to " + std::to_string(st.size) + " bytes, more than " +
                                                   std::to_string(kMaxMemberBytes) + " (a cap of this reader)");
      zip_file_t* zf = zip_fopen_index(za, i, 0);
      if (!zf) throw Error(what + ": cannot open member " + name + " (" + zip_strerror(za) + ")");
      std::string data;
      char buf[65536];
      zip_int64_t got;
      while ((got = zip_fread(zf, buf, sizeof buf)) > 0) {
        data.append(buf, static_cast<size_t>(got));
        if (data.size() > st.size) break;
      }
      const bool failed = got < 0;
      zip_fclose(zf);
      if (failed || data.size() != st.size) throw Error(what + ": member " + name + " is corrupt or truncated");
      out[name.substr(0, name.size() - 4)] = ParseNpy(data, what + ": " + name);
    }
  } catch (...) {
    zip_discard(za);
    throw;
  }
  zip_discard(za);
  return out;
}

std::map<std::string, NpyArray> ReadNpz(const std::string& path) {
  const std::string bytes = ReadFileBytes(path);
  if (bytes.empty()) throw FileError(path, "file is empty");
  return ParseNpz(bytes, path);
}

void WriteNpz(const std::string& path, const std::map<std::string, NpyArray>& arrays, bool compress) {
  zip_error_t zerr;
  zip_error_init(&zerr);
  zip_source_t* mem = zip_source_buffer_create(nullptr, 0, 0, &zerr);
  zip_t* za = mem ? zip_open_from_source(mem, ZIP_TRUNCATE, &zerr) : nullptr;
  zip_error_fini(&zerr);
  if (!za) {
    if (mem) zip_source_free(mem);
    throw FileError(path, "cannot create zip in memory");
  }
  zip_source_keep(mem);
  std::vector<std::string> payloads;
  payloads.reserve(arrays.size());
  for (const auto& [name, a] : arrays) {
    payloads.push_back(WriteNpy(a.shape, a.data, a.dtype == "<f4"));
    zip_source_t* s = zip_source_buffer(za, payloads.back().data(), payloads.back().size(), 0);
    const zip_int64_t idx = s ? zip_file_add(za, (name + ".npy").c_str(), s, ZIP_FL_OVERWRITE) : -1;
    if (idx < 0) {
      if (s) zip_source_free(s);
      zip_discard(za);
      zip_source_free(mem);
      throw FileError(path, "cannot add member " + name);
    }
    zip_set_file_compression(za, idx, compress ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0);
  }
  if (zip_close(za) != 0) {
    zip_discard(za);
    zip_source_free(mem);
    throw FileError(path, "cannot finish zip");
  }
  std::string bytes;
  zip_stat_t st;
  if (zip_source_stat(mem, &st) == 0 && zip_source_open(mem) == 0) {
    bytes.resize(st.size);
    zip_source_read(mem, bytes.data(), st.size);
    zip_source_close(mem);
  }
  zip_source_free(mem);
  WriteFileAtomic(path, bytes);
}

Clip ReadAmassNpz(const std::string& path) {
  const auto arrays = ReadNpz(path);
  auto get = [&](const char* key) -> const NpyArray& {
    auto it = arrays.find(key);
    if (it == arrays.end()) throw FileError(path, std::string("AMASS file lacks the '") + key + "' array");
    return it->second;
  };
  const NpyArray& poses = get("poses");
  const NpyArray& trans = get("trans");
  double fps = 0.0;
  if (auto it = arrays.find("mocap_framerate"); it != arrays.end() && it->second.Count() == 1) fps = it->second.data[0];
  else if (auto it2 = arrays.find("mocap_frame_rate"); it2 != arrays.end() && it2->second.Count() == 1) fps = it2->second.data[0];
  else throw FileError(path, "AMASS file lacks 'mocap_framerate'");
  if (!(fps > 0.0) || !std::isfinite(fps)) throw FileError(path, "mocap_framerate must be > 0");
  if (poses.shape.size() != 2 || (poses.shape[1] != 156 && poses.shape[1] != 72 && poses.shape[1] != 165))
    throw FileError(path, "'poses' must be N x 156 (SMPL-H), N x 72 (SMPL) or N x 165 (SMPL-X)");
  const int64_t frames = poses.shape[0];
  if (frames < 1) throw FileError(path, "'poses' has no frames");
  if (trans.shape.size() != 2 || trans.shape[0] != frames || trans.shape[1] != 3)
    throw FileError(path, "'trans' must be " + std::to_string(frames) + " x 3 to match 'poses'");
  for (double v : poses.data)
    if (!std::isfinite(v)) throw FileError(path, "'poses' contains NaN or infinite values");
  for (double v : trans.data)
    if (!std::isfinite(v)) throw FileError(path, "'trans' contains NaN or infinite values");

  const glm::quat z_to_y = glm::angleAxis(-1.57079632679f, glm::vec3(1, 0, 0));
  ClipData d;
  d.fps = static_cast<float>(fps);
  d.skeleton = CanonicalSkeleton();
  d.root_translation_m.resize(static_cast<size_t>(frames));
  d.local_rotations.resize(static_cast<size_t>(frames) * kCanonicalJointCount, glm::quat(1, 0, 0, 0));
  const int64_t stride = poses.shape[1];
  for (int64_t f = 0; f < frames; ++f) {
    const double* p = &poses.data[static_cast<size_t>(f * stride)];
    const double* t = &trans.data[static_cast<size_t>(f * 3)];
    d.root_translation_m[f] = z_to_y * glm::vec3(t[0], t[1], t[2]);
    for (int j = 0; j < 22; ++j) {
      glm::quat q = QuatFromAxisAngle(glm::vec3(p[3 * j], p[3 * j + 1], p[3 * j + 2]));
      if (j == 0) q = z_to_y * q;
      d.local_rotations[static_cast<size_t>(f) * kCanonicalJointCount + j] = q;
    }
  }
  Clip clip = Clip::Create(std::move(d), path);
  // Ground: lowest toe at 4 cm (where planted toes are in the retargeted mocap).
  const std::vector<glm::vec3> pos = GlobalPositions(clip);
  float lowest = 1e9f;
  for (int64_t f = 0; f < frames; ++f)
    for (int j : {kLeftFoot, kRightFoot}) lowest = std::min(lowest, pos[static_cast<size_t>(f) * kCanonicalJointCount + j].y);
  return TransformClip(clip, 0.0f, glm::vec3(0.0f, 0.04f - lowest, 0.0f));
}

}  // namespace ainb::motion
