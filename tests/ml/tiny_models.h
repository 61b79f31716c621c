// Tiny random MDM + AinB-VAE files for the predictor's pipeline tests (the
// pipeline, not quality): DIR/mdm.safetensors and DIR/vae.safetensors,
// optionally with contact heads. Returns dir.
#pragma once

#include <memory>
#include <string>

#include <torch/torch.h>

#include "ml/ainb_vae.h"
#include "ml/checkpoint.h"
#include "ml/mdm.h"
#include "ml/predictor.h"
#include "ml/safetensors.h"
#include "motion/dataset.h"

namespace ainb::ml::test_models {

// A tiny AinB-VAE config (12 features, 3 + 8 + 3 frames, width 32) for the
// network and head tests.
inline VaeConfig TinyVaeConfig(VaeDecoder decoder = VaeDecoder::kOwmCrossAttention, bool ofe = true, bool head = false) {
  VaeConfig c;
  c.feature_dim = 12;
  c.t_s = 3;
  c.t_b = 8;
  c.t_e = 3;
  c.dim = 32;
  c.heads = 4;
  c.layers = 1;
  c.ffn = 64;
  c.latent = 8;
  c.period = 4;
  c.dropout = 0.0;
  c.decoder = decoder;
  c.orientation_extractors = ofe;
  c.contact_head = head;
  return c;
}

inline std::string MakeTinyModels(const std::string& dir, bool contact_heads = false) {
  torch::manual_seed(11);
  MdmConfig mc;
  mc.frames = 16;
  mc.dim = 32;
  mc.heads = 4;
  mc.layers = 1;
  mc.ffn = 64;
  mc.diffusion_steps = 50;
  mc.actions = {"bow", "kick", "walk"};
  mc.contact_head = contact_heads;
  MdmDenoiser mdm(mc);
  motion::FeatureStats stats;
  stats.mean.assign(motion::kFeatureDim, 0.0f);
  stats.std.assign(motion::kFeatureDim, 0.05f);  // small: decoded rotations stay near identity
  for (int j = 0; j < 24; ++j) {
    stats.mean[6 * j] = 1.0f;      // 6D identity: first column (1,0,0)
    stats.mean[6 * j + 4] = 1.0f;  // second column (0,1,0)
  }
  stats.mean[motion::kFeatureDim - 2] = 0.9f;
  SafetensorsFile mf = ModuleToSafetensors(*mdm, true);
  mf.metadata = {{"model", "mdm"}, {"config", mc.ToJson()}, {"feature_stats", stats.ToJson()}};
  WriteSafetensors(dir + "/mdm.safetensors", mf);
  VaeConfig vc;
  vc.t_b = 10;
  vc.dim = 32;
  vc.layers = 1;
  vc.ffn = 64;
  vc.latent = 8;
  vc.contact_head = contact_heads;
  AinbVae vae(vc);
  SafetensorsFile vf = ModuleToSafetensors(*vae, true);
  vf.metadata = {{"model", "ainb_vae"}, {"config", vc.ToJson()}, {"feature_stats", stats.ToJson()}};
  WriteSafetensors(dir + "/vae.safetensors", vf);
  return dir;
}

// A predictor on tiny models made afresh in `dir` (MakeTinyModels).
inline std::unique_ptr<Predictor> LoadTinyPredictor(const std::string& dir, bool contact_heads = false) {
  MakeTinyModels(dir, contact_heads);
  return Predictor::Load(dir + "/mdm.safetensors", dir + "/vae.safetensors");
}

}  // namespace ainb::ml::test_models
