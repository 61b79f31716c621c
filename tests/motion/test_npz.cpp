#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "motion/builtin_clip.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/kinematics.h"
#include "motion/npz.h"
#include "motion/rotation.h"
#include "test_support.h"

using namespace ainb::motion;

namespace {
std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// An AMASS-like SMPL-H file from the built-in walk: Y-up turned to Z-up.
std::map<std::string, NpyArray> AmassArrays(const Clip& c, int pose_width = 156) {
  const glm::quat y_to_z = glm::angleAxis(1.5707963f, glm::vec3(1, 0, 0));
  NpyArray poses, trans, fps, betas;
  poses.shape = {c.FrameCount(), pose_width};
  trans.shape = {c.FrameCount(), 3};
  fps.shape = {};
  fps.data = {c.Fps()};
  betas.shape = {16};
  betas.data.assign(16, 0.0);
  for (int f = 0; f < c.FrameCount(); ++f) {
    const glm::vec3 t = y_to_z * c.RootTranslation(f);
    trans.data.insert(trans.data.end(), {t.x, t.y, t.z});
    for (int j = 0; j < pose_width / 3; ++j) {
      glm::vec3 aa(0.0f);
      if (j < 22) {
        glm::quat q = c.Rotation(f, j);
        if (j == 0) q = y_to_z * q;
        aa = AxisAngleFromQuat(q);
      }
      poses.data.insert(poses.data.end(), {aa.x, aa.y, aa.z});
    }
  }
  return {{"poses", poses}, {"trans", trans}, {"mocap_framerate", fps}, {"betas", betas}};
}
}  // namespace

TEST(Npy, RoundTripAndHeaderChecks) {
  const std::string bytes = WriteNpy({2, 3}, {1, 2, 3, 4, 5, 6});
  const NpyArray a = ParseNpy(bytes, "a.npy");
  EXPECT_EQ(a.shape, (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(a.data[5], 6.0);
  const NpyArray f = ParseNpy(WriteNpy({4}, {1.5, 2, 3, 4}, true), "f.npy");
  EXPECT_EQ(f.dtype, "<f4");
  EXPECT_EQ(f.data[0], 1.5);
  EXPECT_EQ(ParseNpy(WriteNpy({}, {30.0}), "s.npy").Count(), 1);

  std::string fortran = bytes;
  fortran.replace(fortran.find("False"), 5, "True ");
  EXPECT_NE(ErrorOf([&] { ParseNpy(fortran, "x.npy"); }).find("fortran_order"), std::string::npos);
  std::string big_endian = bytes;
  big_endian.replace(big_endian.find("<f8"), 3, ">f8");
  EXPECT_NE(ErrorOf([&] { ParseNpy(big_endian, "x.npy"); }).find("dtype"), std::string::npos);
  std::string object = bytes;
  object.replace(object.find("<f8"), 3, "|O8");
  EXPECT_NE(ErrorOf([&] { ParseNpy(object, "x.npy"); }).find("dtype"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ParseNpy(bytes.substr(0, bytes.size() - 8), "x.npy"); }).find("bytes"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ParseNpy("hello", "x.npy"); }).find("magic"), std::string::npos);
  std::string huge = bytes;
  huge.replace(huge.find("(2,3)"), 5, "(99999999999,3)");
  EXPECT_FALSE(ErrorOf([&] { ParseNpy(huge, "x.npy"); }).empty());
}

TEST(Npz, AmassImportReproducesTheMotion) {
  const std::string dir = ainb::test::ScratchDir("npz");
  const Clip walk = MakeBuiltinWalk();
  const std::string path = dir + "/walk_poses.npz";
  WriteNpz(path, AmassArrays(walk));
  const Clip back = ReadAmassNpz(path);
  ASSERT_EQ(back.FrameCount(), walk.FrameCount());
  EXPECT_FLOAT_EQ(back.Fps(), 30.0f);
  // Same body proportions and motion, up to the grounding shift.
  const auto pa = GlobalPositions(walk), pb = GlobalPositions(back);
  const glm::vec3 shift = pb[0] - pa[0];
  EXPECT_NEAR(shift.x, 0.0f, 1e-4f);
  EXPECT_NEAR(shift.z, 0.0f, 1e-4f);
  float worst = 0.0f;
  for (size_t i = 0; i < pa.size(); ++i) {
    if (i % 24 == kLeftHand || i % 24 == kRightHand) continue;
    worst = std::max(worst, glm::length(pb[i] - shift - pa[i]));
  }
  EXPECT_LT(worst, 1e-3f);
  EXPECT_NEAR(TotalHeadingChangeRad(back), TotalHeadingChangeRad(walk), 1e-3f);
  // SMPL (72) and uncompressed archives too.
  WriteNpz(dir + "/smpl.npz", AmassArrays(walk, 72), false);
  EXPECT_EQ(ReadAmassNpz(dir + "/smpl.npz").FrameCount(), walk.FrameCount());
}

TEST(Npz, MalformedFilesGiveReadableErrors) {
  const std::string dir = ainb::test::ScratchDir("npz_bad");
  const Clip walk = MakeBuiltinWalk().Slice(0, 10);
  auto arrays = AmassArrays(walk);
  auto expect = [&](const std::map<std::string, NpyArray>& a, const std::string& what) {
    const std::string p = dir + "/bad.npz";
    WriteNpz(p, a);
    const std::string msg = ErrorOf([&] { ReadAmassNpz(p); });
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind(p, 0), 0u) << msg;
  };
  auto no_trans = arrays;
  no_trans.erase("trans");
  expect(no_trans, "'trans'");
  auto nan = arrays;
  nan["poses"].data[7] = std::nan("");
  expect(nan, "NaN");
  auto wrong = arrays;
  wrong["poses"].shape = {5, 312};
  expect(wrong, "N x 156");
  auto mismatch = arrays;
  mismatch["trans"].shape = {5, 3};
  mismatch["trans"].data.resize(15);
  expect(mismatch, "'trans' must be");
  // Not a zip, empty, truncated zip.
  WriteFileAtomic(dir + "/text.npz", "this is not a zip file");
  EXPECT_NE(ErrorOf([&] { ReadAmassNpz(dir + "/text.npz"); }).find("not a valid .npz"), std::string::npos);
  WriteFileAtomic(dir + "/empty.npz", "");
  EXPECT_NE(ErrorOf([&] { ReadAmassNpz(dir + "/empty.npz"); }).find("empty"), std::string::npos);
  WriteNpz(dir + "/good.npz", arrays);
  const std::string good = ReadFileBytes(dir + "/good.npz");
  WriteFileAtomic(dir + "/cut.npz", good.substr(0, good.size() / 2));
  EXPECT_FALSE(ErrorOf([&] { ReadAmassNpz(dir + "/cut.npz"); }).empty());
  EXPECT_NE(ErrorOf([&] { ReadAmassNpz(dir + "/nothere.npz"); }).find("nothere.npz"), std::string::npos);
}
