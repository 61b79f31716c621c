// CLI tests: run the real `ainb` binary on real files.
#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "motion/builtin_clip.h"
#include "motion/bvh.h"
#include "motion/file_util.h"
#include "motion/kinematics.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace {
struct CliRun {
  int code;
  std::string out;  // stdout + stderr
};

// A shell command's exit code and output.
CliRun RunCommand(const std::string& cmd) {
  std::unique_ptr<FILE, decltype(&pclose)> pipe(popen(cmd.c_str(), "r"), &pclose);
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe.get())) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe.release());
  return CliRun{WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

CliRun Ainb(const std::string& args) { return RunCommand(std::string(AINB_BIN_DIR) + "/ainb " + args + " 2>&1"); }

// One line on stderr naming the file, non-zero exit.
void ExpectCleanFailure(const CliRun& r, const std::string& must_contain) {
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.out.find(must_contain), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << "one line: " << r.out;
}

bool ValidatorAvailable() {
  return fs::exists(fs::path(AINB_SOURCE_DIR) / "tools/gltf-validator/node_modules/gltf-validator");
}

void ExpectValidGlb(const std::string& path) {
  if (!ValidatorAvailable()) {
    if (std::getenv("CI")) FAIL() << "gltf-validator is not installed (scripts/setup.sh installs it)";
    GTEST_SKIP() << "gltf-validator absent";
  }
  const std::string cmd = "node " + std::string(AINB_SOURCE_DIR) + "/tools/gltf-validator/validate.js " + path + " 2>&1";
  std::unique_ptr<FILE, decltype(&pclose)> pipe(popen(cmd.c_str(), "r"), &pclose);
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe.get())) > 0) out.append(buf, n);
  const int status = pclose(pipe.release());
  EXPECT_EQ(WEXITSTATUS(status), 0) << out;
  EXPECT_NE(out.find("\"errors\":0"), std::string::npos) << out;
}
}  // namespace

TEST(Cli, HelpIsCompleteForEverySubcommand) {
  const CliRun top = Ainb("--help");
  EXPECT_EQ(top.code, 0);
  for (const char* sub : {"info", "convert", "bench", "render", "predict", "train", "eval"}) {
    EXPECT_NE(top.out.find(sub), std::string::npos) << sub;
    const CliRun r = Ainb(std::string(sub) + " --help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << r.out;
  }
  // "Usage:" names the program, not the folder it was built in.
  EXPECT_NE(top.out.find("Usage: ainb "), std::string::npos) << top.out;
  const CliRun studio = RunCommand(std::string(AINB_BIN_DIR) + "/ainb-studio --help 2>&1");
  EXPECT_EQ(studio.code, 0);
  EXPECT_NE(studio.out.find("Usage: ainb-studio "), std::string::npos) << studio.out;
  EXPECT_EQ(studio.out.find(AINB_BIN_DIR), std::string::npos) << studio.out;
  EXPECT_NE(Ainb("info --help").out.find("--json"), std::string::npos);
  EXPECT_NE(Ainb("bench --help").out.find("--only"), std::string::npos);
  for (const char* sub : {"vae", "sampler", "mdm", "recognizer", "wat", "rmi"}) {
    const CliRun r = Ainb(std::string("train ") + sub + " --help");
    EXPECT_EQ(r.code, 0) << sub;
    EXPECT_NE(r.out.find("--out"), std::string::npos) << sub << ": " << r.out;
    EXPECT_NE(r.out.find("--seed"), std::string::npos) << sub;
  }
  EXPECT_NE(Ainb("train rmi --help").out.find("--target-noise"), std::string::npos);
  EXPECT_NE(Ainb("train rmi --help").out.find("--balance-turns"), std::string::npos);  // the AinB-VAE's data recipe
  EXPECT_NE(Ainb("train vae --help").out.find("--w-foot"), std::string::npos);
  EXPECT_NE(Ainb("nonsense").code, 0);
  // Usage names the tool, not the build path, and every option shows its default.
  EXPECT_NE(Ainb("info --help").out.find("\nUsage: ainb info "), std::string::npos) << Ainb("info --help").out;
  const std::string vae = Ainb("train vae --help").out, mdm = Ainb("train mdm --help").out;
  for (const char* d : {"--tb", "--batch", "--lr", "--w-mse", "--balance-turns"}) {
    const size_t at = vae.find(d);
    ASSERT_NE(at, std::string::npos) << d;
    const std::string line = vae.substr(at, vae.find('\n', at) - at);
    EXPECT_NE(line.find("="), std::string::npos) << "no default shown: " << line;
  }
  EXPECT_NE(vae.find("--tb INT:INT in [4 - 120]=40"), std::string::npos) << vae;
  EXPECT_NE(mdm.find("=0.0002 "), std::string::npos) << mdm;             // the MDM's own learning rate
  EXPECT_NE(Ainb("predict --help").out.find("TEXT=Walk "), std::string::npos) << Ainb("predict --help").out;
}

TEST(Cli, InfoOnBuiltinClipAsJson) {
  const CliRun r = Ainb("info builtin --json");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 181);
  EXPECT_NEAR(j["heading_change_deg"].get<double>(), 90.0, 5.0);
  EXPECT_GT(j["contact_frames"]["left"].get<int>(), 0);
  EXPECT_TRUE(j.contains("mean_sliding_cm_s"));
  EXPECT_TRUE(j.contains("skating_ratio"));
  EXPECT_TRUE(j.contains("mean_root_speed_m_s"));
  const CliRun text = Ainb("info builtin");
  EXPECT_NE(text.out.find("heading change"), std::string::npos);
  EXPECT_FALSE(j["contact_heights_m"]["from_clip"].get<bool>());
  // The same walk with its feet 8 cm higher (another library's skeleton or
  // floor): info takes the heights from the clip and finds its contacts.
  const std::string dir = ainb::test::ScratchDir("cli_info_heights");
  const ainb::motion::Clip raised = ainb::motion::TransformClip(ainb::motion::MakeBuiltinWalk(), 0.0f, glm::vec3(0.0f, 0.08f, 0.0f));
  ainb::motion::WriteFileAtomic(dir + "/raised.bvh", ainb::motion::WriteBvh(raised));
  const CliRun up = Ainb("info " + dir + "/raised.bvh --json");
  ASSERT_EQ(up.code, 0) << up.out;
  const auto k = nlohmann::json::parse(up.out);
  EXPECT_TRUE(k["contact_heights_m"]["from_clip"].get<bool>()) << up.out;
  EXPECT_NEAR(k["contact_frames"]["left"].get<double>(), j["contact_frames"]["left"].get<double>(),
              0.1 * j["contact_frames"]["left"].get<double>()) << up.out;
  EXPECT_NE(Ainb("info " + dir + "/raised.bvh").out.find("contact heights"), std::string::npos);
}

TEST(Cli, InfoOnEverySharedClip) {
  AINB_REQUIRE_SHARED_DATA(root);
  std::string args = "info --json";
  int n = 0;
  for (const auto& ds : fs::directory_iterator(root))
    if (fs::is_directory(ds.path() / "data"))
      for (const auto& f : fs::directory_iterator(ds.path() / "data"))
        if (f.path().extension() == ".bvh") args += " " + f.path().string(), ++n;
  const CliRun r = Ainb(args);
  ASSERT_EQ(r.code, 0) << r.out.substr(0, 500);
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(static_cast<int>(j.size()), n);
  for (const auto& c : j) {
    EXPECT_EQ(c["joint_mapping"], "bandai-namco");
    EXPECT_LT(c["retarget_mean_error_cm"].get<double>(), 3.0);
    EXPECT_EQ(c["fps"], 30.0);
  }
}

TEST(Cli, ConvertBetweenFormats) {
  const std::string dir = ainb::test::ScratchDir("cli_convert");
  ASSERT_EQ(Ainb("convert builtin " + dir + "/walk.bvh").code, 0);
  ASSERT_EQ(Ainb("convert " + dir + "/walk.bvh " + dir + "/walk.npz").code, 0);
  ASSERT_EQ(Ainb("convert " + dir + "/walk.npz " + dir + "/walk2.bvh --fps 60").code, 0);
  const auto a = nlohmann::json::parse(Ainb("info " + dir + "/walk.bvh --json").out);
  const auto b = nlohmann::json::parse(Ainb("info " + dir + "/walk2.bvh --json").out);
  EXPECT_EQ(a["joint_mapping"], "smpl");
  EXPECT_EQ(b["fps"], 60.0);
  EXPECT_NEAR(a["heading_change_deg"].get<double>(), b["heading_change_deg"].get<double>(), 1.0);
  const CliRun g = Ainb("convert " + dir + "/walk.bvh " + dir + "/walk.glb");
  ASSERT_EQ(g.code, 0) << g.out;
  ExpectValidGlb(dir + "/walk.glb");
}

TEST(Cli, ConvertRealClipToValidGlb) {
  AINB_REQUIRE_SHARED_DATA(root);
  const std::string dir = ainb::test::ScratchDir("cli_glb");
  const CliRun r = Ainb("convert " + root + "/dataset-1/data/dataset-1_kick_normal_001.bvh " + dir + "/kick.glb");
  ASSERT_EQ(r.code, 0) << r.out;
  ExpectValidGlb(dir + "/kick.glb");
}

TEST(Cli, ErrorsAreOneLineAndLeaveNoFile) {
  const std::string dir = ainb::test::ScratchDir("cli_errors");
  ExpectCleanFailure(Ainb("info " + dir + "/missing.bvh"), "missing.bvh");
  ainb::motion::WriteFileAtomic(dir + "/broken.bvh", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0");
  ExpectCleanFailure(Ainb("info " + dir + "/broken.bvh"), "broken.bvh");
  ainb::motion::WriteFileAtomic(dir + "/empty.bvh", "");
  ExpectCleanFailure(Ainb("info " + dir + "/empty.bvh"), "empty");
  ExpectCleanFailure(Ainb("convert builtin " + dir + "/no/such/dir/out.bvh"), "does not exist");
  ExpectCleanFailure(Ainb("convert builtin " + dir + "/out.xyz"), "unsupported output");
  ExpectCleanFailure(Ainb("info " + dir + "/clip.fbx"), "unsupported file type");
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir + "/out.xyz"));
}

// --unit overrides the BVH unit guess: the writer's centimetres read as
// millimetres move a tenth as fast; an unknown unit is refused up front.
TEST(Cli, BvhUnitFlag) {
  const std::string dir = ainb::test::ScratchDir("cli_unit");
  ASSERT_EQ(Ainb("convert builtin " + dir + "/walk.bvh").code, 0);
  const CliRun a = Ainb("info " + dir + "/walk.bvh --json"), b = Ainb("info " + dir + "/walk.bvh --json --unit mm");
  ASSERT_EQ(a.code, 0) << a.out;
  ASSERT_EQ(b.code, 0) << b.out;
  const double va = nlohmann::json::parse(a.out)["mean_root_speed_m_s"], vb = nlohmann::json::parse(b.out)["mean_root_speed_m_s"];
  EXPECT_NEAR(vb / va, 0.1, 1e-3);
  const CliRun bad = Ainb("info " + dir + "/walk.bvh --unit furlong");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.out.find("--unit"), std::string::npos) << bad.out;
}

TEST(Cli, BenchReportsItsKeys) {
  const CliRun r = Ainb("bench --json --only bvh_parse_mb_s,threads,foot_lock_10_transitions_ms --repeats 2");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["threads"].get<int>(), 0);
  EXPECT_GT(j["bvh_parse_mb_s"]["median"].get<double>(), 0.0);
  EXPECT_LE(j["bvh_parse_mb_s"]["min"].get<double>(), j["bvh_parse_mb_s"]["max"].get<double>());
  EXPECT_GT(j["foot_lock_10_transitions_ms"]["median"].get<double>(), 0.0);
  ExpectCleanFailure(Ainb("bench --only threads,typo"), "unknown key 'typo'");
}

// The tensor bytes of a safetensors file (everything after its JSON
// header, whose metadata records the differing command lines).
std::string TensorBytes(const std::string& path) {
  const std::string bytes = ainb::motion::ReadFileBytes(path);
  if (bytes.size() < 8) return {};
  uint64_t header = 0;
  for (int i = 7; i >= 0; --i) header = (header << 8) | static_cast<unsigned char>(bytes[i]);
  return bytes.substr(8 + header);
}

// Checkpoints: a run stopped inside an epoch (--max-steps) and resumed
// ends with exactly the weights of an uninterrupted run, for each
// checkpointed command (the sampler on the tiny VAE trained here).
TEST(Cli, TrainingResumedFromItsCheckpointEqualsAnUninterruptedRun) {
  AINB_REQUIRE_SHARED_DATA(root);
  const std::string dir = ainb::test::ScratchDir("resume");
  const std::string data = " --data " + root + " --max-windows 64 --batch 16 --threads 2 --seed 3 --epochs 2";
  const std::string vae = dir + "/vae_full.safetensors";
  const std::vector<std::pair<std::string, std::string>> kinds = {
      {"mdm", "mdm --dim 32 --layers 1 --ffn 64 --w-foot 0.1"},
      // The weights' average is in the checkpoint: it resumes exactly too.
      {"mdm_ema", "mdm --dim 32 --layers 1 --ffn 64 --ema 0.9"},
      {"vae", "vae --dim 32 --layers 1 --ffn 64 --latent 8 --w-foot 1 --w-pos 1 --w-turn 1 --turn-warp 0.5 --turn-warp-redraw --tempo-warp 0.25 --stop-warp 0.5"},
      // Self-distilled copies from the VAE just trained: its transitions are
      // drawn once, from the run's generator, so a resumed run is exact too.
      {"vae_distill", "vae --init " + vae + " --lock-distill 0.5 --turn-warp 0.5 --turn-warp-redraw"},
      // The root from the planted feet (a contact head trained with it).
      {"vae_stance", "vae --dim 32 --layers 1 --ffn 64 --latent 8 --w-contact 1 --stance-root --turn-warp 0.5"},
      {"sampler", "sampler --vae " + vae}};
  for (const auto& [name, kind] : kinds) {
    SCOPED_TRACE(name);
    const std::string full = dir + "/" + name + "_full.safetensors", part = dir + "/" + name + "_part.safetensors";
    const CliRun uninterrupted = Ainb("train " + kind + data + " --out " + full);
    ASSERT_EQ(uninterrupted.code, 0) << uninterrupted.out;
    const CliRun first = Ainb("train " + kind + data + " --max-steps 3 --out " + part);
    ASSERT_EQ(first.code, 0) << first.out;
    ASSERT_TRUE(fs::exists(part + ".ckpt"));
    EXPECT_NE(TensorBytes(part), TensorBytes(full)) << "3 steps are not the whole run";
    const CliRun second = Ainb("train " + kind + data + " --resume --out " + part);
    ASSERT_EQ(second.code, 0) << second.out;
    EXPECT_NE(second.out.find("resumed from " + part + ".ckpt after epoch 0 step 3"), std::string::npos) << second.out;
    EXPECT_EQ(TensorBytes(part), TensorBytes(full))
        << "resumed weights differ from the uninterrupted run's; reproduce: ainb train " << kind << data << " --out A; "
        << "ainb train " << kind << data << " --max-steps 3 --out B; ainb train " << kind << data << " --resume --out B";
    if (name == "mdm_ema") {
      // OUT holds the average, the .last file the last step's weights.
      const auto last = [](const std::string& out) { return out.substr(0, out.size() - 12) + ".last.safetensors"; };
      EXPECT_EQ(TensorBytes(last(part)), TensorBytes(last(full)));
      EXPECT_NE(TensorBytes(last(full)), TensorBytes(full)) << "the average is not the last weights";
      EXPECT_NE(ainb::motion::ReadFileBytes(full + ".md").find("exponential moving average of the weights"), std::string::npos);
    }
  }
}

// `ainb train --export-windows`: the data in one file that trains like the
// folder (the same clips: a short run gives the same weights within the
// file's F16 rounding), and the train command's own usage errors.
TEST(Cli, TrainingFromTheExportedFileMatchesTheFolder) {
  EXPECT_NE(Ainb("train").out.find("name a model"), std::string::npos);
  EXPECT_NE(Ainb("train --data /nowhere vae --out x.safetensors").out.find("--data goes after the model"), std::string::npos);
  EXPECT_NE(Ainb("train --export-windows x.ainbtd mdm --out x.safetensors").out.find("trains nothing"), std::string::npos);
  EXPECT_NE(Ainb("train mdm --out x.safetensors --device cuda:1").out.find("--device cuda:1: "), std::string::npos);
  AINB_REQUIRE_SHARED_DATA(root);
  const std::string dir = ainb::test::ScratchDir("export_windows");
  const CliRun exported = Ainb("train --export-windows " + dir + "/d.ainbtd --data " + root);
  ASSERT_EQ(exported.code, 0) << exported.out;
  EXPECT_NE(exported.out.find("859 clips"), std::string::npos) << exported.out;
  EXPECT_NE(Ainb("train mdm --data " + dir + "/d.ainbtd.missing --out " + dir + "/m.safetensors").code, 0);
  const std::string args = " --max-windows 64 --batch 16 --threads 2 --seed 3 --max-steps 2 --dim 32 --layers 1 --ffn 64";
  std::vector<double> losses;
  for (const std::string& data : {root, dir + "/d.ainbtd"}) {
    const CliRun r = Ainb("train mdm --data " + data + args + " --out " + dir + "/m.safetensors");
    ASSERT_EQ(r.code, 0) << r.out;
    const size_t at = r.out.find("final loss ");
    ASSERT_NE(at, std::string::npos) << r.out;
    losses.push_back(std::stod(r.out.substr(at + 11)));
  }
  EXPECT_NEAR(losses[0], losses[1], 1e-3 * losses[0]) << "reproduce: ainb train mdm --data DIR|FILE" << args;
}

TEST(Cli, ThreadsHaveARangeAndReproFilesFailCleanly) {
  // --threads past ml::kMaxThreads is a usage error, not a 22 s slow-down.
  for (const char* cmd : {"predict --action kick --out /tmp/x.glb --threads 1000", "eval --out /tmp/x --threads 1000",
                          "bench --threads 65"}) {
    const CliRun r = Ainb(cmd);
    EXPECT_NE(r.code, 0) << cmd << ": " << r.out;
    EXPECT_NE(r.out.find("--threads"), std::string::npos) << cmd << ": " << r.out;
  }
  // The hostile-input campaign's files (tests/fuzz/regressions): one line
  // naming the file, exit 1..123, no crash.
  const std::string dir = std::string(AINB_SOURCE_DIR) + "/tests/fuzz/regressions/";
  for (const char* f : {"glb_in_400k_out_181.glb", "glb_out_shorter_than_in.glb", "gl_deep_json.gltf", "bomb_u1.npz"}) {
    const CliRun r = Ainb("info " + dir + f);
    ExpectCleanFailure(r, dir + f);
    EXPECT_GE(r.code, 1) << f;
    EXPECT_LE(r.code, 123) << f;
  }
}

TEST(Cli, EvalFootLockSettingsHaveRanges) {
  // The foot-lock settings `ainb eval` sweeps on validation are refused
  // before any data loads, each naming its flag, nothing written.
  fs::remove_all("/tmp/never_eval");
  for (const char* bad : {"--foot-lock-lookahead -1", "--foot-lock-lookahead 31", "--foot-lock-step-height 0.5",
                          "--foot-lock-step-height nan", "--foot-lock-release 1.5", "--foot-lock-landing -1",
                          "--foot-lock-landing 31"}) {
    const CliRun r = Ainb(std::string("eval --out /tmp/never_eval --foot-lock ") + bad);
    EXPECT_NE(r.code, 0) << bad << ": " << r.out;
    EXPECT_NE(r.out.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << bad << ": " << r.out;
    EXPECT_FALSE(fs::exists("/tmp/never_eval")) << bad;
  }
}

TEST(Cli, TrainSettingsAreFiniteAndInRange) {
  // A NaN learning rate or weight would train for hours into NaN weights:
  // each is refused before any data loads, naming its flag. The data folder
  // does not exist, so a setting let through fails on it instead (and
  // never trains).
  fs::remove("/tmp/never_train.safetensors");
  for (const char* bad : {"mdm --lr nan", "mdm --lr inf", "mdm --w-vel nan", "mdm --w-vel -1", "mdm --w-foot nan",
                          "mdm --w-foot -1", "mdm --foot-min-alpha-bar 1", "mdm --foot-min-alpha-bar nan", "mdm --cfg-dropout nan",
                          "mdm --w-root nan", "mdm --ema 1", "mdm --ema -0.1", "mdm --ema nan", "mdm --root-encoding sideways", "mdm --w-contact nan", "mdm --max-minutes nan", "mdm --checkpoint-minutes -1",
                          "vae --w-kl nan", "vae --w-mse inf", "vae --w-foot nan", "vae --w-turn nan", "vae --w-turn -1", "vae --turn-warp nan", "vae --turn-warp 4.5", "vae --tempo-warp 0.6", "vae --tempo-warp nan", "vae --stop-warp 1.5", "vae --stop-warp nan", "vae --lock-distill 1.5", "vae --lock-distill nan", "vae --w-pos nan", "vae --w-pos -1", "vae --stance-residual-floor -1", "vae --stance-residual-floor nan", "vae --stance-residual-smoothing 21", "vae --stance-residual-smoothing -2", "vae --max-minutes -1", "sampler --sigma nan",
                          "sampler --w-div nan", "rmi --target-noise nan", "rmi --w-pos nan", "rmi --w-pos -1", "rmi --balance-turns 0", "vae --balance-turns 65", "wat --lr nan", "recognizer --lr nan"}) {
    const std::string b(bad);
    const std::string flag = b.substr(b.find(' ') + 1, b.rfind(' ') - b.find(' ') - 1);
    const CliRun r = Ainb("train " + b + " --out /tmp/never_train.safetensors --data /nonexistent_data_dir");
    EXPECT_NE(r.code, 0) << bad << ": " << r.out;
    EXPECT_NE(r.out.find(flag), std::string::npos) << bad << ": " << r.out;
    EXPECT_EQ(r.out.find("nonexistent_data_dir"), std::string::npos) << bad << " was let through: " << r.out;
    EXPECT_FALSE(fs::exists("/tmp/never_train.safetensors")) << bad;
  }
  const CliRun redraw = Ainb("train vae --turn-warp-redraw --out /tmp/never_train.safetensors --data /nonexistent_data_dir");
  EXPECT_NE(redraw.code, 0) << redraw.out;
  EXPECT_NE(redraw.out.find("--turn-warp-redraw needs --turn-warp > 0"), std::string::npos) << redraw.out;
  const CliRun tempo = Ainb("train vae --tempo-warp 0.2 --out /tmp/never_train.safetensors --data /nonexistent_data_dir");
  EXPECT_NE(tempo.code, 0) << tempo.out;
  EXPECT_NE(tempo.out.find("--tempo-warp needs --turn-warp > 0"), std::string::npos) << tempo.out;
  const CliRun stop = Ainb("train vae --stop-warp 0.5 --out /tmp/never_train.safetensors --data /nonexistent_data_dir");
  EXPECT_NE(stop.code, 0) << stop.out;
  EXPECT_NE(stop.out.find("--stop-warp needs --turn-warp > 0"), std::string::npos) << stop.out;
  const CliRun distill = Ainb("train vae --lock-distill 0.5 --out /tmp/never_train.safetensors --data /nonexistent_data_dir");
  EXPECT_NE(distill.code, 0) << distill.out;
  EXPECT_NE(distill.out.find("--lock-distill needs --init"), std::string::npos) << distill.out;
  const CliRun stance = Ainb("train vae --stance-root --out /tmp/never_train.safetensors --data /nonexistent_data_dir");
  EXPECT_NE(stance.code, 0) << stance.out;
  EXPECT_NE(stance.out.find("--stance-root needs a contact head"), std::string::npos) << stance.out;
  EXPECT_FALSE(fs::exists("/tmp/never_train.safetensors"));
}

TEST(Cli, PredictRefusesNonFiniteAndOutOfRangeOptionsUpFront) {
  fs::remove("/tmp/never.glb");
  for (const char* bad : {"--turn nan", "--turn inf", "--turn 1e9", "--distance -5", "--distance nan", "--guidance nan", "--eta nan", "--eta 1.5",
                          "--history-end -5"}) {
    const CliRun r = Ainb(std::string("predict --action kick --out /tmp/never.glb ") + bad);
    EXPECT_NE(r.code, 0) << bad << ": " << r.out;
    EXPECT_NE(r.out.find(std::string(bad).substr(0, std::string(bad).find(' '))), std::string::npos) << bad << ": " << r.out;
    EXPECT_FALSE(fs::exists("/tmp/never.glb")) << bad;
  }
  // Checked before any model runs, each naming what is wrong, nothing written.
  const std::string dir = ainb::test::ScratchDir("cli_predict_options");
  ASSERT_EQ(Ainb("convert builtin " + dir + "/walk.bvh").code, 0);
  {  // A one-frame clip: the header, then the first motion row only.
    const std::string t = ainb::motion::ReadFileBytes(dir + "/walk.bvh");
    const size_t rows = t.find('\n', t.find("Frame Time:")) + 1;
    ainb::motion::WriteFileAtomic(dir + "/one.bvh", t.substr(0, t.find("Frames:")) + "Frames: 1\nFrame Time: 0.0333333\n" +
                                                        t.substr(rows, t.find('\n', rows) + 1 - rows));
  }
  const std::string out = " --out " + dir + "/p.glb";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--seed -1", "--seed"},
      {"--history-frames 100000", "--history-frames"},
      {"--length 4", "--length"},
      {"--length 61", "--length"},
      {"--then kick:Fly", "Fly"},
      {"--then nope:Walk", "unknown action 'nope'"},
      {"--render " + dir + "/x.jpg", "x.jpg"},
      {"--history " + dir + "/one.bvh", "only 1 frame"},
  };
  for (const auto& [bad, says] : cases) {
    const CliRun r = Ainb("predict --action kick --samples 1 --steps 2" + out + " " + bad);
    EXPECT_NE(r.code, 0) << bad << ": " << r.out;
    EXPECT_NE(r.out.find(says), std::string::npos) << bad << ": " << r.out;
    EXPECT_EQ(r.out.find("MDM"), std::string::npos) << bad << ": ran a model before refusing: " << r.out;
    EXPECT_FALSE(fs::exists(dir + "/p.glb")) << bad;
  }
  // Output over the input is refused, and the input stays as it was.
  const std::string before = ainb::motion::ReadFileBytes(dir + "/walk.bvh");
  const CliRun same = Ainb("convert " + dir + "/walk.bvh " + dir + "/walk.bvh");
  EXPECT_NE(same.code, 0) << same.out;
  EXPECT_NE(same.out.find("refusing to overwrite"), std::string::npos) << same.out;
  EXPECT_EQ(ainb::motion::ReadFileBytes(dir + "/walk.bvh"), before);
}

TEST(Cli, ConvertWithFootLockHoldsPlantedFeet) {
  // BVH in, BVH out, on what the models made: a raw predicted sample (the
  // shipped models' feet slide) loses most of its sliding, same frames.
  const std::string dir = ainb::test::ScratchDir("cli_foot_lock");
  const CliRun p = Ainb("predict --action bow --samples 1 --steps 10 --seed 3 --turn 90 --no-foot-lock --threads 2 --out " + dir +
                        "/raw.glb --bvh " + dir);
  ASSERT_EQ(p.code, 0) << p.out;
  const CliRun r = Ainb("convert " + dir + "/sample_0.bvh " + dir + "/locked.bvh --foot-lock");
  ASSERT_EQ(r.code, 0) << r.out;
  // Sliding before and after, by the same contact rule (the canonical
  // skeleton's thresholds). `ainb info` is not used for this: it estimates
  // each file's floor from its own feet (motion/contact_heights.h), and a
  // lock that lifts swing feet can move that estimate.
  const std::string said = "foot lock: sliding in contact ";
  const size_t at = r.out.find(said);
  ASSERT_NE(at, std::string::npos) << r.out;
  const double before = std::stod(r.out.substr(at + said.size()));
  const double after = std::stod(r.out.substr(r.out.find("-> ", at) + 3));
  EXPECT_GT(before, 15.0) << r.out;
  EXPECT_LT(after, 0.5 * before) << r.out;
  const CliRun locked = Ainb("info " + dir + "/locked.bvh --json"), raw = Ainb("info " + dir + "/sample_0.bvh --json");
  ASSERT_EQ(locked.code, 0) << locked.out;
  const auto jl = nlohmann::json::parse(locked.out.substr(locked.out.find('{')));
  const auto jr = nlohmann::json::parse(raw.out.substr(raw.out.find('{')));
  EXPECT_EQ(jl["frames"], jr["frames"]);
  EXPECT_GT(jr["mean_sliding_cm_s"].get<double>(), 15.0) << raw.out;
  // --heel-pivot holds heels about the floor point below the ankle
  // (motion/foot_lock.h; the maths is FootLock's test): a different lock,
  // still far less sliding; without --foot-lock it is refused.
  const CliRun pivot = Ainb("convert " + dir + "/sample_0.bvh " + dir + "/pivot.bvh --foot-lock --heel-pivot");
  ASSERT_EQ(pivot.code, 0) << pivot.out;
  const size_t pat = pivot.out.find(said);
  ASSERT_NE(pat, std::string::npos) << pivot.out;
  EXPECT_LT(std::stod(pivot.out.substr(pivot.out.find("-> ", pat) + 3)), 0.5 * before) << pivot.out;
  EXPECT_NE(ainb::motion::ReadFileBytes(dir + "/pivot.bvh"), ainb::motion::ReadFileBytes(dir + "/locked.bvh"));
  const CliRun alone = Ainb("convert " + dir + "/sample_0.bvh " + dir + "/never.bvh --heel-pivot");
  EXPECT_NE(alone.code, 0) << alone.out;
  EXPECT_NE(alone.out.find("--foot-lock"), std::string::npos) << alone.out;
  EXPECT_FALSE(fs::exists(dir + "/never.bvh"));
}

// File names are bytes: a name that is not UTF-8 still gets its JSON report
// (the odd bytes shown as U+FFFD), and control bytes in a message are shown
// escaped, never sent raw to the terminal.
TEST(Cli, NonUtf8PathsAndControlBytesAreSafe) {
  const std::string dir = ainb::test::ScratchDir("cli_bytes");
  const std::string odd = dir + "/walk\xff\xfe.bvh";
  ASSERT_EQ(Ainb("convert builtin '" + odd + "'").code, 0);
  const CliRun info = Ainb("info --json '" + odd + "'");
  ASSERT_EQ(info.code, 0) << info.out;
  EXPECT_TRUE(nlohmann::json::accept(info.out)) << info.out;
  const CliRun pred = Ainb("predict --action kick --samples 1 --steps 2 --history '" + odd + "' --out " + dir +
                           "/p.glb --json '" + dir + "/p\xff.json'");
  ASSERT_EQ(pred.code, 0) << pred.out;
  EXPECT_TRUE(nlohmann::json::accept(ainb::motion::ReadFileBytes(dir + "/p\xff.json")));
  const std::string esc = dir + "/bad\x1b[31m.bvh";
  ainb::motion::WriteFileAtomic(esc, "HIERARCHY\nROOT \x1b[31mHips\x07\n{\n");
  const CliRun bad = Ainb("info '" + esc + "'");
  EXPECT_NE(bad.code, 0);
  EXPECT_EQ(bad.out.find('\x1b'), std::string::npos) << "raw escape byte on the terminal";
  EXPECT_EQ(bad.out.find('\x07'), std::string::npos);
  EXPECT_NE(bad.out.find("\\x1b"), std::string::npos) << bad.out;
}

// Learned contacts on the command line: a contact head trained alone onto
// trained weights keeps every other tensor (the prediction's frames), the
// option rules fail in one line, and predict reports whose contacts the
// foot lock held.
TEST(Cli, ContactHeadsTrainOntoTrainedWeights) {
  ExpectCleanFailure(Ainb("train vae --out /tmp/never.safetensors --only-contact-head --w-contact 1"), "--only-contact-head needs --init");
  for (const std::string cmd : {"predict --action kick --out /tmp/never.glb", "eval --out /tmp/never"}) {
    const CliRun r = Ainb(cmd + " --lock-contacts heads");
    EXPECT_NE(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("--lock-contacts: heads not in {rule,model,either}"), std::string::npos) << r.out;
  }
  const std::string dir = ainb::test::ScratchDir("cli_contact_heads");
  const CliRun p = Ainb("predict --action kick --samples 2 --steps 2 --seed 1 --lock-contacts either --out " + dir + "/p.glb --json " +
                        dir + "/p.json");
  ASSERT_EQ(p.code, 0) << p.out;
  const auto j = nlohmann::json::parse(ainb::motion::ReadFileBytes(dir + "/p.json"));
  EXPECT_EQ(j["samples"][0]["foot_lock_contacts"], "either") << "the shipped models have contact heads";
  AINB_REQUIRE_SHARED_DATA(root);
  const std::string data = " --data " + root + " --max-windows 64 --batch 16 --threads 2 --seed 3 --epochs 1";
  for (const std::string kind : {"mdm", "vae"}) {
    SCOPED_TRACE(kind);
    const std::string base = dir + "/" + kind + ".safetensors", head = dir + "/" + kind + "_head.safetensors";
    const std::string size = kind == "mdm" ? " --dim 32 --layers 1 --ffn 64" : " --dim 32 --layers 1 --ffn 64 --latent 8";
    ASSERT_EQ(Ainb("train " + kind + data + size + " --max-steps 2 --out " + base).code, 0);
    const CliRun r = Ainb("train " + kind + data + " --init " + base + " --w-contact 1 --only-contact-head --max-steps 3 --out " + head);
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("contact head on validation: accuracy"), std::string::npos) << r.out;
    const std::string card = ainb::motion::ReadFileBytes(head + ".md");
    EXPECT_NE(card.find("the contact head alone was trained"), std::string::npos) << card;
    // The head's two tensors are added; the rest are the initial file's bytes.
    EXPECT_GT(TensorBytes(head).size(), TensorBytes(base).size());
    EXPECT_NE(TensorBytes(head).find(TensorBytes(base).substr(0, 4096)), std::string::npos);
  }
}
