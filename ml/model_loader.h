// The one path from a model file to a module: read and check the file (its
// kind), its config and feature statistics from the metadata, construct the
// module, load its tensors, evaluation mode. Used by the predictor, the
// transition model, the evaluation's contact table, the benchmark, the
// sampler's trainer and the trainers' --init. Torch inside (ml/ only).
#pragma once

#include <string>
#include <type_traits>

#include "ml/ainb_vae.h"
#include "ml/checkpoint.h"
#include "ml/mdm.h"
#include "ml/safetensors.h"
#include "motion/dataset.h"

namespace ainb::ml {

// Which file kind holds which config (ReadModelFile checks the kind).
template <typename Config>
struct ModelKind;
template <>
struct ModelKind<VaeConfig> {
  static constexpr const char* kName = "ainb_vae";
  static constexpr const char* kWhat = "an AinB-VAE model file";
};
template <>
struct ModelKind<MdmConfig> {
  static constexpr const char* kName = "mdm";
  static constexpr const char* kWhat = "an MDM model file";
};

// A model file read and checked: its tensors and metadata, config and
// feature statistics. Throws motion::Error naming the path.
template <typename Config>
struct ModelFile {
  std::string path;
  SafetensorsFile file;
  Config config;
  motion::FeatureStats stats;
};

template <typename Config>
ModelFile<Config> ReadModel(const std::string& path) {
  ModelFile<Config> m;
  m.path = path;
  m.file = ReadModelFile(path, ModelKind<Config>::kName, ModelKind<Config>::kWhat);
  m.config = Config::FromJson(RequiredMetadata(m.file, "config", path), path);
  m.stats = motion::FeatureStats::FromJson(RequiredMetadata(m.file, "feature_stats", path), path);
  return m;
}

// The module of `config` (the file's unless given) with the file's tensors,
// in evaluation mode; tensors under `optional` may be absent (checkpoint.h).
template <typename Module, typename Config>
Module BuildModel(const ModelFile<Config>& m, const Config& config, const std::string& optional = "") {
  Module module(config);
  LoadModuleTensors(*module, m.file, m.path, optional);
  if constexpr (std::is_same_v<Config, VaeConfig>) module->SetFeatureStats(m.stats);  // the stance root's units
  module->eval();
  return module;
}
template <typename Module, typename Config>
Module BuildModel(const ModelFile<Config>& m, const std::string& optional = "") {
  return BuildModel<Module>(m, m.config, optional);
}

}  // namespace ainb::ml
