// NumPy .npy / .npz reading (strict) and writing, and AMASS import.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "motion/clip.h"

namespace ainb::motion {

// One array, converted to float64 in C order.
struct NpyArray {
  std::vector<int64_t> shape;
  std::vector<double> data;
  std::string dtype;  // as in the header, e.g. "<f8"
  int64_t Count() const;
};

// Parses one .npy file's bytes. Supports versions 1-3, little-endian
// float32/float64/int32/int64 (and '|u1'/'|b1'), C order only; rejects
// fortran_order, object arrays, sizes that disagree with the header, and
// never allocates more than the bytes hold. Throws Error("WHAT: ...").
NpyArray ParseNpy(std::string_view bytes, const std::string& what);
// Serialises a float64 (dtype "<f8") or float32 ("<f4") array.
std::string WriteNpy(const std::vector<int64_t>& shape, const std::vector<double>& data, bool float32 = false);

// Reads every member "NAME.npy" of an .npz (zip) file; keys drop ".npy".
std::map<std::string, NpyArray> ReadNpz(const std::string& path);
// Same, from the zip bytes in memory (what names the source in messages).
std::map<std::string, NpyArray> ParseNpz(std::string_view bytes, const std::string& what);
// Writes an uncompressed or deflated .npz atomically.
void WriteNpz(const std::string& path, const std::map<std::string, NpyArray>& arrays, bool compress = true);

// AMASS (SMPL-H) import: `poses` N x 156 (or N x 72 SMPL / N x 165 SMPL-X:
// the first 66 values are the 22 body joints) axis-angle, `trans` N x 3,
// `mocap_framerate` (or `mocap_frame_rate`). Z-up world turned to Y-up. The
// canonical skeleton's proportions are used (the body model is not needed);
// hands get identity rotations. The clip is shifted vertically so its
// lowest toe rests at 4 cm, as the retargeted mocap's planted toes do.
Clip ReadAmassNpz(const std::string& path);

}  // namespace ainb::motion
