#include "ml/contact_head.h"

#include <cstdio>
#include <map>

#include "motion/contacts.h"
#include "motion/error.h"

namespace ainb::ml {

torch::Tensor WindowContacts(const motion::Dataset& d, const std::vector<motion::ClipWindow>& windows, int offset,
                             int length) {
  const int64_t N = static_cast<int64_t>(windows.size());
  torch::Tensor out = torch::zeros({N, length, motion::kFootSlotCount});
  float* o = out.data_ptr<float>();
  std::map<int, std::vector<uint8_t>> by_clip;  // the rule on each whole clip, once
  for (int64_t i = 0; i < N; ++i) {
    const motion::ClipWindow& w = windows[i];
    auto it = by_clip.find(w.clip_index);
    if (it == by_clip.end()) it = by_clip.emplace(w.clip_index, motion::AnalyzeContacts(d.clips[w.clip_index].clip).contact).first;
    const std::vector<uint8_t>& c = it->second;
    for (int f = 0; f < length; ++f)
      for (int s = 0; s < motion::kFootSlotCount; ++s)
        o[(i * length + f) * motion::kFootSlotCount + s] =
            c[static_cast<size_t>(w.first + offset + f) * motion::kFootSlotCount + s];
  }
  return out;
}

torch::Tensor ContactLoss(const torch::Tensor& logits, const torch::Tensor& labels) {
  return torch::binary_cross_entropy_with_logits(logits, labels);
}

std::vector<uint8_t> ContactFlags(const torch::Tensor& logits) {
  const torch::Tensor f = (logits >= 0.0).to(torch::kUInt8).to(torch::kCPU).contiguous();
  return std::vector<uint8_t>(f.data_ptr<uint8_t>(), f.data_ptr<uint8_t>() + f.numel());
}

ContactAgreement MeasureContactAgreement(const torch::Tensor& logits, const torch::Tensor& labels) {
  torch::NoGradGuard ng;
  const torch::Tensor p = (logits >= 0.0).to(torch::kCPU).reshape({-1, motion::kFootSlotCount});
  const torch::Tensor r = (labels >= 0.5).to(torch::kCPU).reshape({-1, motion::kFootSlotCount});
  ContactAgreement a;
  a.frames = p.size(0);
  if (a.frames == 0) return a;
  const torch::Tensor same = (p == r).to(torch::kDouble);
  a.accuracy = same.mean().item<double>();
  for (int s = 0; s < motion::kFootSlotCount; ++s) a.slot_accuracy[s] = same.select(1, s).mean().item<double>();
  a.contact_share = r.to(torch::kDouble).mean().item<double>();
  const double tp = (p & r).sum().item<double>(), pp = p.sum().item<double>(), rp = r.sum().item<double>();
  a.precision = pp > 0 ? tp / pp : 0.0;
  a.recall = rp > 0 ? tp / rp : 0.0;
  return a;
}

std::string ContactAgreementText(const ContactAgreement& a) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "accuracy %.1f%% (the rule has %.1f%% of foot-frames in contact; precision %.1f%%, recall %.1f%%; %lld frames)",
                100.0 * a.accuracy, 100.0 * a.contact_share, 100.0 * a.precision, 100.0 * a.recall,
                static_cast<long long>(a.frames));
  return buf;
}

std::string ContactCardLines(const ContactCard& c) {
  std::string out;
  if (!c.init.empty())
    out += "- Initial weights: `" + c.init + "`" +
           (c.only_head ? " (the contact head alone was trained: every other tensor is the file's, so " + c.unchanged + " unchanged)\n"
                        : "\n");
  if (c.head) {
    char h[700];
    std::snprintf(h, sizeof h,
                  "- Contact head: 4 foot-contact logits %s (left/right ankle and toe), %g * cross-entropy against the "
                  "height/speed rule on the real frames (last epoch %.4f); on the validation split (%s): %s\n",
                  c.frames.c_str(), c.weight, c.final_loss, c.where.c_str(), ContactAgreementText(c.validation).c_str());
    out += h;
  }
  return out;
}

void CheckContactOptions(const std::string& command, double w_contact, const std::string& init, bool only_head) {
  if (!(w_contact >= 0.0)) throw motion::Error(command + ": --w-contact must be >= 0");
  if (only_head && (init.empty() || w_contact <= 0.0))
    throw motion::Error(command + ": --only-contact-head needs --init FILE and --w-contact > 0");
}

std::vector<torch::Tensor> TrainableParameters(torch::nn::Module& model, bool only_head) {
  if (!only_head) return model.parameters();
  std::vector<torch::Tensor> head;
  for (auto& p : model.named_parameters(true)) {
    const bool mine = p.key().rfind(std::string(kContactHeadName) + ".", 0) == 0;
    p.value().set_requires_grad(mine);
    if (mine) head.push_back(p.value());
  }
  return head;
}

}  // namespace ainb::ml
