#include "ml/checkpoint.h"

#include <filesystem>

#include "motion/error.h"

namespace ainb::ml {
namespace {
std::string ShapeString(const std::vector<int64_t>& s) {
  std::string out = "[";
  for (size_t i = 0; i < s.size(); ++i) out += (i ? "," : "") + std::to_string(s[i]);
  return out + "]";
}
}  // namespace

SafetensorsFile ModuleToSafetensors(torch::nn::Module& module, bool half) {
  SafetensorsFile f;
  auto add = [&](const std::string& name, const torch::Tensor& t) {
    const torch::Tensor c = t.detach().to(torch::kCPU, torch::kFloat32).contiguous();
    NamedTensor nt;
    nt.shape.assign(c.sizes().begin(), c.sizes().end());
    nt.data.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    nt.half = half;
    f.tensors[name] = std::move(nt);
  };
  for (const auto& p : module.named_parameters(true)) add(p.key(), p.value());
  for (const auto& b : module.named_buffers(true)) add(b.key(), b.value());
  return f;
}

void LoadModuleTensors(torch::nn::Module& module, const SafetensorsFile& file, const std::string& what) {
  torch::NoGradGuard no_grad;
  auto load = [&](const std::string& name, torch::Tensor& t) {
    auto it = file.tensors.find(name);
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

int Checkpointer::Resume() {
  std::error_code ec;
  if (!std::filesystem::exists(path_, ec)) return 0;
  const SafetensorsFile f = ReadSafetensors(path_);
  LoadModuleTensors(module_, f, path_);
  const auto it = f.metadata.find("epochs_done");
  return it == f.metadata.end() ? 0 : std::stoi(it->second);
}

int Checkpointer::ResumeIf(bool resume, const std::function<void(const std::string&)>& log) {
  const int done = resume ? Resume() : 0;
  if (done > 0 && log) log("resumed from " + path_ + " after epoch " + std::to_string(done));
  return done;
}

void Checkpointer::MaybeSave(int epochs_done) {
  if (std::chrono::duration<double>(std::chrono::steady_clock::now() - last_).count() >= every_s_) Save(epochs_done);
}

void Checkpointer::Save(int epochs_done) {
  SafetensorsFile f = ModuleToSafetensors(module_, false);
  f.metadata["epochs_done"] = std::to_string(epochs_done);
  WriteSafetensors(path_, f);
  last_ = std::chrono::steady_clock::now();
}

}  // namespace ainb::ml
