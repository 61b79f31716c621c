// `ainb bench`: the speed figures every capability promises, measured on
// this machine from repeated runs.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cstdio>
#include <functional>
#include <set>
#include <sstream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cli/commands.h"
#include "motion/file_util.h"
#include "ml/bench_models.h"
#include "ml/runtime.h"
#include "motion/builtin_clip.h"
#include "motion/foot_lock.h"
#include "motion/bvh.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "renderer/render_job.h"

namespace ainb::cli {
namespace {

// Every key `ainb bench` measures: the model figures (measured by
// ml::BenchModels on the shipped weights) and the rest.
const std::vector<std::string>& ModelBenchKeys() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> all = {"vae_decode_10_ms"};
    for (const int n : ml::kMdmBenchSamples) all.push_back(ml::MdmBenchKey(n));
    for (const char* key : {"mdm_1000steps_1sample_ms", "train_mdm_steps_per_s", "predict_end_to_end_ms", "denoiser_gflops",
                            "machine_gemm_gflops", "retransition_10_ms"})
      all.push_back(key);
    return all;
  }();
  return k;
}
const std::vector<std::string>& BenchKeys() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> all = {"threads", "foot_lock_10_transitions_ms", "bvh_parse_mb_s", "dataset_load_cached_s",
                                    "render_frame_ms", "render_frame_msaa4_ms", "skin_10_bodies_ms", "render_10_bodies_ms",
                                    "filmstrip_10_ms"};
    all.insert(all.end(), ModelBenchKeys().begin(), ModelBenchKeys().end());
    return all;
  }();
  return k;
}

std::string JoinKeys() {
  std::string t;
  for (const std::string& k : BenchKeys()) t += (t.empty() ? "" : ", ") + k;
  return t;
}

struct BenchArgs {
  bool json = false;
  std::string only;
  std::string data;
  int repeats = 5;
  int threads = 0;
};

struct Figure {
  double median = 0, min = 0, max = 0;
};

Figure Summarise(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return Figure{v[v.size() / 2], v.front(), v.back()};
}

double Seconds(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A ~1 MB BVH: the built-in walk on the canonical skeleton, long enough.
std::string MakeBenchBvh() {
  motion::BuiltinWalkParams p;
  p.duration_s = 40.0f;
  std::string text = motion::WriteBvh(motion::MakeBuiltinWalk(p));
  return text;
}

void RunBench(const BenchArgs& a) {
  std::set<std::string> only;
  {
    std::stringstream ss(a.only);
    std::string k;
    while (std::getline(ss, k, ',')) {
      if (k.empty()) continue;
      if (std::find(BenchKeys().begin(), BenchKeys().end(), k) == BenchKeys().end())
        throw motion::Error("bench: unknown key '" + k + "' in --only (known: " + JoinKeys() + ")");
      only.insert(k);
    }
  }
  auto wanted = [&](const std::string& k) { return only.empty() || only.count(k); };
  nlohmann::ordered_json out;
  auto report = [&](const std::string& key, const Figure& f, const char* unit) {
    out[key] = {{"median", f.median}, {"min", f.min}, {"max", f.max}};
    if (!a.json) std::printf("%-26s median %10.3f  min %10.3f  max %10.3f  %s\n", key.c_str(), f.median, f.min, f.max, unit);
  };
  const int threads = ml::SetThreads(a.threads);
  if (wanted("threads")) {
    out["threads"] = threads;
    out["gemm"] = ml::GemmBackend();
    if (!a.json) std::printf("%-26s %d (models multiply with %s)\n", "threads", threads, ml::GemmBackend().c_str());
  }
  if (wanted("foot_lock_10_transitions_ms")) {
    // The foot lock on 10 windows of 5 + 40 + 5 frames with both contexts
    // fixed (as after an in-betweening), contacts by the rule included.
    const motion::Clip walk = motion::MakeBuiltinWalk();
    std::vector<motion::Clip> windows;
    for (int i = 0; i < 10; ++i) windows.push_back(walk.Slice(i * 12, 50));
    std::vector<double> ms;
    for (int r = 0; r < std::max(a.repeats, 1); ++r)
      ms.push_back(1e3 * Seconds([&] {
        for (const motion::Clip& w : windows) motion::LockFeet(w, 5, {}, {}, 45);
      }));
    report("foot_lock_10_transitions_ms", Summarise(ms), "ms (10 x 40-frame transitions, contacts + leg IK)");
  }
  if (wanted("bvh_parse_mb_s")) {
    const std::string text = MakeBenchBvh();
    std::vector<double> rates;
    for (int r = 0; r < a.repeats; ++r) {
      const double s = Seconds([&] { motion::ParseBvh(text, "bench.bvh"); });
      rates.push_back(text.size() / 1e6 / s);
    }
    report("bvh_parse_mb_s", Summarise(rates), "MB/s (1 MB BVH)");
  }
  if (wanted("dataset_load_cached_s")) {
    motion::DatasetOptions o;
    o.root = a.data;
    try {
      motion::LoadDataset(o);  // builds the cache when absent
      std::vector<double> secs;
      for (int r = 0; r < std::min(a.repeats, 3); ++r) secs.push_back(Seconds([&] { motion::LoadDataset(o); }));
      report("dataset_load_cached_s", Summarise(secs), "s (all clips, from cache)");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "ainb bench: skipping dataset_load_cached_s: %s\n", e.what());
    }
  }
  if (wanted("render_frame_ms") || wanted("filmstrip_10_ms") || wanted("render_frame_msaa4_ms") ||
      wanted("skin_10_bodies_ms") || wanted("render_10_bodies_ms")) {
    try {
      renderer::OffscreenRenderer r(1280, 720);
      const motion::Clip walk = motion::MakeBuiltinWalk();
      renderer::RenderRequest req;
      req.clips.push_back({&walk, {}, glm::vec3(0.0f), 1.0f});
      if (wanted("render_frame_ms")) {
        req.overlays = renderer::ParseOverlays("all");
        req.frame = 0;
        r.Render(req);  // body generation and shader compilation happen once, here
        std::vector<double> ms;
        for (int k = 0; k < std::max(a.repeats, 10); ++k) {
          req.frame = (k * 7) % walk.FrameCount();
          ms.push_back(Seconds([&] { r.Render(req); }) * 1e3);
        }
        report("render_frame_ms", Summarise(ms), "ms (1280x720 offscreen, one body, all overlays)");
      }
      if (wanted("render_frame_msaa4_ms")) {
        renderer::OffscreenRenderer aa(1280, 720, "", 4);
        req.overlays = renderer::ParseOverlays("all");
        req.frame = 0;
        aa.Render(req);
        std::vector<double> ms;
        for (int k = 0; k < a.repeats; ++k) ms.push_back(Seconds([&] { aa.Render(req); }) * 1e3);
        report("render_frame_msaa4_ms", Summarise(ms), "ms (the same with 4x MSAA, as `ainb render` stills)");
      }
      if (wanted("skin_10_bodies_ms") || wanted("render_10_bodies_ms")) {
        // Ten samples side by side: CPU skinning alone, and the whole frame.
        renderer::RenderRequest ten;
        ten.overlays = renderer::ParseOverlays("contacts");
        for (int i = 0; i < 10; ++i) ten.clips.push_back({&walk, {}, glm::vec3(1.2f * i, 0.0f, 0.0f), 1.0f});
        renderer::BodyLibrary lib;
        std::vector<renderer::PreparedClip> prepared;
        for (const auto& c : ten.clips) prepared.push_back(renderer::PreparedClip::Make(*c.clip, {}, c.offset_m));
        std::vector<double> skin, frame;
        for (int k = 0; k <= a.repeats; ++k) {
          renderer::Scene scene;
          const double s = Seconds([&] {
            for (const auto& p : prepared) renderer::AddFrame(scene, p, k * 5, ten.overlays, lib);
          });
          if (k) skin.push_back(s * 1e3);  // k = 0 builds the body
        }
        if (wanted("skin_10_bodies_ms")) report("skin_10_bodies_ms", Summarise(skin), "ms (CPU skinning + scene of 10 bodies)");
        if (wanted("render_10_bodies_ms")) {
          r.Render(ten);
          for (int k = 0; k < a.repeats; ++k) frame.push_back(Seconds([&] { r.Render(ten); }) * 1e3);
          report("render_10_bodies_ms", Summarise(frame), "ms (1280x720 offscreen on llvmpipe, 10 bodies)");
        }
      }
      if (wanted("filmstrip_10_ms")) {
        req.overlays = renderer::ParseOverlays("trajectory");
        req.filmstrip_every = (walk.FrameCount() + 9) / 10;  // 10 poses
        r.Render(req);
        std::vector<double> ms;
        for (int k = 0; k < a.repeats; ++k) ms.push_back(Seconds([&] { r.Render(req); }) * 1e3);
        report("filmstrip_10_ms", Summarise(ms), "ms (1280x720 offscreen, 10 poses)");
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "ainb bench: skipping render figures: %s\n", e.what());
    }
  }
  // Model figures on the shipped weights.
  bool any_model = false;
  for (const auto& k : ModelBenchKeys()) any_model = any_model || wanted(k);
  if (any_model) {
    try {
      ml::ModelBenchOptions mo;
      mo.repeats = a.repeats;
      mo.want = [&](const std::string& k) { return wanted(k); };
      mo.glb_path = (std::filesystem::temp_directory_path() / "ainb-bench-predict.glb").string();
      for (const auto& [key, values] : ml::BenchModels(mo)) {
        if (key == "denoiser_gflops" || key == "machine_gemm_gflops") report(key, Summarise(values), "GFLOP/s");
        else if (key == "train_mdm_steps_per_s") report(key, Summarise(values), "steps/s (batch 64)");
        else report(key, Summarise(values), "ms");
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "ainb bench: skipping model figures: %s\n", e.what());
    }
  }
  if (a.json) std::printf("%s\n", motion::JsonText(out).c_str());
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  auto args = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench", "Measure the speed figures (median/min/max of repeated runs)");
  cmd->add_flag("--json", args->json, "Print one JSON object {key: {median, min, max}}");
  cmd->add_option("--only", args->only, "Comma-separated keys to run (" + JoinKeys() + ")");
  cmd->add_option("--data", args->data, "Data folder for dataset figures (default: ../shared/data/bandai-namco)");
  cmd->add_option("--repeats", args->repeats, "Runs per figure")->check(CLI::Range(1, 100));
  cmd->add_option("--threads", args->threads, "LibTorch threads (0 = all cores)")->check(CLI::Range(0, ml::kMaxThreads));
  cmd->callback([args] { RunBench(*args); });
}

}  // namespace ainb::cli
