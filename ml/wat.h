// WAT-style transition learning (Mao et al. 2022, "Weakly-supervised Action
// Transition Learning for Stochastic Human Motion Prediction"), the paper's
// main rival, as a baseline: a GRU CVAE with a learned prior that predicts
// the future (transition + target motion) from the history and the future
// action. Trained on windows of one clip and on randomly re-paired history /
// future windows of different clips (a history of one action followed by a
// future of another, with no real transition between them): the
// reconstruction loss then covers only the future after the transition
// frames, and a DCT smoothness prior on the whole future plus a last-frame
// smoothness term at the seam make the model invent the transition.
// Torch-free header.
#pragma once

#include "ml/train_options.h"
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "motion/clip.h"

namespace ainb::ml {

struct WatTrainOptions : TrainRunOptions {  // the shared fields: ml/train_options.h
  WatTrainOptions() { epochs = 20; }
  int history_frames = 10;  // T_h
  int transition_frames = 40;  // frames after the seam without supervision in re-paired windows
  int target_frames = 60;   // supervised future frames after the transition
  int hidden = 256, latent = 32;
  double w_rec = 100.0, w_kl = 0.01, w_dct = 10.0, w_last = 100.0;
  int dct_keep = 12;        // DCT coefficients kept free of the smoothness prior (of T_b + T_tar)
  double repair_fraction = 0.5;  // share of re-paired windows per batch
  bool mirror = true;              // add left-right mirrored copies of the train clips (motion/mirror.h)
};

struct WatTrainReport {
  int epochs_done = 0;
  int windows = 0;
  double seconds = 0.0, final_loss = 0.0, val_rec = 0.0;  // val_rec: reconstruction MSE, validation split
};

// Throws motion::Error on bad data or an unwritable output.
WatTrainReport TrainWat(const WatTrainOptions& options);

class WatModel {
 public:
  // Throws motion::Error naming the file when missing or not a WAT model.
  static std::unique_ptr<WatModel> Load(const std::string& path);
  virtual ~WatModel() = default;
  virtual const std::vector<std::string>& Actions() const = 0;
  virtual int HistoryFrames() const = 0;
  virtual int TransitionFrames() const = 0;
  virtual int TargetFrames() const = 0;
  // `samples` futures (transition + target frames each) after the history's
  // last HistoryFrames() frames (canonical skeleton, 30 fps), world frame,
  // noise from seed. Throws motion::Error for an unknown action or a short
  // history.
  virtual std::vector<motion::Clip> Predict(const motion::Clip& history, const std::string& action, int samples,
                                            uint64_t seed) = 0;
};

}  // namespace ainb::ml
