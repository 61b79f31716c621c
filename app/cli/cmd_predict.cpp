// `ainb predict`: the two-stage prediction from a history clip.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cli/commands.h"
#include "app/cli/options.h"
#include "ml/predictor.h"
#include "ml/runtime.h"
#include "motion/bvh.h"
#include "motion/contacts.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/foot_lock.h"
#include "motion/gltf_export.h"
#include "motion/placement.h"
#include "renderer/clip_view.h"
#include "renderer/render_job.h"
#include "renderer/surface.h"

namespace ainb::cli {
namespace {

struct PredictArgs {
  std::string history = "builtin", action, transition = "Walk", out, bvh_dir, json, render, models, mdm, vae, sampler;
  bool no_sampler = false, no_join_correction = false, no_foot_lock = false;
  std::string lock_contacts = ml::LockContactSourceName(ml::kDefaultLockContacts);
  ClipReadArgs read;
  std::vector<std::string> then;
  int history_frames = 10, history_end = -1, samples = 10, steps = ml::kDefaultDiffusionSteps, length = 0, threads = 0;
  uint64_t seed = 0;
  double turn = NAN, distance = NAN, guidance = NAN, eta = ml::kDefaultDdimEta;
};

motion::Gait ParseGaitOrThrow(const std::string& s) {
  const auto g = motion::ParseGait(s);
  if (!g) throw motion::Error("unknown transition '" + s + "' (valid: Walk, Jog, Run, Step)");
  return *g;
}

void RunPredict(const PredictArgs& a) {
  // Validate outputs before any work, so a bad path costs nothing.
  if (motion::FileExtension(a.out) != ".glb") throw motion::FileError(a.out, "--out must be a .glb file");
  auto check_dir = [](const std::string& path) {
    const std::filesystem::path p(path);
    std::error_code ec;
    const auto dir = p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
    if (!std::filesystem::is_directory(dir, ec)) throw motion::FileError(path, "cannot write: folder '" + dir.string() + "' does not exist");
  };
  check_dir(a.out);
  if (!a.json.empty()) check_dir(a.json);
  if (!a.render.empty()) {
    if (motion::FileExtension(a.render) != ".png") throw motion::FileError(a.render, "--render writes a PNG: name it .png");
    check_dir(a.render);
  }
  std::error_code ec;
  if (!a.bvh_dir.empty() && !std::filesystem::is_directory(a.bvh_dir, ec))
    throw motion::FileError(a.bvh_dir, "--bvh folder does not exist");
  for (const std::string* out : {&a.out, &a.json, &a.render}) RefuseOverwritingInput(*out, a.history);
  // Every stage's gait up front (the actions once the MDM's vocabulary is known).
  std::vector<std::pair<std::string, motion::Gait>> stages = {{a.action, ParseGaitOrThrow(a.transition)}};
  for (const std::string& t : a.then) {
    const size_t colon = t.find(':');
    if (colon == std::string::npos) throw motion::Error("--then wants ACTION:GAIT, got '" + t + "'");
    stages.push_back({t.substr(0, colon), ParseGaitOrThrow(t.substr(colon + 1))});
  }

  ml::SetThreads(a.threads);
  const ml::PredictorFiles files = ml::ResolvePredictorFiles(a.models, a.mdm, a.vae, a.sampler, !a.no_sampler);
  const auto predictor = ml::Predictor::Load(files.mdm, files.vae, files.sampler);
  const int context = predictor->ContextFrames();
  for (const auto& stage : stages) predictor->RequireAction(stage.first);
  if (a.length != 0 && (a.length < context || a.length > predictor->TargetFrames()))
    throw motion::Error("--length must be 0 (the target model's window, " + std::to_string(predictor->TargetFrames()) + " frames) or " +
                        std::to_string(context) + ".." + std::to_string(predictor->TargetFrames()) + " frames, got " +
                        std::to_string(a.length));

  // The history: --history-frames frames ending at --history-end.
  const motion::Clip full = LoadClipArg(a.history, a.read, true).clip;
  const int end = a.history_end < 0 ? full.FrameCount() - 1 : a.history_end;
  if (end >= full.FrameCount())
    throw motion::Error(a.history + ": --history-end " + std::to_string(end) + " is past the clip's last frame " +
                        std::to_string(full.FrameCount() - 1));
  const int frames = std::min(a.history_frames, end + 1);
  if (end + 1 < context)
    throw motion::Error(a.history + ": only " + std::to_string(end + 1) + " frame(s) up to the history's end; a prediction needs " +
                        std::to_string(context) + " (at 30 fps)");
  if (frames < context) throw motion::Error("--history-frames must be at least " + std::to_string(context));
  const motion::Clip history = full.Slice(end + 1 - frames, frames);

  ml::PredictOptions o;
  o.samples = a.samples;
  o.diffusion_steps = a.steps;
  o.ddim_eta = a.eta;
  o.guidance = a.guidance;
  o.seed = a.seed;
  o.turn_deg = static_cast<float>(a.turn);
  o.distance_m = static_cast<float>(a.distance);
  o.target_frames = a.length;
  o.correct_joins = !a.no_join_correction;
  int last_pct = -1;
  o.progress = [&](const std::string& stage, int k, int n) {
    const int pct = n ? 100 * k / n : 100;
    if (pct / 10 != last_pct / 10 || k == n) std::fprintf(stderr, "\r%s %d/%d   ", stage.c_str(), k, n);
    last_pct = pct;
    return true;
  };
  ml::Prediction p = predictor->PredictChain(history, stages, o);
  std::fprintf(stderr, "\n");
  // Foot lock (motion/foot_lock.h) on everything after the history, with the
  // models' own contacts where they have contact heads (ml/contact_head.h)
  // and the height/speed rule elsewhere (--lock-contacts rule: the rule
  // everywhere); the raw model output stays measurable in the report.
  struct Feet {
    motion::SlidingStats transition_raw, target_raw, transition, target;
    int unreachable_frames = 0;
  };
  auto part = [](const motion::Clip& c, const ml::PredictedSample& s, motion::SegmentKind kind) {
    for (const auto& seg : s.segments)
      if (seg.kind == kind) return motion::AnalyzeContacts(c.Slice(seg.first, seg.count)).stats;
    return motion::SlidingStats{};
  };
  std::vector<Feet> feet(p.samples.size());
  for (size_t i = 0; i < p.samples.size(); ++i) {
    ml::PredictedSample& s = p.samples[i];
    feet[i].transition_raw = feet[i].transition = part(s.clip, s, motion::SegmentKind::kTransition);
    feet[i].target_raw = feet[i].target = part(s.clip, s, motion::SegmentKind::kTarget);
    if (a.no_foot_lock) continue;
    motion::FootLockResult locked = ml::LockSample(s, {}, ml::ParseLockContactSource(a.lock_contacts));
    s.clip = std::move(locked.clip);
    feet[i].unreachable_frames = locked.unreachable_frames;
    feet[i].transition = part(s.clip, s, motion::SegmentKind::kTransition);
    feet[i].target = part(s.clip, s, motion::SegmentKind::kTarget);
  }

  std::vector<motion::GltfAnimation> anims;
  for (size_t i = 0; i < p.samples.size(); ++i) {
    motion::GltfAnimation an{"sample_" + std::to_string(i), &p.samples[i].clip, {}};
    an.segments = p.samples[i].segments;
    anims.push_back(an);
  }
  // With the built-in body, skinned, so the file shows a person in any viewer.
  renderer::BodyLibrary bodies;
  const motion::GltfSkinnedMesh body = renderer::ToGltfMesh(bodies.For(p.samples[0].clip.GetSkeleton()));
  motion::WriteGlbFile(a.out, anims, {&body});
  std::vector<std::string> bvh_paths;  // written here, listed in the report
  if (!a.bvh_dir.empty())
    for (size_t i = 0; i < p.samples.size(); ++i) {
      bvh_paths.push_back(a.bvh_dir + "/sample_" + std::to_string(i) + ".bvh");
      motion::WriteBvhFile(p.samples[i].clip, bvh_paths.back());
    }
  if (!a.render.empty()) {
    renderer::OffscreenRenderer r(1280, 720, "", 4);
    renderer::RenderRequest req;
    std::vector<renderer::ClipSegment> segs;
    segs = p.samples[0].segments;
    req.clips.push_back({&p.samples[0].clip, segs, glm::vec3(0.0f), 1.0f});
    req.filmstrip_every = 8;
    req.filmstrip_spread_m = 0.0f;
    req.overlays = renderer::ParseOverlays("trajectory,slide");
    renderer::WritePng(a.render, 1280, 720, r.Render(req));
  }
  // The report last: it lists a complete set (a run killed before it leaves
  // no report claiming outputs that are not all there).
  if (!a.json.empty()) {
    nlohmann::ordered_json j;
    j["glb"] = std::filesystem::absolute(a.out).string();  // `ainb render --prediction REPORT.json` follows this
    // The manifest of what this run wrote (all complete once the report exists).
    j["bvh"] = nlohmann::ordered_json::array();
    for (const std::string& b : bvh_paths) j["bvh"].push_back(std::filesystem::absolute(b).string());
    j["render"] = a.render.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(std::filesystem::absolute(a.render).string());
    j["history"] = a.history;
    j["history_frames"] = {end + 1 - frames, end};
    j["action"] = a.action;
    j["transition"] = a.transition;
    j["seed"] = a.seed;
    j["diffusion_steps"] = a.steps;
    j["ddim_eta"] = a.eta;
    j["guidance"] = std::isnan(a.guidance) ? predictor->DefaultGuidance() : a.guidance;
    j["diversity_sampler"] = predictor->HasSampler();
    j["join_correction"] = !a.no_join_correction;
    j["foot_lock"] = !a.no_foot_lock;
    j["timings_ms"] = {{"target_mdm", p.mdm_ms}, {"transition_vae", p.vae_ms}, {"total", p.total_ms}};
    for (const auto& s : p.samples) {
      nlohmann::ordered_json js;
      for (const auto& seg : s.segments) js["segments"].push_back({{"name", motion::SegmentName(seg.kind)}, {"first", seg.first}, {"count", seg.count}});
      js["placement"] = {{"turn_deg", s.turn_deg}, {"distance_m", s.distance_m}, {"default_distance", std::isnan(a.distance)}};
      // The ground speeds at the last transition's ends, the ones the
      // default distance follows (motion::DefaultPlacementDistanceM).
      if (const int t = ml::LastTransitionSegment(s); t >= 0) {
        const motion::Segment& tr = s.segments[t];
        const int target_first = tr.first + tr.count;
        const motion::PlacementSpeeds ends = motion::TransitionEndSpeeds(
            s.clip, tr.first - 1, s.clip.Slice(target_first, s.clip.FrameCount() - target_first));
        js["placement"]["history_speed_m_s"] = ends.history_m_s;
        js["placement"]["target_speed_m_s"] = ends.target_m_s;
      }
      js["transition_heading_change_deg"] = s.transition_heading_change_deg;
      js["raw_join_gap_m"] = {{"start", s.raw_start_gap_m}, {"end", s.raw_end_gap_m}};
      const Feet& ft = feet[j["samples"].size()];
      auto stats = [](const motion::SlidingStats& st) {
        return nlohmann::ordered_json{{"mean_sliding_cm_s", st.mean_sliding_cm_s}, {"skating_ratio", st.skating_ratio},
                                      {"contact_frames_left", st.contact_frames_left},
                                      {"contact_frames_right", st.contact_frames_right}};
      };
      js["foot_lock"] = !a.no_foot_lock;
      // Whose contacts the lock held (ml::LockContactSource; "rule" when the models have no contact heads).
      if (!a.no_foot_lock) js["foot_lock_contacts"] = s.model_contact.empty() ? "rule" : a.lock_contacts;
      js["transition_sliding"] = stats(ft.transition);          // what was written
      js["transition_sliding_raw"] = stats(ft.transition_raw);  // the model's own frames
      js["target_sliding"] = stats(ft.target);
      js["target_sliding_raw"] = stats(ft.target_raw);
      js["foot_lock_unreachable_frames"] = ft.unreachable_frames;
      j["samples"].push_back(js);
    }
    motion::WriteFileAtomic(a.json, motion::JsonText(j) + "\n");
  }
  std::printf("wrote %s: %zu samples of %d frames (history %d + transition %d + target %d), MDM %.0f ms, VAE %.0f ms\n",
              a.out.c_str(), p.samples.size(), p.samples[0].clip.FrameCount(), p.samples[0].history_frames,
              p.samples[0].transition_frames, p.samples[0].target_frames, p.mdm_ms, p.vae_ms);
}

}  // namespace

void AddPredictCommand(CLI::App& app) {
  auto a = std::make_shared<PredictArgs>();
  CLI::App* cmd = app.add_subcommand("predict", "Predict S futures: MDM target for the action, AinB-VAE transition in the gait");
  cmd->add_option("--history", a->history, "History clip (BVH / AMASS npz / glb; default: the built-in walk)");
  cmd->add_option("--history-frames", a->history_frames, "History length in frames (30 fps)")->check(CLI::Range(1, 1800));
  cmd->add_option("--history-end", a->history_end, "Last history frame (default: the clip's last): the 'now'")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--action", a->action, "Future action (the MDM's vocabulary; an unknown name lists them)")->required();
  cmd->add_option("--transition", a->transition, "Transition gait: Walk, Jog, Run or Step");
  cmd->add_option("--turn", a->turn, "Target heading change, degrees (+ = left; default: random per sample in +-90)")
      ->check(FiniteIn(-180.0, 180.0));
  cmd->add_option("--distance", a->distance, "Target distance, metres (default: the history's speed ramping to the target's over the transition, at least a third of the gait's, along the arc of the turn)")
      ->check(FiniteIn(0.0, 20.0));
  cmd->add_option("--samples", a->samples, "Number of futures")->check(CLI::Range(1, 64));
  cmd->add_option("--steps", a->steps, "Diffusion steps (1000 = full DDPM)")->check(CLI::Range(1, 1000));
  cmd->add_option("--eta", a->eta, ml::kDdimEtaHelp)->check(FiniteIn(ml::kMinDdimEta, ml::kMaxDdimEta));
  cmd->add_option("--guidance", a->guidance,
                  "Classifier-free guidance scale for the target (1 = none; default: the MDM's, see its model card)")
      ->check(FiniteIn(0.0, 20.0));
  cmd->add_option("--seed", a->seed, "Random seed (a prediction is reproducible from clip, actions, options, seed)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--length", a->length, "Target length in frames (0 = the MDM's window; else from the models' context to it)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--then", a->then, "Further stages ACTION:GAIT, each continuing the previous prediction");
  cmd->add_option("--out", a->out, "Output .glb (one animation per sample, segments in extras)")->required();
  cmd->add_option("--bvh", a->bvh_dir, "Also write one BVH per sample into this folder");
  cmd->add_option("--json", a->json, "Report: per-sample segments, transition heading change and sliding, timings");
  cmd->add_option("--render", a->render, "Filmstrip PNG of the first sample");
  cmd->add_option("--models", a->models, "Model folder (default assets/models or $AINB_MODEL_DIR)");
  cmd->add_option("--mdm", a->mdm, std::string("MDM weights (default MODELS/") + ml::kMdmFile + ")");
  cmd->add_option("--vae", a->vae, std::string("AinB-VAE weights (default MODELS/") + ml::PredictionVaeFile() + ")");
  cmd->add_option("--sampler", a->sampler,
                  std::string("Diversity sampler weights (default MODELS/") + ml::kSamplerFile + " when present)");
  cmd->add_flag("--no-join-correction", a->no_join_correction,
                "Keep the transition exactly as the model decoded it (joins may jump; the report gives the gaps)");
  cmd->add_option("--lock-contacts", a->lock_contacts,
                  "The foot lock's contacts: rule (the height/speed rule), model (the models' contact heads where they made "
                  "the frames, the rule elsewhere) or either (a contact where either says so)")
      ->check(CLI::IsMember({"rule", "model", "either"}))
      ->capture_default_str();
  cmd->add_flag("--no-foot-lock", a->no_foot_lock,
                "Write the models' raw frames (default: planted feet held by leg IK after the history; the report gives both)");
  cmd->add_flag("--no-sampler", a->no_sampler, "Sample the VAE's prior directly instead of the diversity sampler");
  AddClipReadOptions(cmd, &a->read);
  cmd->add_option("--threads", a->threads, "CPU threads (0 = all cores)")->check(CLI::Range(0, ml::kMaxThreads));
  cmd->callback([a] { RunPredict(*a); });
}

}  // namespace ainb::cli
