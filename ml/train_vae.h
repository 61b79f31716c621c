// Training and loading AinB-VAE models. Torch-free header: the CLI calls it.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "ml/contact_agreement.h"
#include "ml/runtime.h"
#include <vector>

#include "ml/vae_config.h"
#include "motion/dataset.h"

namespace ainb::ml {

struct VaeTrainOptions {
  std::string data_dir;          // "" = motion::DefaultDataRoot()
  std::string out;               // weights file (.safetensors); a model card OUT.md is written beside it
  VaeConfig config;
  int epochs = 10;
  int batch = 64;
  double lr = 1e-3;
  double w_mse = 100.0, w_kl = 0.001;  // the paper's weights
  double w_root = 1.0;           // weight of the root-translation features in the MSE (1 = plain MSE)
  double w_foot = 0.0;           // weight of the foot-contact term (m/s of the feet where the real ones are planted; 0 = off)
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
  int threads = 0;               // 0 = all cores
  std::string device = kDefaultDevice;    // "cpu", "cuda" or "cuda:N" (ml::CheckDevice)
  uint64_t seed = 1;
  int stride = 5;                // frames between training windows
  double checkpoint_minutes = 10.0;  // OUT.ckpt every so often (and at each epoch end)
  bool resume = false;           // continue from OUT.ckpt when it exists
  double max_minutes = 0.0;      // > 0: stop after this much training time (at a step boundary)
  int64_t max_steps = 0;         // > 0: stop after this many steps (OUT.ckpt continues it)
  int max_windows = 0;           // > 0: use only this many training windows (tests)
  // > 1: turn-balanced windows (ml::BalanceTurns), no window repeated more
  // than this many times per epoch; 1 = every window once.
  int balance_turns = 1;
  bool mirror = true;              // add left-right mirrored copies of the train clips (motion/mirror.h)
  std::string command_line;      // recorded in the model card
  std::function<void(const std::string&)> progress;  // one progress line at a time
};

struct VaeTrainReport {
  int epochs_done = 0;
  int64_t steps = 0;
  int windows = 0;
  double seconds = 0.0;
  double final_loss = 0.0, final_mse = 0.0, final_kl = 0.0;  // mean over the last epoch
  double final_foot_m_s = 0.0;   // foot-contact term, last epoch mean (computed only with w_foot > 0)
  double test_mse = 0.0;         // reconstruction MSE on the validation split (posterior z)
  double final_contact = 0.0;    // contact cross-entropy, last epoch mean (with a head)
  ContactAgreement val_contacts;  // the head against the rule on validation windows (with a head)
};

// Trains on gait windows of the train split; throws motion::Error on bad
// data or an unwritable output.
VaeTrainReport TrainVae(const VaeTrainOptions& options);

}  // namespace ainb::ml
