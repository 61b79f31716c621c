#include "app/studio/session.h"

#include <algorithm>
#include <sstream>
#include <cstdlib>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "motion/error.h"
#include "motion/file_util.h"

namespace ainb::studio {
namespace {

using nlohmann::json;

const std::vector<std::string> kGaits = {"Walk", "Jog", "Run", "Step"};

template <typename T>
void Read(const json& j, const char* key, T& out, const std::string& what) {
  if (!j.contains(key)) return;
  try {
    out = j.at(key).get<T>();
  } catch (const json::exception&) {
    throw motion::Error(what + ": '" + key + "' has the wrong type");
  }
}

void CheckRange(bool ok, const std::string& what, const std::string& problem) {
  if (!ok) throw motion::Error(what + ": " + problem);
}

void CheckGait(const std::string& g, const std::string& what, const char* key) {
  CheckRange(std::find(kGaits.begin(), kGaits.end(), g) != kGaits.end(), what,
             std::string("'") + key + "' must be Walk, Jog, Run or Step (got '" + g + "')");
}

template <typename T>
void CheckSetting(const SettingRange<T>& r, T v, const std::string& what, const char* key) {
  if (r.Contains(v)) return;
  std::ostringstream got;
  got << v;
  throw motion::Error(what + ": '" + key + "' must be " + r.Text() + " (got " + got.str() + ")");
}

void CheckPlacement(const StagePlacement& p, const std::string& what, const char* turn_key, const char* distance_key) {
  CheckSetting(kTurnRange, p.turn_deg, what, turn_key);
  CheckSetting(kDistanceRange, p.distance_m, what, distance_key);
}

// The placement's keys, in the session's top level and in each chained stage.
void WritePlacement(json& j, const StagePlacement& p) {
  j["random_turn"] = p.random_turn;
  j["turn_deg"] = p.turn_deg;
  j["auto_distance"] = p.auto_distance;
  j["distance_m"] = p.distance_m;
}
void ReadPlacement(const json& j, StagePlacement& p, const std::string& what) {
  Read(j, "random_turn", p.random_turn, what);
  Read(j, "turn_deg", p.turn_deg, what);
  Read(j, "auto_distance", p.auto_distance, what);
  Read(j, "distance_m", p.distance_m, what);
}

void CheckSettingRanges(const StudioSession& s, const std::string& what) {
  CheckSetting(kHistoryFramesRange, s.history_frames, what, "history_frames");
  CheckSetting(kSamplesRange, s.samples, what, "samples");
  CheckSetting(kStepsRange, s.diffusion_steps, what, "diffusion_steps");
  CheckSetting(kEtaRange, s.ddim_eta, what, "ddim_eta");
  CheckSetting(kGuidanceRange, s.guidance, what, "guidance");
  CheckPlacement(s.placement, what, "turn_deg", "distance_m");
  for (const ChainedStage& c : s.chain) CheckPlacement(c.placement, what, "chain turn_deg", "chain distance_m");
}

}  // namespace

template <typename T>
std::string SettingRange<T>::Text() const {
  std::ostringstream t;
  t << lo << ".." << hi;
  return t.str();
}
template struct SettingRange<int>;
template struct SettingRange<float>;

std::string SessionToJson(const StudioSession& s) {
  CheckSettingRanges(s, "session");
  json j = {{"format", "ainb-studio-session"},
            {"version", 1},
            {"history_path", s.history_path},
            {"history_end_frame", s.history_end_frame},
            {"history_frames", s.history_frames},
            {"action", s.action},
            {"gait", s.gait},
            {"samples", s.samples},
            {"seed", s.seed},
            {"diffusion_steps", s.diffusion_steps},
            {"ddim_eta", s.ddim_eta},
            {"auto_guidance", s.auto_guidance},
            {"guidance", s.guidance},
            {"use_sampler", s.use_sampler},
            {"foot_lock", s.foot_lock},
            {"transition_seed", s.transition_seed},
            {"transition_gait", s.transition_gait},
            {"has_prediction", s.has_prediction},
            {"chosen_sample", s.chosen_sample},
            {"show_all_samples", s.show_all_samples},
            {"compare", s.compare}};
  WritePlacement(j, s.placement);
  j["chain"] = json::array();
  for (const ChainedStage& c : s.chain) {
    json st = {{"action", c.action},
               {"gait", c.gait},
               {"seed", c.seed},
               {"from_sample", c.from_sample},
               {"transition_seed", c.transition_seed},
               {"transition_gait", c.transition_gait}};
    WritePlacement(st, c.placement);
    j["chain"].push_back(st);
  }
  return motion::JsonText(j) + "\n";
}

StudioSession SessionFromJson(const std::string& text, const std::string& what) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw motion::Error(what + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  if (!j.is_object() || j.value("format", "") != "ainb-studio-session")
    throw motion::Error(what + ": not an AinB Studio session (no \"format\": \"ainb-studio-session\")");
  StudioSession s;
  Read(j, "history_path", s.history_path, what);
  Read(j, "history_end_frame", s.history_end_frame, what);
  Read(j, "history_frames", s.history_frames, what);
  Read(j, "action", s.action, what);
  Read(j, "gait", s.gait, what);
  Read(j, "samples", s.samples, what);
  Read(j, "seed", s.seed, what);
  Read(j, "diffusion_steps", s.diffusion_steps, what);
  if (!j.contains("ddim_eta")) s.ddim_eta = kEtaOfSessionsBeforeNoise;
  Read(j, "ddim_eta", s.ddim_eta, what);
  Read(j, "auto_guidance", s.auto_guidance, what);
  Read(j, "guidance", s.guidance, what);
  ReadPlacement(j, s.placement, what);
  Read(j, "use_sampler", s.use_sampler, what);
  Read(j, "foot_lock", s.foot_lock, what);
  Read(j, "transition_seed", s.transition_seed, what);
  Read(j, "transition_gait", s.transition_gait, what);
  Read(j, "has_prediction", s.has_prediction, what);
  Read(j, "chosen_sample", s.chosen_sample, what);
  Read(j, "show_all_samples", s.show_all_samples, what);
  Read(j, "compare", s.compare, what);
  if (j.contains("chain")) {
    if (!j["chain"].is_array()) throw motion::Error(what + ": 'chain' must be an array");
    for (const json& c : j["chain"]) {
      ChainedStage st;
      Read(c, "action", st.action, what);
      Read(c, "gait", st.gait, what);
      Read(c, "seed", st.seed, what);
      Read(c, "from_sample", st.from_sample, what);
      // Files from before stages kept their own placement: they were placed
      // as the session's settings said.
      st.placement = s.placement;
      ReadPlacement(c, st.placement, what);
      Read(c, "transition_seed", st.transition_seed, what);
      Read(c, "transition_gait", st.transition_gait, what);
      CheckGait(st.gait, what, "chain gait");
      if (!st.transition_gait.empty()) CheckGait(st.transition_gait, what, "chain transition_gait");
      CheckRange(st.from_sample >= 0 && st.from_sample < 32, what, "'chain from_sample' must be 0..31");
      s.chain.push_back(st);
    }
  }
  CheckGait(s.gait, what, "gait");
  if (!s.transition_gait.empty()) CheckGait(s.transition_gait, what, "transition_gait");
  CheckRange(s.history_end_frame >= -1, what, "'history_end_frame' must be >= -1");
  CheckSettingRanges(s, what);
  CheckRange(s.chosen_sample >= 0 && s.chosen_sample < s.samples, what, "'chosen_sample' must be below 'samples'");
  CheckRange(s.compare == "none" || s.compare == "interp" || s.compare == "inertialization", what,
             "'compare' must be none, interp or inertialization");
  return s;
}

void SaveSession(const std::string& path, const StudioSession& s) { motion::WriteFileAtomic(path, SessionToJson(s)); }

StudioSession LoadSession(const std::string& path) {
  return SessionFromJson(motion::ReadFileBytes(path), path);
}

std::string StateDir() {
  if (const char* d = std::getenv("AINB_STATE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_STATE_HOME"); x && *x) return std::string(x) + "/ainb";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.local/state/ainb";
  return ".ainb-state";
}

std::string AutosavePath() { return StateDir() + "/autosave.json"; }

std::vector<std::string> LoadRecentFiles() {
  std::vector<std::string> out;
  try {
    const json j = json::parse(motion::ReadFileBytes(StateDir() + "/recent.json"));
    for (const json& e : j)
      if (e.is_string() && static_cast<int>(out.size()) < kMaxRecent) out.push_back(e.get<std::string>());
  } catch (const std::exception&) {
    out.clear();  // first run or a damaged file: start afresh
  }
  return out;
}

void AddRecentFile(const std::string& path) {
  if (path.empty() || path == "builtin") return;
  std::error_code ec;
  const std::string abs = std::filesystem::absolute(path, ec).lexically_normal().string();
  std::vector<std::string> r = LoadRecentFiles();
  r.erase(std::remove(r.begin(), r.end(), abs), r.end());
  r.insert(r.begin(), abs);
  if (static_cast<int>(r.size()) > kMaxRecent) r.resize(kMaxRecent);
  try {
    std::filesystem::create_directories(StateDir(), ec);
    motion::WriteFileAtomic(StateDir() + "/recent.json", motion::JsonText(json(r)) + "\n");
  } catch (const std::exception&) {
    // Recent files are a convenience; a read-only home must not stop the studio.
  }
}

}  // namespace ainb::studio
