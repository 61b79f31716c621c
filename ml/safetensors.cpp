#include "ml/safetensors.h"

#include <cstdio>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdint>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/half.h"

namespace ainb::ml {
namespace {

using motion::FloatToHalf;
using motion::HalfToFloat;

// A header array of integers (shape, data_offsets): every element must be a
// JSON integer that fits (a number too large for an integer is parsed as a
// float, and converting that is undefined; found by fuzz_safetensors).
template <typename Int>
std::vector<Int> Integers(const nlohmann::json& a, const std::string& what, const std::string& name, const char* field) {
  if (!a.is_array()) throw motion::Error(what + ": tensor '" + name + "' " + field + " is not an array");
  std::vector<Int> out;
  for (const nlohmann::json& v : a) {
    const bool fits = std::is_signed_v<Int> ? v.is_number_integer() && (v.is_number_unsigned() ? v.get<uint64_t>() <= INT64_MAX : true)
                                           : v.is_number_unsigned();
    if (!fits) throw motion::Error(what + ": tensor '" + name + "' " + field + " holds " + v.dump() + ", not an integer in range");
    out.push_back(v.get<Int>());
  }
  return out;
}


}  // namespace

void WriteSafetensors(const std::string& path, const SafetensorsFile& file) {
  nlohmann::ordered_json header;
  if (!file.metadata.empty()) header["__metadata__"] = file.metadata;
  std::string data;
  for (const auto& [name, t] : file.tensors) {
    int64_t count = 1;
    for (int64_t d : t.shape) count *= d;
    if (count != static_cast<int64_t>(t.data.size()))
      throw motion::FileError(path, "tensor '" + name + "' has " + std::to_string(t.data.size()) + " values for its shape");
    const size_t begin = data.size();
    if (t.half) {
      for (float v : t.data) {
        const uint16_t h = FloatToHalf(v);
        data.append(reinterpret_cast<const char*>(&h), 2);
      }
    } else {
      data.append(reinterpret_cast<const char*>(t.data.data()), t.data.size() * 4);
    }
    header[name] = {{"dtype", t.half ? "F16" : "F32"}, {"shape", t.shape}, {"data_offsets", {begin, data.size()}}};
  }
  std::string h = motion::JsonText(header, -1);
  while (h.size() % 8) h += ' ';  // keep the data 8-byte aligned
  std::string out(8, '\0');
  const uint64_t n = h.size();
  for (int i = 0; i < 8; ++i) out[i] = static_cast<char>((n >> (8 * i)) & 0xff);
  out += h;
  out += data;
  motion::WriteFileAtomic(path, out);
}

SafetensorsFile ParseSafetensors(const std::string& bytes, const std::string& what) {
  if (bytes.size() < 8) throw motion::Error(what + ": not a safetensors file (too short)");
  uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<uint64_t>(static_cast<unsigned char>(bytes[i])) << (8 * i);
  if (n > bytes.size() - 8 || n > (100u << 20)) throw motion::Error(what + ": safetensors header length is out of range");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(bytes.substr(8, n));
  } catch (const std::exception& e) {
    throw motion::Error(what + ": safetensors header is not JSON (" + e.what() + ")");
  }
  if (!header.is_object()) throw motion::Error(what + ": safetensors header must be an object");
  const size_t data_start = 8 + n, data_size = bytes.size() - data_start;
  SafetensorsFile out;
  std::vector<std::pair<uint64_t, uint64_t>> ranges;
  for (const auto& [name, entry] : header.items()) {
    if (name == "__metadata__") {
      if (!entry.is_object()) throw motion::Error(what + ": __metadata__ must be an object of strings");
      for (const auto& [k, v] : entry.items())
        if (v.is_string()) out.metadata[k] = v.get<std::string>();
      continue;
    }
    try {
      const std::string dtype = entry.at("dtype").get<std::string>();
      const auto shape = Integers<int64_t>(entry.at("shape"), what, name, "shape");
      const auto offsets = Integers<uint64_t>(entry.at("data_offsets"), what, name, "data_offsets");
      const size_t item = dtype == "F32" ? 4 : (dtype == "F16" || dtype == "BF16") ? 2 : 0;
      if (!item) throw motion::Error(what + ": tensor '" + name + "' has unsupported dtype " + dtype);
      if (offsets.size() != 2 || offsets[0] > offsets[1] || offsets[1] > data_size)
        throw motion::Error(what + ": tensor '" + name + "' has data offsets outside the file");
      uint64_t count = 1;
      for (int64_t d : shape) {
        if (d < 0 || (d > 0 && count > (uint64_t{1} << 40) / static_cast<uint64_t>(d)))
          throw motion::Error(what + ": tensor '" + name + "' has a bad shape");
        count *= static_cast<uint64_t>(d);
      }
      if (count * item != offsets[1] - offsets[0])
        throw motion::Error(what + ": tensor '" + name + "' size does not match its shape and dtype");
      ranges.push_back({offsets[0], offsets[1]});
      NamedTensor t;
      t.shape = shape;
      t.half = item == 2;
      t.data.resize(count);
      const char* p = bytes.data() + data_start + offsets[0];
      for (uint64_t i = 0; i < count; ++i) {
        float v;
        if (dtype == "F32") {
          std::memcpy(&v, p + 4 * i, 4);
        } else {
          uint16_t h;
          std::memcpy(&h, p + 2 * i, 2);
          if (dtype == "F16") {
            v = HalfToFloat(h);
          } else {
            const uint32_t x = static_cast<uint32_t>(h) << 16;
            std::memcpy(&v, &x, 4);
          }
        }
        if (!std::isfinite(v)) throw motion::Error(what + ": tensor '" + name + "' contains NaN or infinity");
        t.data[i] = v;
      }
      out.tensors[name] = std::move(t);
    } catch (const nlohmann::json::exception& e) {
      throw motion::Error(what + ": tensor '" + name + "' entry is malformed (" + e.what() + ")");
    }
  }
  std::sort(ranges.begin(), ranges.end());
  for (size_t i = 1; i < ranges.size(); ++i)
    if (ranges[i].first < ranges[i - 1].second) throw motion::Error(what + ": tensors overlap in the data section");
  return out;
}

SafetensorsFile ReadSafetensors(const std::string& path) {
  return ParseSafetensors(motion::ReadFileBytes(path), path);
}

std::string RequiredMetadata(const SafetensorsFile& f, const std::string& key, const std::string& path) {
  const auto it = f.metadata.find(key);
  if (it == f.metadata.end()) throw motion::Error(path + ": model file lacks '" + key + "' metadata (not an AinB model?)");
  return it->second;
}

SafetensorsFile ReadModelFile(const std::string& path, const std::string& kind, const std::string& description) {
  SafetensorsFile f = ReadSafetensors(path);
  if (RequiredMetadata(f, "model", path) != kind) throw motion::Error(path + ": not " + description);
  return f;
}

std::string TensorFingerprint(const SafetensorsFile& file) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, size_t n) {
    const unsigned char* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  for (const auto& [name, t] : file.tensors) {  // std::map: sorted by name
    if (name.rfind(std::string(kContactHeadName) + ".", 0) == 0) continue;
    mix(name.data(), name.size());
    mix(t.shape.data(), t.shape.size() * sizeof(int64_t));
    mix(t.data.data(), t.data.size() * sizeof(float));
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace ainb::ml
