#include "app/studio/document.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "motion/builtin_clip.h"
#include "motion/bvh.h"
#include "motion/contact_heights.h"
#include "motion/error.h"
#include "motion/foot_lock.h"
#include "motion/gltf_export.h"
#include "motion/import.h"
#include "motion/kinematics.h"
#include "motion/placement.h"
#include "motion/transitions.h"
#include "renderer/body.h"

namespace ainb::studio {

motion::Gait GaitOrThrow(const std::string& name) {
  const auto g = motion::ParseGait(name);
  if (!g) throw motion::Error("unknown gait '" + name + "' (valid: Walk, Jog, Run, Step)");
  return *g;
}

namespace {

double NumberOrThrow(const std::string& key, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
    throw motion::Error(key + " expects a number, got '" + text + "'");
  return v;
}

int IntOrThrow(const std::string& key, const std::string& text) {
  const double v = NumberOrThrow(key, text);
  if (v != std::floor(v) || std::fabs(v) > 2e9) throw motion::Error(key + " expects a whole number, got '" + text + "'");
  return static_cast<int>(v);
}

template <typename T>
T InRange(const SettingRange<T>& range, T value, const std::string& key, const std::string& text) {
  if (!range.Contains(value)) throw motion::Error(key + " must be " + range.Text() + " (got '" + text + "')");
  return value;
}

bool OnOff(const std::string& key, const std::string& text) {
  if (text != "on" && text != "off") throw motion::Error(key + " is on or off (got '" + text + "')");
  return text == "on";
}

}  // namespace

StudioDocument::StudioDocument() { LoadSource("builtin"); dirty_ = false; }

void StudioDocument::LoadSource(const std::string& path) {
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
  source_ = std::move(clip);
  source_prepared_ = std::move(prepared);
  source_name_ = name;
  session_.history_path = path.empty() ? "builtin" : path;
  session_.history_end_frame = -1;
  ClearPrediction();
  if (source_name_ != "built-in walk") AddRecentFile(path);
  playback_.Reset(source_->FrameCount(), source_->Fps());
  playback_.Play();
  MarkDirty();
}

bool StudioDocument::OpenSession(const std::string& path) {
  const StudioSession s = LoadSession(path);
  LoadSource(s.history_path);  // throws (keeping the old state) when the history is gone
  session_ = s;
  session_path_ = path;
  const bool rerun = session_.has_prediction;
  session_.has_prediction = false;
  dirty_ = false;
  return rerun;
}

StudioSession StudioDocument::SessionToSave() const {
  StudioSession s = session_;
  s.has_prediction = prediction_.has_value();
  return s;
}

void StudioDocument::SaveSessionTo(const std::string& path) {
  SaveSession(path, SessionToSave());
  session_path_ = path;
  dirty_ = false;
}

void StudioDocument::Set(const std::string& k, const std::string& val) {
  StudioSession& s = session_;
  if (k == "gait") s.gait = motion::GaitNames()[static_cast<int>(GaitOrThrow(val))];
  else if (k == "samples") s.samples = InRange(kSamplesRange, IntOrThrow(k, val), k, val);
  else if (k == "history") s.history_frames = InRange(kHistoryFramesRange, IntOrThrow(k, val), k, val);
  else if (k == "seed") s.seed = static_cast<uint64_t>(InRange(SettingRange<int>{0, 2000000000}, IntOrThrow(k, val), k, val));
  else if (k == "steps") s.diffusion_steps = InRange(kStepsRange, IntOrThrow(k, val), k, val);
  else if (k == "eta") s.ddim_eta = InRange(kEtaRange, static_cast<float>(NumberOrThrow(k, val)), k, val);
  else if (k == "guidance") {
    if (val != "auto") s.guidance = InRange(kGuidanceRange, static_cast<float>(NumberOrThrow(k, val)), k, val);
    s.auto_guidance = val == "auto";
  } else if (k == "turn") {
    StagePlacement& p = s.LastPlacement();
    if (val != "random") p.turn_deg = InRange(kTurnRange, static_cast<float>(NumberOrThrow(k, val)), k, val);
    p.random_turn = val == "random";
  } else if (k == "distance") {
    StagePlacement& p = s.LastPlacement();
    if (val != "auto") p.distance_m = InRange(kDistanceRange, static_cast<float>(NumberOrThrow(k, val)), k, val);
    p.auto_distance = val == "auto";
  } else if (k == "sampler") s.use_sampler = OnOff(k, val);
  else if (k == "foot_lock") SetFootLock(OnOff(k, val));
  else throw motion::Error("unknown setting '" + k + "'");
  MarkDirty();
}

std::pair<int, int> StudioDocument::HistoryRange() const {
  const int n = source_->FrameCount();
  const int end = session_.history_end_frame < 0 ? n - 1 : std::min(session_.history_end_frame, n - 1);
  const int count = std::clamp(session_.history_frames, 5, end + 1);
  return {end - count + 1, count};
}

motion::Clip StudioDocument::HistoryClip() const {
  const auto [first, count] = HistoryRange();
  if (count < 5) throw motion::Error("the history needs at least 5 frames before \"now\" (move the playhead later)");
  return source_->Slice(first, count);
}

void StudioDocument::SetNow(int frame) {
  session_.history_end_frame = frame < 0 ? -1 : std::max(frame, 4);
  MarkDirty();
}

void StudioDocument::ClearPrediction() {
  ++generation_;
  raw_prediction_.reset();
  prediction_.reset();
  display_.clear();
  compare_ = CompareView{};
  session_.chain.clear();
  session_.transition_seed = 0;
  session_.transition_gait.clear();
  session_.chosen_sample = 0;
}

bool StudioDocument::ApplyResult(JobOutput out) {
  if (out.generation != generation_ || out.prediction.samples.empty()) return false;
  if (out.kind == JobOutput::Kind::kPredict) {
    prefix_frames_ = out.prefix_frames;
    session_.action = out.request.action;
    session_.chosen_sample = std::min(session_.chosen_sample, static_cast<int>(out.prediction.samples.size()) - 1);
  } else if (out.kind == JobOutput::Kind::kChain) {
    session_.chosen_sample = 0;
  } else if (out.kind == JobOutput::Kind::kPlaceTarget) {
    // The placement the job used (the session may have moved on since: a
    // newer job is then queued and will replace this result); a chained
    // stage's comes with the chain below.
    session_.placement = out.request.placement;
  }
  session_.chain = out.request.chain;
  session_.transition_seed = out.request.transition_seed;
  session_.transition_gait = out.request.transition_gait;
  raw_prediction_ = std::move(out.prediction);
  session_.has_prediction = true;
  ApplyFootLock();
  if (out.kind != JobOutput::Kind::kPlaceTarget) {  // a live move keeps the playhead where the user looks
    playback_.Stop();
    playback_.Play();
  }
  if (!out.restores_session) MarkDirty();
  return true;
}

void StudioDocument::SetFootLock(bool on) {
  session_.foot_lock = on;
  ApplyFootLock();
  MarkDirty();
}

void StudioDocument::ApplyFootLock() {
  prediction_ = raw_prediction_;
  if (prediction_ && session_.foot_lock)
    for (ml::PredictedSample& s : prediction_->samples) {
      s.clip = ml::LockSample(s).clip;
      // The last transition's, as the model reports it (a chain's last stage).
      const int tr = ml::LastTransitionSegment(s);
      if (tr >= 0) s.transition_sliding = motion::AnalyzeContacts(s.clip.Slice(s.segments[tr].first, s.segments[tr].count)).stats;
    }
  RebuildDisplay();
}

bool StudioDocument::CanPlaceTarget() const {
  // SharedHistory also requires each sample's last transition to lead into a target.
  return raw_prediction_ && ml::SharedHistory(raw_prediction_->samples);
}

StudioDocument::PlacementFrames StudioDocument::PlacementBase() const {
  if (!session_.chain.empty() && CanPlaceTarget()) {
    // A chain's samples share every frame before their last transition (in
    // the source's world frame, as the history is).
    const ml::PredictedSample& s = raw_prediction_->samples[0];
    return {&s.clip, 0, s.segments[ml::LastTransitionSegment(s)].first - 1};
  }
  const auto [first, count] = HistoryRange();
  return {source_.get(), first, first + count - 1};
}

glm::vec3 StudioDocument::PlacementOrigin() const {
  const PlacementFrames b = PlacementBase();
  return b.clip->RootTranslation(b.last);
}

bool StudioDocument::PlaceTargetAt(const glm::vec3& ground_point) {
  const PlacementFrames b = PlacementBase();
  motion::TargetPlacement p = motion::PlacementThrough(b.clip->RootTranslation(b.last), motion::RootHeadingRad(*b.clip, b.last), ground_point);
  p.distance_m = std::min(p.distance_m, kDistanceRange.hi);
  StagePlacement& sp = session_.LastPlacement();
  if (!sp.random_turn && !sp.auto_distance && std::fabs(p.turn_deg - sp.turn_deg) < 0.1f &&
      std::fabs(p.distance_m - sp.distance_m) < 1e-3f)
    return false;
  sp.turn_deg = p.turn_deg;
  sp.random_turn = false;
  sp.auto_distance = false;
  sp.distance_m = p.distance_m;
  MarkDirty();
  return true;
}

motion::PlacedStart StudioDocument::PlacementPreview(int transition_frames) const {
  const auto [clip, first, last] = PlacementBase();
  const StagePlacement& sp = session_.LastPlacement();
  const float turn = sp.random_turn ? 0.0f : sp.turn_deg;
  // Before predicting, the targets' start speeds are not known yet: the
  // gait's stands in for them, so each sample's start lies near the arrow.
  motion::PlacementSpeeds ends;
  ends.history_m_s = motion::HistoryEndSpeedMS(*clip, last, first);
  const float dist = sp.auto_distance
                         ? motion::DefaultPlacementDistanceM(GaitOrThrow(session_.LastGait()), transition_frames, turn, ends)
                         : sp.distance_m;
  return motion::PlacementStartAfter(*clip, last, {turn, dist});
}

// ------------------------------------------------------------------ display

const motion::Clip& StudioDocument::Displayed() const {
  return display_.empty() ? *source_ : *display_[std::min<size_t>(session_.chosen_sample, display_.size() - 1)].clip;
}
const renderer::PreparedClip& StudioDocument::DisplayedPrepared() const {
  return display_.empty() ? *source_prepared_ : *display_[std::min<size_t>(session_.chosen_sample, display_.size() - 1)].prepared;
}

void StudioDocument::Select(int sample) {
  if (!prediction_) throw motion::Error("no prediction to select from");
  session_.chosen_sample = std::clamp(sample, 0, static_cast<int>(prediction_->samples.size()) - 1);
  playback_.Reset(Displayed().FrameCount(), Displayed().Fps());
  RebuildCompare();
  MarkDirty();
}

void StudioDocument::SetCompare(const std::string& method) {
  if (method != "none") motion::ParseTransitionMethod(method);  // validates
  session_.compare = method;
  RebuildCompare();
  MarkDirty();
}

void StudioDocument::SetShowAll(bool on) {
  session_.show_all_samples = on;
  MarkDirty();
}

std::optional<motion::Clip> StudioDocument::Prefix() const {
  if (prefix_frames_ <= 0) return std::nullopt;
  return source_->Slice(0, prefix_frames_);
}

motion::Clip StudioDocument::Prefixed(const std::optional<motion::Clip>& prefix, const motion::Clip& frames, const std::string& name) {
  return prefix ? motion::ConcatClips({&*prefix, &frames}, name) : frames;
}

void StudioDocument::RebuildDisplay() {
  display_.clear();
  if (!prediction_) {
    playback_.Reset(source_->FrameCount(), source_->Fps());
    return;
  }
  const std::optional<motion::Clip> prefix = Prefix();
  for (const ml::PredictedSample& s : prediction_->samples) {
    DisplaySample d;
    d.clip = std::make_unique<motion::Clip>(Prefixed(prefix, s.clip, "prediction"));
    for (const ml::PredictedSegment& seg : s.segments) {
      const bool first_history = seg.kind == motion::SegmentKind::kHistory && seg.first == 0;
      // The source before the history window counts as history too.
      d.segments.push_back({seg.kind, first_history ? 0 : seg.first + prefix_frames_,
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

void StudioDocument::RebuildCompare() {
  compare_ = CompareView{};
  if (session_.compare == "none" || display_.empty() || !prediction_) return;
  // From the models' own frames: the baseline's transition into the raw
  // target, then the whole through the lock after the history as the
  // samples went (ApplyFootLock), so both bodies get the same cleanup.
  const ml::PredictedSample& s = raw_prediction_->samples[session_.chosen_sample];
  const int tr = ml::LastTransitionSegment(s);
  if (tr < 0) return;
  const int t_first = s.segments[tr].first, t_count = s.segments[tr].count;
  const motion::Clip before = s.clip.Slice(0, t_first);
  const motion::Clip after = s.clip.Slice(t_first + t_count, s.clip.FrameCount() - t_first - t_count);
  const motion::Clip tr_clip = motion::MakeTransition(motion::ParseTransitionMethod(session_.compare), before, after, t_count);
  motion::Clip made = motion::ConcatClips({&before, &tr_clip, &after}, "compare");
  compare_.method = session_.compare;
  compare_.raw_sliding = motion::AnalyzeContacts(tr_clip).stats;
  compare_.sliding = compare_.raw_sliding;
  if (session_.foot_lock) {
    made = motion::LockFeet(made, s.history_frames).clip;
    compare_.sliding = motion::AnalyzeContacts(made.Slice(t_first, t_count)).stats;
  }
  compare_.clip = std::make_unique<motion::Clip>(Prefixed(Prefix(), made, "compare"));
  // Beside the AinB body, 1 m to the right of the history's last heading.
  const float yaw = motion::RootHeadingRad(*display_[session_.chosen_sample].clip, std::max(t_first + prefix_frames_ - 1, 0));
  const glm::vec3 right(-std::cos(yaw), 0.0f, std::sin(yaw));
  compare_.prepared = std::make_unique<renderer::PreparedClip>(
      renderer::PreparedClip::Make(*compare_.clip, display_[session_.chosen_sample].segments, right * 1.0f, 0.45f));
}

std::vector<TransitionSlidingRow> StudioDocument::TransitionSlidingRows() const {
  std::vector<TransitionSlidingRow> rows;
  if (!prediction_) return rows;
  const bool lock = session_.foot_lock;
  const std::string shown = lock ? " (lock)" : "";
  rows.push_back({"AinB-VAE" + shown, prediction_->samples[session_.chosen_sample].transition_sliding});
  if (lock) rows.push_back({"AinB-VAE raw", raw_prediction_->samples[session_.chosen_sample].transition_sliding});
  if (compare_.prepared) {
    rows.push_back({compare_.method + shown, compare_.sliding});
    if (lock) rows.push_back({compare_.method + " raw", compare_.raw_sliding});
  }
  return rows;
}

// ------------------------------------------------------------------ exports

void StudioDocument::ExportGlb(const std::string& path, bool per_segment, renderer::BodyLibrary& bodies) const {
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
        meta.push_back({base + "_" + std::to_string(k) + "_" + motion::SegmentName(segs[k].kind), {{segs[k].kind, 0, segs[k].count}}});
      }
    } else {
      keep.push_back(c);
      meta.push_back({base, segs});
    }
  }
  std::vector<motion::GltfAnimation> anims;
  for (size_t k = 0; k < keep.size(); ++k) anims.push_back({meta[k].first, &keep[k], meta[k].second});
  const motion::GltfSkinnedMesh body = renderer::ToGltfMesh(bodies.For(keep[0].GetSkeleton()));
  motion::WriteGlbFile(path, anims, {&body});
  std::printf("wrote %s (%zu animation(s))\n", path.c_str(), anims.size());
}

void StudioDocument::ExportBvh(const std::string& path) const {
  motion::WriteBvhFile(Displayed(), path);
  std::printf("wrote %s\n", path.c_str());
}

}  // namespace ainb::studio
