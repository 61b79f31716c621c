// Learned foot contacts: the contact heads of the AinB-VAE and the MDM
// predict, per generated frame, 4 logits (left ankle, left toe, right
// ankle, right toe: motion::FootJointSlot order) trained against the
// height/speed rule of motion/contacts.h on the real frames (as MDM's
// HumanML3D features carry 4 contact bits). ml-internal (torch).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "ml/contact_agreement.h"
#include "ml/safetensors.h"  // kContactHeadName: the head's module name
#include "motion/dataset.h"

namespace ainb::ml {

// The rule's contacts of windows of a dataset's clips, frames
// [w.first + offset, w.first + offset + length) of each: (N, length, 4)
// float 0/1. Each clip is analysed whole (motion::AnalyzeContacts with the
// default parameters), so a window's edge frames get the clip's central
// speed, not a one-sided one.
torch::Tensor WindowContacts(const motion::Dataset& d, const std::vector<motion::ClipWindow>& windows, int offset,
                             int length);

// Binary cross-entropy of the logits against 0/1 labels (same shape), mean.
torch::Tensor ContactLoss(const torch::Tensor& logits, const torch::Tensor& labels);

// Logits (T, 4) of one clip -> 0/1 flags, frames * 4 (probability >= 0.5).
std::vector<uint8_t> ContactFlags(const torch::Tensor& logits);

// The head's agreement with the rule labels (ml/contact_agreement.h).
ContactAgreement MeasureContactAgreement(const torch::Tensor& logits, const torch::Tensor& labels);

// A model card's lines for `--init` and a contact head ("" for neither):
// `unchanged` says what head-only training leaves as it was ("its
// targets"); `frames` which frames the head labels ("per frame of the x0
// estimate"), `where` how the validation figure was measured.
struct ContactCard {
  std::string init;  // "" = none
  bool only_head = false, head = false;
  std::string unchanged, frames, where;
  double weight = 0.0, final_loss = 0.0;
  ContactAgreement validation;
};
std::string ContactCardLines(const ContactCard& c);

// The options' rules (throws motion::Error naming `command`): the head-only
// training needs initial weights and a contact weight > 0.
void CheckContactOptions(const std::string& command, double w_contact, const std::string& init, bool only_head);
// The parameters a run optimises: with only_head the contact head's alone
// (every other parameter stops requiring gradients), else all.
std::vector<torch::Tensor> TrainableParameters(torch::nn::Module& model, bool only_head);

}  // namespace ainb::ml
