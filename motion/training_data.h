// Training data in one compact file: every clip of a loaded dataset
// (canonical skeleton, 30 fps, as LoadDataset made it) with its labels, so
// training runs where the mocap folder is not (a GPU machine reached through
// a 64 MiB transfer). `ainb train --export-windows FILE` writes it; `ainb
// train ... --data FILE` reads it. The windows are cut at training time as
// from the folder, so every option (T_b, stride, mirroring, turn balance)
// stays open.
//
// Format: "AINBTRD1", u64 payload bytes, u64 xz bytes, then one xz stream
// of the payload (little-endian): u32 version, f32 fps, u32 clips; per clip
// the strings path, dataset, content, style (u32 length + bytes), u32
// frames, the 24 rest offsets (f32 x, y, z), the root translation (f32,
// frames x 3) and the joint rotations as F16 quaternions stored
// component-major (96 planes of `frames` values: w, x, y, z of joint 0, of
// joint 1, ...), which compresses better than frame-major. F16 keeps a
// rotation to about 5e-4 rad (under 0.5 mm at the end of a leg); the reader
// renormalises each quaternion. The root stays F32 (F16 would round a
// position 8 m from the origin to 8 mm). Split and gait are not stored:
// they follow from the labels (SplitForClip, GaitForContent) as when the
// folder is read.
#pragma once

#include <cstdint>
#include <string>

#include "motion/dataset.h"

namespace ainb::motion {

// Refused before any allocation: a payload larger than this, or more than
// kTrainingDataMaxRatio times its compressed size (an xz bomb; real mocap
// in F16 compresses 1.5-3x).
constexpr uint64_t kTrainingDataMaxPayloadBytes = uint64_t{8} << 30;
constexpr uint64_t kTrainingDataMaxRatio = 64;

// Writes d's clips (all splits, in order) to path atomically. xz preset
// 0-9 (6 = xz's default). Throws Error naming path.
void WriteTrainingData(const std::string& path, const Dataset& d, int preset = 6);

// Reads a file WriteTrainingData wrote; the dataset's root is the file's
// path. Throws Error naming the file and the problem on anything malformed
// (never crashes, never allocates past the declared sizes).
Dataset ReadTrainingData(const std::string& path);
// The same on bytes in memory (what = the name in errors).
Dataset ParseTrainingData(const std::string& bytes, const std::string& what);

// Whether the file starts with the format's magic.
bool IsTrainingDataFile(const std::string& path);

}  // namespace ainb::motion
