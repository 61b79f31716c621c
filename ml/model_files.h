// The shipped models' file names in a model folder (assets/models), one
// place for every command, the evaluation, the benchmark and the studio.
// Torch-free.
#pragma once

#include <string>
#include <vector>

namespace ainb::ml {

inline constexpr const char* kMdmFile = "mdm.safetensors";
inline constexpr const char* kSamplerFile = "ainb_sampler.safetensors";
inline constexpr const char* kWatFile = "wat.safetensors";
inline constexpr const char* kGaitRecognizerFile = "recognizer_gait.safetensors";
inline constexpr const char* kActionRecognizerFile = "recognizer_action.safetensors";

// The transition lengths (T_b, frames) the in-betweening models are shipped
// and evaluated at, in the report's order.
inline constexpr int kTransitionLengths[] = {40, 20};

// The AinB-VAE variants: the full model, then the ablations ("w. MHSA",
// "w.o. OFE"; `ainb train vae --variant`).
inline constexpr const char* kVaeVariants[] = {"ainb", "mhsa", "no_ofe"};

// ainb_vae_t<t_b>[_<variant>].safetensors; variant "ainb" (the full model),
// "mhsa" or "no_ofe" (the ablations).
inline std::string AinbVaeFile(int t_b, const std::string& variant = "ainb") {
  return "ainb_vae_t" + std::to_string(t_b) + (variant == "ainb" ? "" : "_" + variant) + ".safetensors";
}
// The transition length (T_b, frames) of the AinB-VAE that predictions use
// (ainb predict, the studio, the bench, the evaluation's prediction table).
inline constexpr int kPredictionTransitionFrames = 40;
// Its weights: ainb_vae_t40.safetensors.
inline std::string PredictionVaeFile() { return AinbVaeFile(kPredictionTransitionFrames); }
// The diversity sampler trained on AinbVaeFile(t_b): ainb_sampler.safetensors
// for T_b = 40, ainb_sampler_t<t_b>.safetensors otherwise.
inline std::string SamplerFile(int t_b) {
  return t_b == 40 ? std::string(kSamplerFile) : "ainb_sampler_t" + std::to_string(t_b) + ".safetensors";
}
// rmi_t<t_b>.safetensors (the RMI-style baseline).
inline std::string RmiFile(int t_b) { return "rmi_t" + std::to_string(t_b) + ".safetensors"; }

// Every generative model the evaluation may read, in the report's order.
inline std::vector<std::string> GenerativeModelFiles() {
  return {AinbVaeFile(40), AinbVaeFile(20), AinbVaeFile(40, "mhsa"), AinbVaeFile(40, "no_ofe"), kMdmFile, kSamplerFile,
          kWatFile, RmiFile(40), RmiFile(20)};
}

}  // namespace ainb::ml
