// Action recognisers for the evaluation (FID and action faithfulness): the
// classifier WAT and Action2Motion use, a GRU over per-frame 3D joint
// positions (24 joints with root translation, canonicalised on the first
// frame) -> MLP -> logits; the MLP's hidden layer is the FID feature.
// Two kinds: over the future-action vocabulary (target motions) and over the
// 4 gait labels (transitions). Torch-free header.
#pragma once

#include "ml/train_options.h"
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "motion/clip.h"

namespace ainb::ml {

enum class RecognizerKind { kAction, kGait };

struct RecognizerTrainOptions : TrainRunOptions {  // the shared fields: ml/train_options.h
  RecognizerTrainOptions() { epochs = 20; }
  RecognizerKind kind = RecognizerKind::kAction;
  int hidden = 128, layers = 2, feature_dim = 64;
};

struct RecognizerTrainReport {
  int epochs_done = 0;
  int windows = 0;
  double seconds = 0.0;
  double final_loss = 0.0;
  double train_accuracy = 0.0, test_accuracy = 0.0;  // on real clips
};

// Action kind: 60-frame windows of every clip labelled by content. Gait
// kind: windows of gait clips of 20 and 40 frames (both transition lengths),
// labelled Walk/Jog/Run/Step. Throws motion::Error on bad data or output.
RecognizerTrainReport TrainRecognizer(const RecognizerTrainOptions& options);

// Per-frame input: 24 joint positions (metres) after canonicalising the clip
// on its first frame (root XZ at the origin, facing +Z). frames * 72 floats.
std::vector<float> RecognizerInput(const motion::Clip& clip);

class Recognizer {
 public:
  // Throws motion::Error naming the file when missing or not a recogniser.
  static std::unique_ptr<Recognizer> Load(const std::string& path);
  virtual ~Recognizer() = default;
  virtual const std::vector<std::string>& Labels() const = 0;
  virtual RecognizerKind Kind() const = 0;
  virtual int FeatureDim() const = 0;
  // Classifies clips (any length >= 2; canonical skeleton). Returns the
  // predicted label index per clip; features (may be null) receives
  // FeatureDim() floats per clip. Deterministic.
  virtual std::vector<int> Classify(const std::vector<const motion::Clip*>& clips,
                                    std::vector<std::vector<float>>* features) = 0;
};

}  // namespace ainb::ml
