// The learned foot contacts: the AinB-VAE's and the MDM's contact heads,
// their labels and loss, head-only training, and the predictor and the
// foot lock taking the models' contacts (ml/contact_head.h).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "ml/ainb_vae.h"
#include "ml/checkpoint.h"
#include "ml/contact_head.h"
#include "ml/mdm.h"
#include "ml/predictor.h"
#include "ml/safetensors.h"
#include "motion/builtin_clip.h"
#include "motion/contacts.h"
#include "motion/error.h"
#include "motion/foot_lock.h"
#include "test_support.h"
#include "tiny_models.h"

using namespace ainb;
using namespace ainb::ml;

namespace {

VaeConfig TinyVae(bool head) { return test_models::TinyVaeConfig(VaeDecoder::kOwmCrossAttention, true, head); }

MdmConfig TinyMdm(bool head) {
  MdmConfig c;
  c.frames = 16;
  c.dim = 32;
  c.layers = 1;
  c.ffn = 64;
  c.diffusion_steps = 50;
  c.actions = {"bow", "kick", "walk"};
  c.null_action = true;
  c.contact_head = head;
  return c;
}

}  // namespace

TEST(ContactHead, VaeHeadGivesFourLogitsPerTransitionFrame) {
  torch::manual_seed(1);
  const VaeConfig c = TinyVae(true);
  AinbVae with(c), without(TinyVae(false));
  const torch::Tensor s = torch::randn({2, 3, 12}), e = torch::randn({2, 3, 12}), m = torch::randn({2, 8, 12});
  const torch::Tensor g = torch::zeros({2, 4}).index_fill_(1, torch::tensor({1}, torch::kLong), 1.0);
  const VaeOutput out = with->Forward(s, e, m, g);
  ASSERT_TRUE(out.contact_logits.defined());
  EXPECT_EQ(out.contact_logits.sizes(), (std::vector<int64_t>{2, 8, 4}));
  EXPECT_FALSE(without->Forward(s, e, m, g).contact_logits.defined());
  const VaeDecoded d = with->SampleWithContacts(s, e, g, torch::randn({2, 8}));
  EXPECT_EQ(d.contact_logits.sizes(), (std::vector<int64_t>{2, 8, 4}));
  // The config keeps the flag; weights from before it have no head.
  EXPECT_TRUE(VaeConfig::FromJson(c.ToJson(), "t").contact_head);
  std::string old = TinyVae(false).ToJson();
  old.replace(old.find(",\"contact_head\":false"), std::string(",\"contact_head\":false").size(), "");
  EXPECT_FALSE(VaeConfig::FromJson(old, "t").contact_head);
}

TEST(ContactHead, MdmHeadRidesAlongTheLastDenoisingStep) {
  torch::manual_seed(2);
  MdmDenoiser m(TinyMdm(true));
  m->eval();
  const torch::Tensor x = torch::randn({3, 16, motion::kFeatureDim});
  const MdmEstimate e = m->Estimate(x, torch::full({3}, 5, torch::kLong), torch::tensor({0, 1, 2}, torch::kLong));
  EXPECT_EQ(e.contact_logits.sizes(), (std::vector<int64_t>{3, 16, 4}));
  EXPECT_TRUE(torch::equal(e.x0, m->forward(x, torch::full({3}, 5, torch::kLong), torch::tensor({0, 1, 2}, torch::kLong))));
  const DiffusionSchedule sched = DiffusionSchedule::Cosine(50);
  for (double guidance : {1.0, 2.0}) {
    torch::Tensor logits;
    MdmSampleOptions o;
    o.steps = 5;
    o.seed = 3;
    o.guidance = guidance;
    o.contact_logits = &logits;
    const torch::Tensor with = SampleMdm(m, sched, {0, 2}, o);
    ASSERT_TRUE(logits.defined()) << "guidance " << guidance;
    EXPECT_EQ(logits.sizes(), (std::vector<int64_t>{2, 16, 4}));
    // Asking for the contacts does not change the motion.
    o.contact_logits = nullptr;
    EXPECT_TRUE(torch::allclose(with, SampleMdm(m, sched, {0, 2}, o), 1e-6, 1e-6)) << "guidance " << guidance;
  }
  EXPECT_TRUE(MdmConfig::FromJson(TinyMdm(true).ToJson(), "t").contact_head);
}

TEST(ContactHead, LossAndAgreementAgainstTheRule) {
  const torch::Tensor labels = torch::tensor({1.0f, 0.0f, 1.0f, 1.0f, 0.0f, 0.0f, 1.0f, 0.0f}).view({1, 2, 4});
  // Confident and right: loss near 0, agreement 100%; confident and wrong: large.
  const torch::Tensor right = (labels * 2 - 1) * 20.0, wrong = -right;
  EXPECT_LT(ContactLoss(right, labels).item<double>(), 1e-6);
  EXPECT_GT(ContactLoss(wrong, labels).item<double>(), 10.0);
  EXPECT_NEAR(ContactLoss(torch::zeros_like(labels), labels).item<double>(), std::log(2.0), 1e-6);
  const ContactAgreement a = MeasureContactAgreement(right, labels);
  EXPECT_DOUBLE_EQ(a.accuracy, 1.0);
  EXPECT_DOUBLE_EQ(a.contact_share, 0.5);
  EXPECT_DOUBLE_EQ(a.precision, 1.0);
  EXPECT_EQ(a.frames, 2);
  const ContactAgreement b = MeasureContactAgreement(wrong, labels);
  EXPECT_DOUBLE_EQ(b.accuracy, 0.0);
  EXPECT_DOUBLE_EQ(b.recall, 0.0);
  EXPECT_EQ(ContactFlags(right.view({2, 4})), (std::vector<uint8_t>{1, 0, 1, 1, 0, 0, 1, 0}));
  EXPECT_NE(ContactAgreementText(a).find("accuracy 100.0%"), std::string::npos);
}

TEST(ContactHead, WindowLabelsAreTheRuleOnTheWholeClip) {
  motion::Dataset d;
  d.clips.push_back(motion::DatasetClip{"walk.bvh", "dataset-1", "walk", "normal", motion::Gait::kWalk, motion::Split::kTrain,
                                        motion::MakeBuiltinWalk()});
  const motion::DatasetClip& dc = d.clips[0];
  const std::vector<motion::ClipWindow> w = {{0, 10, 30}, {0, 57, 30}};
  const torch::Tensor labels = WindowContacts(d, w, 5, 20);
  ASSERT_EQ(labels.sizes(), (std::vector<int64_t>{2, 20, 4}));
  const std::vector<uint8_t> rule = motion::AnalyzeContacts(dc.clip).contact;
  for (int i = 0; i < 2; ++i)
    for (int f = 0; f < 20; ++f)
      for (int s = 0; s < 4; ++s)
        ASSERT_EQ(labels[i][f][s].item<float>(), rule[(w[i].first + 5 + f) * 4 + s]) << "window " << i << " frame " << f;
  EXPECT_GT(labels.sum().item<float>(), 0.0f);  // the walk plants its feet
}

TEST(ContactHead, HeadOnlyTrainingFreezesTheRestAndFitsItsLabels) {
  torch::manual_seed(4);
  AinbVae vae(TinyVae(true));
  const std::vector<torch::Tensor> trainable = TrainableParameters(*vae, true);
  ASSERT_EQ(trainable.size(), 2u);  // the head's weight and bias
  const torch::Tensor before = vae->output->weight.clone();
  torch::optim::Adam opt(trainable, torch::optim::AdamOptions(0.02));
  const torch::Tensor s = torch::randn({4, 3, 12}), e = torch::randn({4, 3, 12}), m = torch::randn({4, 8, 12});
  const torch::Tensor g = torch::zeros({4, 4}).index_fill_(1, torch::tensor({0}, torch::kLong), 1.0);
  // A planted / lifted pattern over the transition frames.
  const torch::Tensor labels = (torch::arange(8).remainder(4) < 2).to(torch::kFloat32).view({1, 8, 1}).expand({4, 8, 4}).contiguous();
  vae->eval();
  double first = 0.0, last = 0.0;
  for (int k = 0; k < 150; ++k) {
    const torch::Tensor l = ContactLoss(vae->Forward(s, e, m, g).contact_logits, labels);
    if (k == 0) first = l.item<double>();
    last = TrainStep(opt, *vae, l);
  }
  EXPECT_LT(last, 0.5 * first);
  EXPECT_TRUE(torch::equal(before, vae->output->weight));
  EXPECT_FALSE(vae->output->weight.requires_grad());
  EXPECT_THROW(CheckContactOptions("train vae", 1.0, "", true), motion::Error);
  EXPECT_THROW(CheckContactOptions("train vae", 0.0, "init.safetensors", true), motion::Error);
  EXPECT_NO_THROW(CheckContactOptions("train vae", 1.0, "init.safetensors", true));
}

TEST(ContactHead, AHeadAddedToTrainedWeightsLeavesTheFingerprint) {
  torch::manual_seed(5);
  AinbVae old(TinyVae(false));
  const SafetensorsFile of = ModuleToSafetensors(*old, true);
  AinbVae with(TinyVae(true));
  // Strict loading refuses a file without the head; the head is optional on request.
  EXPECT_THROW(LoadModuleTensors(*with, of, "old.safetensors"), motion::Error);
  LoadModuleTensors(*with, of, "old.safetensors", kContactHeadName);
  EXPECT_TRUE(torch::allclose(with->output->weight, old->output->weight, 1e-3, 1e-3));
  const SafetensorsFile wf = ModuleToSafetensors(*with, true);
  EXPECT_GT(wf.tensors.size(), of.tensors.size());
  EXPECT_EQ(TensorFingerprint(wf), TensorFingerprint(of));  // a sampler for `old` still fits
}

TEST(ContactHead, TheLockTakesTheModelsContactsWhereTheyMadeTheFrames) {
  const motion::Clip walk = motion::MakeBuiltinWalk().Slice(0, 40);
  const std::vector<uint8_t> rule = motion::LockContacts(walk);
  std::vector<uint8_t> model;
  PlaceContacts(model, 40, 0, {});
  EXPECT_TRUE(model.empty());  // nothing placed: no estimate at all
  EXPECT_EQ(LockContactsWith(walk, model, {}, LockContactSource::kModel), rule);
  // The model says frames 20..29 are all in the air, frames 30..31 all planted.
  PlaceContacts(model, 40, 20, std::vector<uint8_t>(10 * 4, 0));
  PlaceContacts(model, 40, 30, std::vector<uint8_t>(2 * 4, 1));
  ASSERT_EQ(model.size(), 160u);
  EXPECT_EQ(model[0], kNoContactEstimate);
  const std::vector<uint8_t> merged = LockContactsWith(walk, model, {}, LockContactSource::kModel);
  const std::vector<uint8_t> either = LockContactsWith(walk, model, {}, LockContactSource::kEither);
  for (size_t i = 0; i < merged.size(); ++i) {
    const bool air = i >= 80 && i < 120, planted = i >= 120 && i < 128;
    EXPECT_EQ(merged[i], air ? 0 : planted ? 1 : rule[i]) << i;
    EXPECT_EQ(either[i], planted ? 1 : rule[i]) << i;
  }
  EXPECT_EQ(LockContactsWith(walk, model, {}, LockContactSource::kRule), rule);
  EXPECT_THROW(PlaceContacts(model, 40, 35, std::vector<uint8_t>(10 * 4, 0)), motion::Error);
  EXPECT_THROW(LockContactsWith(walk.Slice(0, 30), model, {}, LockContactSource::kModel), motion::Error);
  EXPECT_EQ(ParseLockContactSource("either"), LockContactSource::kEither);
  EXPECT_THROW(ParseLockContactSource("heads"), motion::Error);
  // A sample's lock is the lock with those contacts after its history.
  PredictedSample s{walk, {}, 10, 30, 0};
  s.model_contact = model;
  const motion::Clip a = LockSample(s, {}, LockContactSource::kModel).clip, b = motion::LockFeet(walk, 10, merged).clip;
  for (int f = 0; f < 40; ++f) ASSERT_EQ(a.Rotation(f, motion::kLeftKnee), b.Rotation(f, motion::kLeftKnee)) << f;
}

TEST(ContactHead, PredictionsCarryTheModelsContacts) {
  auto p = test_models::LoadTinyPredictor(test::ScratchDir("contact_models"), true);
  const motion::Clip history = motion::MakeBuiltinWalk().Slice(100, 10);
  PredictOptions o;
  o.samples = 2;
  o.diffusion_steps = 4;
  o.seed = 5;
  o.turn_deg = 45.0f;
  const Prediction a = p->Predict(history, "kick", motion::Gait::kWalk, o);
  const PredictedSample& s = a.samples[0];
  ASSERT_EQ(s.model_contact.size(), static_cast<size_t>(s.clip.FrameCount()) * 4);
  for (int f = 0; f < s.clip.FrameCount(); ++f)
    for (int k = 0; k < 4; ++k) {
      const uint8_t v = s.model_contact[f * 4 + k];
      if (f < 10) ASSERT_EQ(v, kNoContactEstimate) << "history frame " << f;
      else ASSERT_LE(v, 1) << "generated frame " << f;
    }
  // A chain keeps the earlier stage's contacts; a retransition keeps the target's.
  const Prediction more = p->Continue(s, "bow", motion::Gait::kStep, o);
  EXPECT_TRUE(std::equal(s.model_contact.begin(), s.model_contact.end(), more.samples[0].model_contact.begin()));
  const PredictedSample r = p->Retransition(s, motion::Gait::kRun, 9, o);
  ASSERT_EQ(r.model_contact.size(), s.model_contact.size());
  EXPECT_TRUE(std::equal(s.model_contact.begin() + 20 * 4, s.model_contact.end(), r.model_contact.begin() + 20 * 4));
  EXPECT_EQ(r.model_contact[0], kNoContactEstimate);
}
