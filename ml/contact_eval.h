// The shipped models' contact heads against the height/speed rule on the
// real windows of a split (`ainb eval` reports it). Torch-free header.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "motion/dataset.h"

namespace ainb::ml {

// {"ainb_vae_t40": {...}, "ainb_vae_t20": {...}, "ainb_vae_t40_mhsa": {...},
// ..., "mdm": {...}} for the model folder's AinB-VAEs, every variant and
// transition length, keyed by file stem (their transition frames, through the
// posterior of the real transition) and MDM (every window frame, from the
// real window at t = 0, the step a prediction's contacts come from), each {"accuracy",
// "slot_accuracy" [4], "contact_share", "precision", "recall", "frames"}
// (ml/contact_agreement.h); a model without a head (or file) is left out.
// Deterministic (seeded).
nlohmann::json MeasureContactHeads(const motion::Dataset& data, const std::string& split, const std::string& model_dir);

}  // namespace ainb::ml
