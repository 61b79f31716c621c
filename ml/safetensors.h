// safetensors files (the field's version-independent weight format):
// an 8-byte little-endian header length, a JSON header naming each tensor's
// dtype, shape and byte range, then the raw little-endian data. Torch-free.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ainb::ml {

// One float tensor. Stored as F32, or F16 when `half` (halves the file;
// read back as float).
struct NamedTensor {
  std::vector<int64_t> shape;
  std::vector<float> data;  // row-major, product(shape) values
  bool half = false;
};

struct SafetensorsFile {
  std::map<std::string, NamedTensor> tensors;
  std::map<std::string, std::string> metadata;  // the "__metadata__" strings
};

// Writes atomically (temp file + rename). Throws motion::Error naming the path.
void WriteSafetensors(const std::string& path, const SafetensorsFile& file);
// Reads F32/F16/BF16 tensors; rejects other dtypes, overlapping or
// out-of-range offsets, sizes that disagree with shapes, non-finite values.
// Throws motion::Error("PATH: ...").
SafetensorsFile ReadSafetensors(const std::string& path);
// A metadata value; throws motion::Error naming the file when it is absent.
std::string RequiredMetadata(const SafetensorsFile& file, const std::string& key, const std::string& path);
// Reads a model file whose "model" metadata must be `kind`; throws
// motion::Error("<path>: not <description>") otherwise.
SafetensorsFile ReadModelFile(const std::string& path, const std::string& kind, const std::string& description);
SafetensorsFile ParseSafetensors(const std::string& bytes, const std::string& what);

// The module name of the models' contact heads (ml/contact_head.h): their
// tensors are "contact_head.weight" and "contact_head.bias".
inline constexpr const char* kContactHeadName = "contact_head";

// A fingerprint of a file's tensors (names, shapes and values; FNV-1a 64,
// hex): a model trained for another one records it, so a mismatched pair is
// refused at load. The contact head's tensors are left out: the head
// changes neither a VAE's latent space nor its frames, so a sampler trained
// for the VAE stays valid when a head is trained onto it.
std::string TensorFingerprint(const SafetensorsFile& file);

}  // namespace ainb::ml
