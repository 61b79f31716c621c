// Studio: the loaded source, sessions, the prediction and its display,
// worker jobs and exports (see studio.h).
#include "app/studio/studio.h"

namespace ainb::studio::detail {

void Studio::LoadSource(const std::string& path) {
  std::unique_ptr<motion::Clip> clip;
  std::string name;
  if (path.empty() || path == "builtin") {
    clip = std::make_unique<motion::Clip>(motion::MakeBuiltinWalk());
    name = "built-in walk";
  } else {
    motion::ImportOptions o;
    o.target_fps = 30.0f;
    clip = std::make_unique<motion::Clip>(motion::ImportClip(path, o).clip);
    name = path;
  }
  if (clip->FrameCount() < 5) throw motion::Error(path + ": only " + std::to_string(clip->FrameCount()) + " frames; a history needs at least 5");
  // The loaded clip's contact overlay at its own feet's heights (motion/contact_heights.h).
  auto prepared = std::make_unique<renderer::PreparedClip>(
      renderer::PreparedClip::Make(*clip, {}, glm::vec3(0.0f), 1.0f, motion::ContactParamsForClip(*clip)));
  // Replace only once everything succeeded: a bad file keeps the previous state.
  worker_->Cancel();
  source_ = std::move(clip);
  source_prepared_ = std::move(prepared);
  source_name_ = name;
  session_.history_path = path.empty() ? "builtin" : path;
  session_.history_end_frame = -1;
  ClearPrediction();
  AddRecentFile(path);
  recent_ = LoadRecentFiles();
  playback_.Reset(source_->FrameCount(), source_->Fps());
  playback_.Play();
  MarkDirty();
}

void Studio::OpenSession(const std::string& path) {
  const StudioSession s = LoadSession(path);
  LoadSource(s.history_path);  // throws (keeping the old state) when the history is gone
  session_ = s;
  session_path_ = path;
  if (session_.has_prediction) {
    session_.has_prediction = false;
    StartPredict();  // re-run: deterministic for the stored seeds; chain + retransition follow in ApplyResult
  }
  dirty_ = false;
}

void Studio::SaveSessionTo(const std::string& path) {
  StudioSession s = session_;
  s.has_prediction = prediction_.has_value();
  SaveSession(path, s);
  session_path_ = path;
  dirty_ = false;
}

std::pair<int, int> Studio::HistoryRange() const {
  const int n = source_->FrameCount();
  const int end = session_.history_end_frame < 0 ? n - 1 : std::min(session_.history_end_frame, n - 1);
  const int count = std::clamp(session_.history_frames, 5, end + 1);
  return {end - count + 1, count};
}

motion::Clip Studio::HistoryClip() const {
  const auto [first, count] = HistoryRange();
  if (count < 5) throw motion::Error("the history needs at least 5 frames before \"now\" (move the playhead later)");
  return source_->Slice(first, count);
}

void Studio::ClearPrediction() {
  raw_prediction_.reset();
  prediction_.reset();
  display_.clear();
  compare_ = CompareView{};
  session_.chain.clear();
  session_.transition_seed = 0;
  session_.transition_gait.clear();
  session_.chosen_sample = 0;
}

const motion::Clip& Studio::Displayed() const {
  return display_.empty() ? *source_ : *display_[std::min<size_t>(session_.chosen_sample, display_.size() - 1)].clip;
}
const renderer::PreparedClip& Studio::DisplayedPrepared() const {
  return display_.empty() ? *source_prepared_ : *display_[std::min<size_t>(session_.chosen_sample, display_.size() - 1)].prepared;
}

void Studio::ApplyFootLock() {
  prediction_ = raw_prediction_;
  if (prediction_ && session_.foot_lock)
    for (ml::PredictedSample& s : prediction_->samples) {
      s.clip = ml::LockSample(s).clip;
      s.transition_sliding = motion::AnalyzeContacts(s.clip.Slice(s.history_frames, s.transition_frames)).stats;
    }
  RebuildDisplay();
}

void Studio::RebuildDisplay() {
  display_.clear();
  if (!prediction_) {
    playback_.Reset(source_->FrameCount(), source_->Fps());
    return;
  }
  const motion::Clip prefix = source_->Slice(0, std::max(prefix_frames_, 1));
  for (const ml::PredictedSample& s : prediction_->samples) {
    DisplaySample d;
    d.clip = std::make_unique<motion::Clip>(prefix_frames_ > 0 ? motion::ConcatClips({&prefix, &s.clip}, "prediction") : s.clip);
    for (const ml::PredictedSegment& seg : s.segments) {
      const bool first_history = seg.name == "history" && seg.first == 0;
      // The source before the history window counts as history too.
      d.segments.push_back({renderer::SegmentKindNamed(seg.name), first_history ? 0 : seg.first + prefix_frames_,
                            first_history ? seg.count + prefix_frames_ : seg.count});
    }
    d.prepared = std::make_unique<renderer::PreparedClip>(renderer::PreparedClip::Make(*d.clip, d.segments));
    d.ghost = std::make_unique<renderer::PreparedClip>(*d.prepared);  // same FK and contacts, translucent
    d.ghost->opacity = 0.3f;
    display_.push_back(std::move(d));
  }
  session_.chosen_sample = std::clamp(session_.chosen_sample, 0, static_cast<int>(display_.size()) - 1);
  playback_.Reset(Displayed().FrameCount(), Displayed().Fps());
  RebuildCompare();
}

void Studio::RebuildCompare() {
  compare_ = CompareView{};
  if (session_.compare == "none" || display_.empty() || !prediction_) return;
  const ml::PredictedSample& s = prediction_->samples[session_.chosen_sample];
  int tr = -1;
  for (int i = 0; i < static_cast<int>(s.segments.size()); ++i)
    if (s.segments[i].name == "transition") tr = i;
  if (tr < 1 || tr + 1 >= static_cast<int>(s.segments.size())) return;
  const motion::Clip& full = *display_[session_.chosen_sample].clip;
  const int t_first = s.segments[tr].first + prefix_frames_, t_count = s.segments[tr].count;
  const motion::Clip before = full.Slice(0, t_first);
  const motion::Clip after = full.Slice(t_first + t_count, full.FrameCount() - t_first - t_count);
  const motion::Clip tr_clip = motion::MakeTransition(motion::ParseTransitionMethod(session_.compare), before, after, t_count);
  compare_.method = session_.compare;
  compare_.clip = std::make_unique<motion::Clip>(motion::ConcatClips({&before, &tr_clip, &after}, "compare"));
  compare_.sliding = motion::AnalyzeContacts(tr_clip).stats;
  // Beside the AinB body, 1 m to the right of the history's last heading.
  const float yaw = motion::RootHeadingRad(full, std::max(t_first - 1, 0));
  const glm::vec3 right(-std::cos(yaw), 0.0f, std::sin(yaw));
  compare_.prepared = std::make_unique<renderer::PreparedClip>(
      renderer::PreparedClip::Make(*compare_.clip, display_[session_.chosen_sample].segments, right * 1.0f, 0.45f));
}

// --------------------------------------------------------------- prediction

void Studio::LoadModels() {
  const ml::PredictorFiles files = ml::ResolvePredictorFiles(opt_.model_dir, opt_.mdm, opt_.vae, opt_.sampler);
  try {
    predictor_ = ml::Predictor::Load(files.mdm, files.vae, files.sampler);
    actions_ = predictor_->Actions();
    model_status_ = std::filesystem::path(files.mdm).filename().string() + " + " + std::filesystem::path(files.vae).filename().string() +
                    (predictor_->HasSampler() ? " + sampler" : "");
  } catch (const std::exception& e) {
    predictor_.reset();
    model_status_ = std::string("models not loaded: ") + e.what();
    ShowError(model_status_);
  }
}

ml::PredictOptions Studio::MakePredictOptions(const StudioSession& s) const {
  ml::PredictOptions o;
  o.samples = s.samples;
  o.diffusion_steps = s.diffusion_steps;
  // A fixed scale only applies to a model trained for guidance.
  o.guidance = s.auto_guidance || !(predictor_ && predictor_->SupportsGuidance()) ? NAN : s.guidance;
  o.seed = s.seed;
  o.turn_deg = s.random_turn ? NAN : s.turn_deg;
  o.distance_m = s.auto_distance ? NAN : s.distance_m;
  o.use_sampler = s.use_sampler;
  return o;
}

void Studio::StartPredict() {
  if (!predictor_) return ShowError("cannot predict: " + model_status_);
  if (session_.action.empty() && !actions_.empty()) session_.action = actions_[0];
  motion::Clip history = HistoryClip();
  const StudioSession request = session_;
  const int prefix = HistoryRange().first;
  ml::Predictor* p = predictor_.get();
  worker_->Start([p, history, request, prefix, this_opts = MakePredictOptions(request)](const JobContext& ctx) {
    ml::PredictOptions o = this_opts;
    o.progress = [&ctx](const std::string& stage, int k, int n) { return ctx.Report(stage, k, n); };
    JobOutput out;
    out.request = request;
    out.prefix_frames = prefix;
    out.prediction = p->Predict(history, request.action, GaitOrThrow(request.gait), o);
    // A session re-run: the regenerated transitions and chained stages too.
    if (!request.transition_gait.empty() || request.transition_seed > 0) {
      const motion::Gait g = GaitOrThrow(request.transition_gait.empty() ? request.gait : request.transition_gait);
      for (size_t i = 0; i < out.prediction.samples.size(); ++i)
        out.prediction.samples[i] = p->Retransition(out.prediction.samples[i], g, request.transition_seed + i, o);
    }
    for (const ChainedStage& st : request.chain) {
      ml::PredictOptions co = o;
      co.seed = st.seed;
      const int from = std::min<int>(st.from_sample, static_cast<int>(out.prediction.samples.size()) - 1);
      ml::Prediction next = p->Continue(out.prediction.samples[from], st.action, GaitOrThrow(st.gait), co);
      next.mdm_ms += out.prediction.mdm_ms;
      next.vae_ms += out.prediction.vae_ms;
      out.prediction = std::move(next);
    }
    return out;
  });
}

void Studio::StartRetransition(const std::string& gait) {
  if (!predictor_ || !prediction_) return;
  StudioSession request = session_;
  request.transition_seed = session_.transition_seed + 1000 + session_.seed;  // a new z
  request.transition_gait = gait;
  const ml::Prediction current = *raw_prediction_;  // the models' own targets, re-locked after
  ml::Predictor* p = predictor_.get();
  worker_->Start([p, current, request, o = MakePredictOptions(request)](const JobContext& ctx) {
    JobOutput out;
    out.kind = JobOutput::Kind::kRetransition;
    out.request = request;
    out.prediction = current;
    const motion::Gait g = GaitOrThrow(request.transition_gait.empty() ? request.gait : request.transition_gait);
    const int n = static_cast<int>(current.samples.size());
    for (int i = 0; i < n; ++i) {
      if (!ctx.Report("transition", i, n)) throw ml::PredictionCancelled();
      out.prediction.samples[i] = p->Retransition(current.samples[i], g, request.transition_seed + i, o);
    }
    return out;
  });
}

void Studio::StartChain(const std::string& action, const std::string& gait) {
  if (!predictor_ || !prediction_) return;
  StudioSession request = session_;
  ChainedStage st{action, gait, session_.seed + 7919ull * (session_.chain.size() + 1), session_.chosen_sample};
  request.chain.push_back(st);
  const ml::PredictedSample from = prediction_->samples[session_.chosen_sample];
  ml::Predictor* p = predictor_.get();
  worker_->Start([p, from, st, request, base = MakePredictOptions(request)](const JobContext& ctx) {
    ml::PredictOptions o = base;
    o.seed = st.seed;
    o.progress = [&ctx](const std::string& stage, int k, int n) { return ctx.Report(stage, k, n); };
    JobOutput out;
    out.kind = JobOutput::Kind::kChain;
    out.request = request;
    out.prediction = p->Continue(from, st.action, GaitOrThrow(st.gait), o);
    return out;
  });
}

void Studio::PollWorker() {
  if (worker_->State() == JobState::kFailed) {
    const std::string e = worker_->Error();
    worker_->DismissError();
    job_failure_ = e;  // cancellations end idle, never here (typed: motion::Cancelled)
    ShowError("prediction failed: " + e);
  }
  if (auto r = worker_->TakeResult()) ApplyResult(std::move(*r));
}

void Studio::ApplyResult(JobOutput out) {
  if (out.kind == JobOutput::Kind::kPredict) {
    prefix_frames_ = out.prefix_frames;
    const int chosen = session_.chosen_sample;
    session_.action = out.request.action;
    session_.chain = out.request.chain;
    session_.transition_seed = out.request.transition_seed;
    session_.transition_gait = out.request.transition_gait;
    session_.chosen_sample = std::min(chosen, static_cast<int>(out.prediction.samples.size()) - 1);
  } else {
    session_.chain = out.request.chain;
    session_.transition_seed = out.request.transition_seed;
    session_.transition_gait = out.request.transition_gait;
    if (out.kind == JobOutput::Kind::kChain) session_.chosen_sample = 0;
  }
  raw_prediction_ = std::move(out.prediction);
  session_.has_prediction = true;
  ApplyFootLock();
  playback_.Stop();
  playback_.Play();
  MarkDirty();
}

// ------------------------------------------------------------------ exports

void Studio::ExportGlb(const std::string& path, bool per_segment) {
  std::vector<motion::Clip> keep;  // clips the animations point at
  std::vector<std::pair<std::string, std::vector<motion::GltfAnimation::Segment>>> meta;
  std::vector<int> which;
  if (display_.empty()) {
    which.push_back(-1);
  } else if (session_.show_all_samples) {
    for (int i = 0; i < static_cast<int>(display_.size()); ++i) which.push_back(i);
  } else {
    which.push_back(session_.chosen_sample);
  }
  for (int i : which) {
    const motion::Clip& c = i < 0 ? *source_ : *display_[i].clip;
    std::vector<renderer::ClipSegment> segs =
        i < 0 ? std::vector<renderer::ClipSegment>{{renderer::SegmentKind::kHistory, 0, c.FrameCount()}} : display_[i].segments;
    const std::string base = i < 0 ? std::string("history") : "sample_" + std::to_string(i);
    if (per_segment) {
      for (size_t k = 0; k < segs.size(); ++k) {
        keep.push_back(c.Slice(segs[k].first, segs[k].count));
        meta.push_back({base + "_" + std::to_string(k) + "_" + renderer::SegmentName(segs[k].kind),
                        {{renderer::SegmentName(segs[k].kind), 0, segs[k].count}}});
      }
    } else {
      keep.push_back(c);
      std::vector<motion::GltfAnimation::Segment> s;
      for (const auto& seg : segs) s.push_back({renderer::SegmentName(seg.kind), seg.first, seg.count});
      meta.push_back({base, s});
    }
  }
  std::vector<motion::GltfAnimation> anims;
  for (size_t k = 0; k < keep.size(); ++k) anims.push_back({meta[k].first, &keep[k], meta[k].second});
  const motion::GltfSkinnedMesh body = renderer::ToGltfMesh(bodies_.For(keep[0].GetSkeleton()));
  motion::WriteGlbFile(path, anims, {&body});
  std::printf("wrote %s (%zu animation(s))\n", path.c_str(), anims.size());
}

void Studio::ExportBvh(const std::string& path) {
  motion::WriteBvhFile(Displayed(), path);
  std::printf("wrote %s\n", path.c_str());
}

void Studio::WriteFilmstrip(const std::string& path) {
  renderer::Scene scene;
  const renderer::PreparedClip& pc = DisplayedPrepared();
  renderer::OverlayOptions ov = overlays_;
  ov.ghost_count = 0;
  const float spread = renderer::AddFilmstrip(scene, pc, 10, ov, bodies_);
  renderer::FinishScene(scene, {&pc}, ov);
  const int w = surface_->Width(), h = surface_->Height();
  const renderer::Camera cam = renderer::FilmstripCamera(scene, pc, static_cast<float>(w) / h, spread);
  ImGuiContext* studio_ui = ImGui::GetCurrentContext();
  renderer::OffscreenUi ui;
  const std::vector<uint8_t> px = renderer::RenderSceneToPixels(*gl_, ui, scene, cam, w, h);
  ImGui::SetCurrentContext(studio_ui);
  renderer::WritePng(path, w, h, px);
  std::printf("wrote %s\n", path.c_str());
}

// ----------------------------------------------------------------------- UI

}  // namespace ainb::studio::detail
