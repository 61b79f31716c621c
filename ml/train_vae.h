// Training and loading AinB-VAE models. Torch-free header: the CLI calls it.
#pragma once

#include "ml/train_options.h"
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>

#include "ml/contact_agreement.h"
#include "ml/runtime.h"
#include <vector>

#include "ml/vae_config.h"
#include "motion/dataset.h"

namespace ainb::ml {

// The largest heading change the imposed-turn term and the pivot-turned
// windows ask for, degrees: the prediction's whole range (the evaluation's
// turns span -180..180).
constexpr float kImposedTurnMaxDeg = 180.0f;
// The most pivot-turned copies per train window (VaeTrainOptions::turn_warp).
constexpr double kMaxTurnWarpFraction = 4.0;
// The most self-distilled copies per train window (VaeTrainOptions::lock_distill).
constexpr double kMaxLockDistillFraction = 1.0;

struct VaeTrainOptions : CheckpointedTrainOptions {  // the shared fields: ml/train_options.h
  VaeTrainOptions() { stride = 5; }
  VaeConfig config;
  double w_mse = 100.0, w_kl = 0.001;  // the paper's weights
  double w_root = 1.0;           // weight of the root-translation features in the MSE (1 = plain MSE)
  double w_foot = 0.0;           // weight of the foot-contact term (m/s of the feet where the real ones are planted; 0 = off)
  // Weight of the global-position term (RMI's L_pos): the mean absolute
  // error, in metres, of the 24 joints' positions by forward kinematics
  // (the root's included) over the transition frames; 0 = off.
  double w_pos = 0.0;
  // > 0: every step also decodes batch / 2 conditions with imposed turns
  // (ml::BuildImposedTurnWindows, up to kImposedTurnMaxDeg either way, drawn
  // anew each epoch) from the learnable prior and adds this weight times
  // their stance-foot term (ml::StanceFootLoss); 0 = off.
  double w_turn = 0.0;
  // > 0: this many (0..kMaxTurnWarpFraction) per (balanced) train window of
  // pivot-turned copies (ml::TurnWarpedWindows: a turn up to
  // kImposedTurnMaxDeg either way added over the transition frames about the
  // planted foot), built once before the first epoch and trained as real
  // windows are; 0 = off.
  double turn_warp = 0.0;
  // With turn_warp: the same windows' copies get new turns at the start of
  // every epoch (drawn from the run's generator, so resume stays exact).
  bool turn_warp_redraw = false;
  // > 0 (at most motion::kMaxTempoWarpRange), with turn_warp: each
  // pivot-turned copy is re-timed first (motion::WarpTempo): its transition
  // resampled from t_b x (1 - r .. 1 + r) real frames, so it covers more or
  // less ground in t_b frames, as placed targets ask; 0 = off.
  double tempo_warp = 0.0;
  // > 0 (at most 1), with turn_warp: this share of the pivot-turned copies
  // slows to a stop over its transition frames first (motion::SlowToStop,
  // after any re-timing), as prediction's transitions into standing action
  // targets must; 0 = off.
  double stop_warp = 0.0;
  // > 0 (at most kMaxLockDistillFraction; needs init): this many per
  // (balanced) train window of self-distilled copies (ml::
  // LockDistilledWindows: conditions with imposed turns into placed real
  // targets, given the init model's transitions through the foot lock),
  // built once before the first epoch and trained as real windows are; 0 = off.
  double lock_distill = 0.0;
  // > 0: the model gets a contact head (ml/contact_head.h) trained with
  // this weight on its cross-entropy against the rule's contacts.
  double w_contact = 0.0;
  // Start from these weights (their config and feature statistics; the
  // architecture options above are ignored). A contact head they lack
  // starts fresh.
  std::string init;
  // Train the contact head alone (needs init and w_contact > 0): every
  // other tensor stays as in init, so the frames, and a sampler trained
  // for init, are unchanged.
  bool only_contact_head = false;
  // Decode the root's horizontal path from the planted feet (VaeConfig::
  // stance_root; needs a contact head); also turns it on over an init
  // model without it.
  bool stance_root = false;
  // >= 0: the stance root's residual floor (VaeConfig::stance_residual_floor)
  // set in the config, over an init model's too; NaN: the init's, or the
  // default.
  double stance_residual_floor = std::numeric_limits<double>::quiet_NaN();
  // >= 0: VaeConfig::stance_residual_smoothing set likewise; < 0: the
  // init's, or the default.
  int64_t stance_residual_smoothing = -1;
  std::string device = kDefaultDevice;    // "cpu", "cuda" or "cuda:N" (ml::CheckDevice)
  // > 1: turn-balanced windows (ml::BalanceTurns), no window repeated more
  // than this many times per epoch; 1 = every window once.
  int balance_turns = 1;
  bool mirror = true;              // add left-right mirrored copies of the train clips (motion/mirror.h)
};

struct VaeTrainReport {
  int epochs_done = 0;
  int64_t steps = 0;
  int windows = 0;
  double seconds = 0.0;
  double final_loss = 0.0, final_mse = 0.0, final_kl = 0.0;  // mean over the last epoch
  double final_foot_m_s = 0.0;   // foot-contact term, last epoch mean (computed only with w_foot > 0)
  double final_pos_m = 0.0;      // global-position term, last epoch mean (computed only with w_pos > 0)
  double final_turn = 0.0;       // imposed-turn stance-foot term, last epoch mean (computed only with w_turn > 0)
  double test_mse = 0.0;         // reconstruction MSE on the validation split (posterior z)
  double final_contact = 0.0;    // contact cross-entropy, last epoch mean (with a head)
  ContactAgreement val_contacts;  // the head against the rule on validation windows (with a head)
};

// Trains on gait windows of the train split; throws motion::Error on bad
// data or an unwritable output.
VaeTrainReport TrainVae(const VaeTrainOptions& options);

// No training: options.init's file written to options.out with the stance
// root's decode settings options.stance_residual_floor / _smoothing (those
// set) in its config; every tensor and other metadata as they were (so a
// sampler trained for it still fits), the command recorded under
// "settings_command". Throws motion::Error when the init has no stance root
// or nothing is set; the output is written atomically.
void SetVaeDecodeSettings(const VaeTrainOptions& options);

}  // namespace ainb::ml
