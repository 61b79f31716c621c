#include "ml/checkpoint.h"

#include <filesystem>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include <ATen/CPUGeneratorImpl.h>
#include <nlohmann/json.hpp>

#include "motion/error.h"

namespace ainb::ml {
namespace {
std::string ShapeString(const std::vector<int64_t>& s) {
  std::string out = "[";
  for (size_t i = 0; i < s.size(); ++i) out += (i ? "," : "") + std::to_string(s[i]);
  return out + "]";
}
}  // namespace

// A float copy of a tensor for a safetensors file.
static NamedTensor ToNamed(const torch::Tensor& t, bool half) {
  const torch::Tensor c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
  NamedTensor nt;
  nt.shape.assign(c.sizes().begin(), c.sizes().end());
  nt.data.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  nt.half = half;
  return nt;
}

SafetensorsFile ModuleToSafetensors(torch::nn::Module& module, bool half) {
  SafetensorsFile f;
  auto add = [&](const std::string& name, const torch::Tensor& t) { f.tensors[name] = ToNamed(t, half); };
  for (const auto& p : module.named_parameters(true)) add(p.key(), p.value());
  for (const auto& b : module.named_buffers(true)) add(b.key(), b.value());
  return f;
}

void LoadModuleTensors(torch::nn::Module& module, const SafetensorsFile& file, const std::string& what,
                       const std::string& optional) {
  torch::NoGradGuard no_grad;
  auto load = [&](const std::string& name, torch::Tensor& t) {
    auto it = file.tensors.find(name);
    if (it == file.tensors.end() && !optional.empty() && name.rfind(optional + ".", 0) == 0) return;
    if (it == file.tensors.end()) throw motion::Error(what + ": weights lack tensor '" + name + "' (wrong model file?)");
    const std::vector<int64_t> want(t.sizes().begin(), t.sizes().end());
    if (it->second.shape != want)
      throw motion::Error(what + ": tensor '" + name + "' is " + ShapeString(it->second.shape) + ", the model needs " +
                          ShapeString(want));
    const torch::Tensor src = torch::from_blob(const_cast<float*>(it->second.data.data()), want, torch::kFloat32);
    t.copy_(src);
  };
  for (auto& p : module.named_parameters(true)) load(p.key(), p.value());
  for (auto& b : module.named_buffers(true)) load(b.key(), b.value());
}

namespace {

// The optimizer's state map key for a parameter: LibTorch 1.13 keys it by
// the printed TensorImpl address, later versions by the address itself.
template <class Key>
Key StateKey(const torch::Tensor& p) {
  if constexpr (std::is_same_v<Key, std::string>) {
    std::ostringstream s;
    s << p.unsafeGetTensorImpl();
    return s.str();
  } else {
    return static_cast<Key>(p.unsafeGetTensorImpl());
  }
}
using StateMap = std::decay_t<decltype(std::declval<torch::optim::Optimizer&>().state())>;
using OptimizerStateKey = StateMap::key_type;

std::vector<torch::Tensor> OptimizedParameters(torch::optim::Optimizer& opt) {
  std::vector<torch::Tensor> out;
  for (auto& group : opt.param_groups())
    for (auto& p : group.params()) out.push_back(p);
  return out;
}

torch::Tensor FromNamed(const NamedTensor& nt) {
  return torch::from_blob(const_cast<float*>(nt.data.data()), nt.shape, torch::kFloat32).clone();
}

// Adam and AdamW keep the same per-parameter state under two types.
template <class State>
void SaveMoments(torch::optim::Optimizer& opt, SafetensorsFile& f) {
  const std::vector<torch::Tensor> params = OptimizedParameters(opt);
  for (size_t i = 0; i < params.size(); ++i) {
    const auto it = opt.state().find(StateKey<OptimizerStateKey>(params[i]));
    if (it == opt.state().end()) continue;  // no step taken yet
    const State& st = static_cast<const State&>(*it->second);
    const std::string prefix = "optimizer/" + std::to_string(i) + "/";
    f.tensors[prefix + "exp_avg"] = ToNamed(st.exp_avg(), false);
    f.tensors[prefix + "exp_avg_sq"] = ToNamed(st.exp_avg_sq(), false);
    f.metadata[prefix + "step"] = std::to_string(st.step());
  }
}

template <class State>
void LoadMoments(torch::optim::Optimizer& opt, const SafetensorsFile& f, const std::string& what) {
  const std::vector<torch::Tensor> params = OptimizedParameters(opt);
  opt.state().clear();
  for (size_t i = 0; i < params.size(); ++i) {
    const std::string prefix = "optimizer/" + std::to_string(i) + "/";
    const auto m = f.tensors.find(prefix + "exp_avg"), v = f.tensors.find(prefix + "exp_avg_sq");
    const auto step = f.metadata.find(prefix + "step");
    if (m == f.tensors.end() || v == f.tensors.end() || step == f.metadata.end()) continue;
    const std::vector<int64_t> want(params[i].sizes().begin(), params[i].sizes().end());
    if (m->second.shape != want || v->second.shape != want)
      throw motion::Error(what + ": optimizer state " + std::to_string(i) + " does not fit the model's parameter");
    auto st = std::make_unique<State>();
    st->step(std::stoll(step->second));
    st->exp_avg(FromNamed(m->second).to(params[i].device()));  // a checkpoint resumes on any device
    st->exp_avg_sq(FromNamed(v->second).to(params[i].device()));
    opt.state()[StateKey<OptimizerStateKey>(params[i])] = std::move(st);
  }
}

std::string Hex(const torch::Tensor& bytes) {
  const torch::Tensor c = bytes.contiguous();
  const uint8_t* p = c.data_ptr<uint8_t>();
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(static_cast<size_t>(c.numel()) * 2);
  for (int64_t i = 0; i < c.numel(); ++i) {
    out += digits[p[i] >> 4];
    out += digits[p[i] & 15];
  }
  return out;
}

torch::Tensor Unhex(const std::string& hex, const std::string& what) {
  if (hex.size() % 2) throw motion::Error(what + ": bad generator state");
  torch::Tensor t = torch::empty({static_cast<int64_t>(hex.size() / 2)}, torch::kUInt8);
  uint8_t* p = t.data_ptr<uint8_t>();
  for (size_t i = 0; i < hex.size(); i += 2) p[i / 2] = static_cast<uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16));
  return t;
}

bool IsAdam(torch::optim::Optimizer& o) { return dynamic_cast<torch::optim::Adam*>(&o) != nullptr; }
bool IsAdamW(torch::optim::Optimizer& o) { return dynamic_cast<torch::optim::AdamW*>(&o) != nullptr; }

}  // namespace

TrainingCheckpoint::TrainingCheckpoint(torch::nn::Module& module, torch::optim::Optimizer& optimizer, std::string path,
                                       double every_minutes, bool resume)
    : module_(module), optimizer_(optimizer), path_(std::move(path)), every_s_(every_minutes * 60.0), resume_(resume) {
  if (!IsAdam(optimizer) && !IsAdamW(optimizer))
    throw std::invalid_argument("TrainingCheckpoint stores Adam or AdamW state only");
}

std::optional<TrainingPosition> TrainingCheckpoint::Load() {
  std::error_code ec;
  if (!resume_ || !std::filesystem::exists(path_, ec)) return std::nullopt;
  const SafetensorsFile f = ReadSafetensors(path_);
  LoadModuleTensors(module_, f, path_);
  if (IsAdam(optimizer_)) LoadMoments<torch::optim::AdamParamState>(optimizer_, f, path_);
  else LoadMoments<torch::optim::AdamWParamState>(optimizer_, f, path_);
  TrainingPosition pos;
  try {
    const nlohmann::json j = nlohmann::json::parse(RequiredMetadata(f, "position", path_));
    pos.epoch = j.at("epoch");
    pos.step = j.at("step");
    pos.sums = j.at("sums").get<std::vector<double>>();
  } catch (const nlohmann::json::exception& e) {
    throw motion::Error(path_ + ": bad checkpoint position (" + e.what() + ")");
  }
  pos.epoch_rng = RequiredMetadata(f, "epoch_rng", path_);
  torch::Generator gen = at::detail::getDefaultCPUGenerator();
  std::lock_guard<std::mutex> lock(gen.mutex());
  gen.set_state(Unhex(RequiredMetadata(f, "torch_rng", path_), path_));
  return pos;
}

bool TrainingCheckpoint::Due() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - last_).count() >= every_s_;
}

void TrainingCheckpoint::Save(const TrainingPosition& at) {
  SafetensorsFile f = ModuleToSafetensors(module_, false);
  if (IsAdam(optimizer_)) SaveMoments<torch::optim::AdamParamState>(optimizer_, f);
  else SaveMoments<torch::optim::AdamWParamState>(optimizer_, f);
  f.metadata["epochs_done"] = std::to_string(at.epoch);
  f.metadata["position"] = nlohmann::json{{"epoch", at.epoch}, {"step", at.step}, {"sums", at.sums}}.dump();
  f.metadata["epoch_rng"] = at.epoch_rng;
  {
    torch::Generator gen = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(gen.mutex());
    f.metadata["torch_rng"] = Hex(gen.get_state());
  }
  WriteSafetensors(path_, f);
  last_ = std::chrono::steady_clock::now();
}

}  // namespace ainb::ml
