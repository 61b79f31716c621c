// `ainb eval`: runs every method on conditions of a split and measures them
// (ml/metrics.h), in the paper's layout. Returns the numbers as JSON
// {table: {setting: {method: {metric: value}}}} plus per-condition details
// the report and plots use. Torch-free header.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ml/predictor.h"

namespace ainb::ml {

// The largest |EvalOptions::end_shift|, frames (half the shorter transition).
constexpr int kMaxEndShift = 10;

struct EvalOptions {
  std::string data_dir;            // "" = motion::DefaultDataRoot()
  std::string model_dir;           // "" = DefaultModelDir()
  std::string split = "test";      // "train", "val", "test" or "all" (motion::SplitsNamed)
  int samples = 10;                // S per condition for stochastic methods
  // One run of every condition per seed; the intervals resample seeds too.
  // Deterministic methods run once.
  std::vector<uint64_t> seeds = {1};
  int max_conditions = 0;          // > 0: at most this many per setting (evenly spread)
  int stride = 20;                 // frames between in-betweening conditions
  // In-betweening: the end context taken this many frames after the real
  // one (before it when < 0; |end_shift| <= kMaxEndShift): a mis-timed end,
  // as a placed target makes, so the transition must cover more or less
  // ground than the performer did. The truth-based metrics (ADE, L2P, L2Q,
  // NPSS) and the real row then compare with motion that does not reach the
  // end. 0 = the real window.
  int end_shift = 0;
  int diffusion_steps = 50;        // MDM sampling steps (prediction table)
  double ddim_eta = kDefaultDdimEta;  // their noise (ml/mdm.h)
  double guidance = NAN;           // MDM guidance scale (NaN: the model's default)
  std::vector<std::string> methods;  // empty = every available one
  bool prediction_table = true;
  // Also every method through the foot lock (motion/foot_lock.h), as rows
  // "<method>_lock" (in-betweening: both contexts fixed; prediction: after
  // the history; targets: mdm_lock).
  bool foot_lock = false;
  // The foot lock's contact speed limit (m/s; NaN = motion::FootLockParams').
  double foot_lock_speed = NAN;
  // The foot lock's release reach (fraction of the leg; NaN = motion::FootLockParams').
  double foot_lock_release = NAN;
  // The foot lock's release lookahead (frames; -1 = motion::FootLockParams').
  int foot_lock_lookahead = -1;
  // The foot lock's landing frames (motion::FootLockParams::landing_frames;
  // -1 = its own).
  int foot_lock_landing = -1;
  // The foot lock as before steps and swing lift (motion::FootLockParams::
  // steps = false, swing_clearance_m = 0), to compare with.
  bool foot_lock_hold = false;
  // The foot lock with its release fading on the generated motion
  // (motion::FootLockParams::fade_release), to compare with.
  bool foot_lock_fade = false;
  // The foot lock without heel holds (motion::FootLockParams::heel_holds = false), to compare with.
  bool foot_lock_no_heel_holds = false;
  // The foot lock's heel holds about a pivot (motion::FootLockParams::heel_pivot = true), to compare with.
  bool foot_lock_heel_pivot = false;
  // The foot lock's swing clearance (m; NaN = motion::FootLockParams'; 0 = no swing lift).
  double foot_lock_clearance = NAN;
  // The foot lock's step height (m; NaN = motion::FootLockParams').
  double foot_lock_step_height = NAN;
  // The longest a lock slides to meet a fixed end context before it steps
  // instead (m; NaN = motion::FootLockParams'; in-betweening only).
  double foot_lock_end_slide = NAN;
  // The lock's contacts (ml::LockContactsWith): with kModel / kEither the
  // models' contact heads count where they made the frames (the AinB-VAE's
  // in its transitions, the MDM's in its targets, for every method's rows
  // alike).
  LockContactSource lock_contacts = kDefaultLockContacts;
  std::function<void(const std::string& stage, int done, int total)> progress;
};

// Method keys: ainb, ainb_sampler, ainb_mhsa, ainb_no_ofe, interp,
// inertialization, hard_cut, hold, real (in-betweening); ainb, interp,
// inertialization, hard_cut (prediction: the same MDM targets with each
// transition). Metric keys: fid_tr, fid_te, af, ade, apd, skating_ratio,
// sliding_cm_s, seam_pos_jump_cm, seam_vel_jump_cm_s, contact_ratio, l2p, l2q, npss
// (in-betweening), conditions; each cell also has "ci95": {metric: [low,
// high]} (ml/eval_cell.h); a "<method>_lock" cell also has
// kFidTrLockChangeKey. Settings: T40, T20 and T40_turn0_45 etc.; a
// heading bin's FID_tr is against real training transitions of that bin.
// Also fills "meta" (data, split, seeds, samples, models, styles evaluated,
// missing methods) and "per_action_af" (prediction: action -> af). Throws
// motion::Error for missing data or models.
nlohmann::json RunEvaluation(const EvalOptions& options);

// The row of a method's frames through the foot lock: "<method>_lock".
inline std::string LockRowName(const std::string& method) { return method + "_lock"; }

// A "<method>_lock" cell's FID_tr minus its raw row's, measured on the same
// resampled conditions (ml::EvalCell::FidChange), with its paired interval
// under "ci95".
inline constexpr const char* kFidTrLockChangeKey = "fid_tr_lock_change";

}  // namespace ainb::ml
