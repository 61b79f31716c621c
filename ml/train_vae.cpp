#include "ml/train_vae.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <optional>
#include <random>

#include <torch/torch.h>

#include "ml/model_loader.h"
#include "ml/ainb_vae.h"
#include "ml/checkpoint.h"
#include "ml/contact_head.h"
#include "ml/runtime.h"
#include "ml/train_common.h"
#include "ml/train_steps.h"
#include "ml/device.h"
#include "ml/distill_windows.h"
#include "ml/transition_model.h"
#include "ml/torch_fk.h"
#include "ml/windows.h"
#include "motion/tempo_warp.h"
#include "ml/safetensors.h"
#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"
#include "motion/file_util.h"

namespace ainb::ml {
namespace {

void SaveVae(AinbVae& model, const std::string& path, const VaeConfig& c, const motion::FeatureStats& stats,
             const std::map<std::string, std::string>& extra, bool half) {
  SafetensorsFile f = ModuleToSafetensors(*model, half);
  f.metadata = extra;
  f.metadata["model"] = "ainb_vae";
  f.metadata["config"] = c.ToJson();
  f.metadata["feature_stats"] = stats.ToJson();
  WriteSafetensors(path, f);
}

}  // namespace

VaeStepLoss VaeTrainingLoss(const VaeForward& model, const VaeTrainOptions& o, const FeatureScale& scale,
                            const torch::Tensor& x, const torch::Tensor& g, const torch::Tensor& contacts) {
  const VaeConfig& c = o.config;
  const torch::Tensor start = x.narrow(1, 0, c.t_s), mid = x.narrow(1, c.t_s, c.t_b), end = x.narrow(1, c.t_s + c.t_b, c.t_e);
  const VaeOutput out = model(start, end, mid, g);
  const VaeLoss loss = ComputeVaeLoss(out, mid, o.w_mse, o.w_kl, o.w_root);
  VaeStepLoss l{loss.total, loss.mse, loss.kl, torch::Tensor(), torch::Tensor()};
  if (out.contact_logits.defined() && contacts.defined()) {
    l.contact = ContactLoss(out.contact_logits, contacts);
    // Head only: the frames' terms are reported, not trained.
    l.total = o.only_contact_head ? o.w_contact * l.contact : l.total + o.w_contact * l.contact;
  }
  const bool foot = o.w_foot > 0.0 && !o.only_contact_head, pos = o.w_pos > 0.0 && !o.only_contact_head;
  if (foot || pos) {
    // The transition with both seams: the last start frame, the generated
    // frames, the first end frame (positions in metres).
    const torch::Tensor predicted = torch::cat({start.narrow(1, c.t_s - 1, 1), out.transition, end.narrow(1, 0, 1)}, 1);
    const torch::Tensor real = x.narrow(1, c.t_s - 1, c.t_b + 2);
    torch::Tensor real_positions;
    {
      torch::NoGradGuard ng;
      real_positions = FeaturePositions(real * scale.std + scale.mean, motion::CanonicalSkeleton());
    }
    const torch::Tensor positions = FeaturePositions(predicted * scale.std + scale.mean, motion::CanonicalSkeleton());
    if (foot) {
      l.foot = FootContactLoss(positions, real_positions, 30.0f);
      l.total = l.total + o.w_foot * l.foot;
    }
    if (pos) {
      // The generated frames only (the seams are the contexts' own).
      l.pos = PositionL1(positions.narrow(1, 1, c.t_b), real_positions.narrow(1, 1, c.t_b));
      l.total = l.total + o.w_pos * l.pos;
    }
  }
  return l;
}

torch::Tensor ImposedTurnLoss(AinbVaeImpl& model, const VaeConfig& c, const FeatureScale& scale, const torch::Tensor& x,
                              const torch::Tensor& g, const torch::Tensor& noise) {
  const torch::Tensor start = x.narrow(1, 0, c.t_s), end = x.narrow(1, c.t_s + c.t_b, c.t_e);
  const torch::Tensor cond = model.Condition(start, end, g);
  const auto [mu, logvar] = model.Prior(cond);
  // The prior learns from the KL term alone: this term shapes the decoder
  // for the latents the prior gives, not the prior itself.
  const torch::Tensor z = (mu + noise * (0.5 * logvar).exp()).detach();
  const torch::Tensor made = model.Decode(z, cond, start, end);
  const torch::Tensor framed = torch::cat({start.narrow(1, c.t_s - 1, 1), made, end.narrow(1, 0, 1)}, 1);
  // Walk and Step always have a foot down (Jog and Run fly).
  const torch::Tensor grounded = g.select(1, static_cast<int64_t>(motion::Gait::kWalk)) + g.select(1, static_cast<int64_t>(motion::Gait::kStep));
  return StanceFootLoss(FeaturePositions(framed * scale.std + scale.mean, motion::CanonicalSkeleton()), grounded, 30.0f);
}

namespace {

// The stance root's settings of `o` applied to `config` (those set).
void ApplyStanceSettings(const VaeTrainOptions& o, VaeConfig& config) {
  if (!std::isnan(o.stance_residual_floor)) config.stance_residual_floor = o.stance_residual_floor;
  if (o.stance_residual_smoothing >= 0) config.stance_residual_smoothing = o.stance_residual_smoothing;
  if (const std::string problem = config.StanceSettingsProblem(); !problem.empty()) throw motion::Error("train vae: " + problem);
}

}  // namespace

void SetVaeDecodeSettings(const VaeTrainOptions& o) {
  if (o.init.empty() || o.out.empty()) throw motion::Error("train vae: --settings-only needs --init and --out");
  if (std::isnan(o.stance_residual_floor) && o.stance_residual_smoothing < 0)
    throw motion::Error("train vae: --settings-only needs --stance-residual-floor or --stance-residual-smoothing");
  ModelFile<VaeConfig> m = ReadModel<VaeConfig>(o.init);
  if (!m.config.stance_root) throw motion::Error(o.init + ": has no stance root, so no stance settings to set");
  ApplyStanceSettings(o, m.config);
  m.file.metadata["config"] = m.config.ToJson();
  m.file.metadata["settings_command"] = o.command_line;
  WriteSafetensors(o.out, m.file);
}

VaeTrainReport TrainVae(const VaeTrainOptions& options) {
  CheckContactOptions("train vae", options.w_contact, options.init, options.only_contact_head);
  if (!(options.turn_warp >= 0.0 && options.turn_warp <= kMaxTurnWarpFraction))
    throw motion::Error("train vae: --turn-warp must be in 0.." + std::to_string(static_cast<int>(kMaxTurnWarpFraction)));
  if (options.turn_warp_redraw && !(options.turn_warp > 0.0)) throw motion::Error("train vae: --turn-warp-redraw needs --turn-warp > 0");
  if (!(options.tempo_warp >= 0.0 && options.tempo_warp <= motion::kMaxTempoWarpRange)) {
    char range[64];
    std::snprintf(range, sizeof range, "0..%g", motion::kMaxTempoWarpRange);
    throw motion::Error(std::string("train vae: --tempo-warp must be in ") + range);
  }
  if (options.tempo_warp > 0.0 && !(options.turn_warp > 0.0)) throw motion::Error("train vae: --tempo-warp needs --turn-warp > 0");
  if (!(options.stop_warp >= 0.0 && options.stop_warp <= 1.0)) throw motion::Error("train vae: --stop-warp must be in 0..1");
  if (options.stop_warp > 0.0 && !(options.turn_warp > 0.0)) throw motion::Error("train vae: --stop-warp needs --turn-warp > 0");
  if (!(options.lock_distill >= 0.0 && options.lock_distill <= kMaxLockDistillFraction)) {
    char range[64];
    std::snprintf(range, sizeof range, "0..%g", kMaxLockDistillFraction);
    throw motion::Error(std::string("train vae: --lock-distill must be in ") + range);
  }
  if (options.lock_distill > 0.0 && options.init.empty())
    throw motion::Error("train vae: --lock-distill needs --init (the model whose locked transitions it learns)");
  // With --init the architecture and the normalisation are the file's.
  VaeTrainOptions o = options;
  std::optional<ModelFile<VaeConfig>> init;
  if (!o.init.empty()) {
    init = ReadModel<VaeConfig>(o.init);
    o.config = init->config;
  }
  if (o.w_contact > 0.0) o.config.contact_head = true;
  if (o.stance_root) o.config.stance_root = true;
  ApplyStanceSettings(o, o.config);
  if (o.config.stance_root && !o.config.contact_head)
    throw motion::Error("train vae: --stance-root needs a contact head (--w-contact > 0, or an --init model with one)");
  TrainingRun run = StartTraining("train vae", o.out, o.threads, o.seed, o.data_dir, o.progress, o.mirror, o.device);
  const torch::Device device = TorchDevice(o.device);
  const motion::Dataset& data = run.data;
  std::mt19937_64& rng = run.rng;
  const VaeConfig& c = o.config;
  auto log = [&](const std::string& s) { run.Log(s); };
  std::vector<motion::ClipWindow> train =
      motion::InbetweenWindows(data, motion::Split::kTrain, c.t_s, c.t_b, c.t_e, o.stride);
  std::vector<motion::ClipWindow> test =
      motion::InbetweenWindows(data, motion::Split::kVal, c.t_s, c.t_b, c.t_e, std::max(o.stride, 10));
  if (train.empty()) throw motion::Error(data.root + ": no gait windows in the train split");
  std::shuffle(train.begin(), train.end(), rng);
  if (o.max_windows > 0 && static_cast<int>(train.size()) > o.max_windows) train.resize(o.max_windows);
  if (test.size() > 2000) test.resize(2000);
  const motion::FeatureStats stats = init ? init->stats : motion::FeatureStats::Compute(data, train, static_cast<int>(c.t_s - 1));
  // The heading changes the training windows span (last start frame to
  // first end frame): the predictor draws its default turns from this range.
  std::vector<float> turns;
  for (const motion::ClipWindow& w : train) turns.push_back(InbetweenTurnDeg(data, w, static_cast<int>(c.t_s), static_cast<int>(c.t_b)));
  std::sort(turns.begin(), turns.end());
  const float turn_p95_deg = turns[std::min(turns.size() - 1, static_cast<size_t>(0.95 * turns.size()))];
  std::vector<int> bins_before, bins_after;
  train = BalanceTurns(data, train, static_cast<int>(c.t_s), static_cast<int>(c.t_b), o.balance_turns, &bins_before, &bins_after);
  // The card's and the log's line on the windows: their turn bins and any pivot-turned copies.
  std::string windows_text = BalanceTurnsText(bins_before, bins_after, o.balance_turns);
  // The windows move to the device once, so a step's batch is gathered there.
  WindowTensor tw = BuildInbetweenWindows(data, train, stats, c);
  // The rule's contacts of the transition frames, the head's labels.
  torch::Tensor contacts = c.contact_head ? WindowContacts(data, train, c.t_s, c.t_b) : torch::Tensor();
  std::string distill_text;
  if (o.lock_distill > 0.0) {
    // Self-distilled copies, made once by the init model; they sit with the
    // real windows, so redrawn pivot-turned copies never replace them.
    const std::unique_ptr<TransitionModel> teacher = TransitionModel::Load(o.init);
    std::vector<motion::ClipWindow> distilled_windows;
    LockDistillStats ds;
    const motion::Dataset distilled = LockDistilledWindows(
        data, train, *teacher, static_cast<int>(c.t_s), static_cast<int>(c.t_b), static_cast<int>(c.t_e),
        static_cast<int>(std::llround(o.lock_distill * static_cast<double>(train.size()))), kImposedTurnMaxDeg, rng,
        distilled_windows, &ds);
    if (!distilled_windows.empty()) {
      const WindowTensor dw = BuildInbetweenWindows(distilled, distilled_windows, stats, c);
      tw = {torch::cat({tw.x, dw.x}), torch::cat({tw.gait, dw.gait})};
      if (contacts.defined()) contacts = torch::cat({contacts, WindowContacts(distilled, distilled_windows, c.t_s, c.t_b)});
    }
    char t[400];
    std::snprintf(t, sizeof t, "; plus %d self-distilled copies, %g per window (the init model's transitions into placed "
                  "real targets turned by up to %.0f deg either way, through the foot lock, ml::LockDistilledWindows: "
                  "sliding %.1f cm/s as made, %.1f locked; %.1f%% of their frames out of reach)",
                  ds.windows, o.lock_distill, kImposedTurnMaxDeg, ds.raw_sliding_cm_s, ds.locked_sliding_cm_s,
                  100.0 * ds.unreachable_share);
    distill_text = t;
  }
  // Pivot-turned copies of `from` (TurnWarpedWindows) appended after the
  // first `real` windows of tw and contacts (replacing any earlier copies).
  std::vector<motion::ClipWindow> warp_sources;
  const int64_t real = tw.x.size(0);
  auto set_copies = [&](const std::vector<motion::ClipWindow>& from, double fraction, torch::Device to) {
    std::vector<motion::ClipWindow> warped_windows, sources;
    const motion::Dataset warped = TurnWarpedWindows(data, from, fraction, kImposedTurnMaxDeg, static_cast<int>(c.t_s),
                                                     static_cast<int>(c.t_b), rng, warped_windows, &sources,
                                                     static_cast<float>(o.tempo_warp), static_cast<float>(o.stop_warp));
    if (warped_windows.empty()) return sources;
    const WindowTensor ww = BuildInbetweenWindows(warped, warped_windows, stats, c);
    tw = {torch::cat({tw.x.narrow(0, 0, real), ww.x.to(to)}), torch::cat({tw.gait.narrow(0, 0, real), ww.gait.to(to)})};
    if (contacts.defined())
      contacts = torch::cat({contacts.narrow(0, 0, real), WindowContacts(warped, warped_windows, c.t_s, c.t_b).to(to)});
    return sources;
  };
  if (o.turn_warp > 0.0) {
    warp_sources = set_copies(train, o.turn_warp, torch::kCPU);
    char tempo[160] = "";
    if (o.tempo_warp > 0.0)
      std::snprintf(tempo, sizeof tempo, "; each first re-timed from %g-%g x its transition frames of real motion, motion::WarpTempo",
                    1.0 - o.tempo_warp, 1.0 + o.tempo_warp);
    char stop[200] = "";
    if (o.stop_warp > 0.0)
      std::snprintf(stop, sizeof stop, "; %g of them slowed to a stop over the transition, to %g-%g x the real speed, "
                    "motion::SlowToStop", o.stop_warp, motion::kMinStopRate, kMaxStopCopyRate);
    char t[680];
    std::snprintf(t, sizeof t, "; plus %zu pivot-turned copies, %g per window (turns of up to %.0f deg either way added "
                  "over the transition frames about the planted foot, motion::WarpTurn%s%s%s)",
                  warp_sources.size(), o.turn_warp, kImposedTurnMaxDeg, tempo, stop,
                  o.turn_warp_redraw ? "; the same windows turned anew each epoch" : "");
    windows_text += t;
  }
  windows_text += distill_text;
  log(windows_text);
  tw = {tw.x.to(device), tw.gait.to(device)};
  if (contacts.defined()) contacts = contacts.to(device);
  const FeatureScale scale{torch::tensor(stats.mean).to(device), torch::tensor(stats.std).to(device)};
  WindowTensor vw = test.empty() ? WindowTensor{} : BuildInbetweenWindows(data, test, stats, c);
  if (vw.x.defined()) vw = {vw.x.to(device), vw.gait.to(device)};
  const torch::Tensor val_contacts =
      c.contact_head && !test.empty() ? WindowContacts(data, test, c.t_s, c.t_b).to(device) : torch::Tensor();
  log("train vae (" + c.VariantName() + ", T_b=" + std::to_string(c.t_b) + "): " + std::to_string(train.size()) +
      " train windows, " + std::to_string(test.size()) + " validation windows from " + std::to_string(data.clips.size()) + " clips");

  AinbVae model(c);
  if (init) LoadModuleTensors(*model, init->file, o.init, kContactHeadName);
  model->SetFeatureStats(stats);
  model->to(device);
  torch::optim::Adam opt(TrainableParameters(*model, o.only_contact_head), torch::optim::AdamOptions(o.lr));
  const int64_t N = tw.x.size(0), steps_per_epoch = (N + o.batch - 1) / o.batch;
  VaeTrainReport rep;
  rep.windows = static_cast<int>(N);
  TrainingCheckpoint ckpt(*model, opt, o.out + ".ckpt", o.checkpoint_minutes, o.resume);
  EpochLoop loop = CheckpointedEpochLoop(o, steps_per_epoch, ckpt, {"mse", "kl"});
  const bool foot_term = o.w_foot > 0.0 && !o.only_contact_head;
  if (foot_term) loop.term_names.push_back("foot");
  const bool pos_term = o.w_pos > 0.0 && !o.only_contact_head;
  if (pos_term) loop.term_names.push_back("pos");
  const bool turn_term = o.w_turn > 0.0 && !o.only_contact_head;
  if (turn_term) loop.term_names.push_back("turn");
  if (c.contact_head) loop.term_names.push_back("contact");
  const int64_t turn_batch = std::max<int64_t>(1, o.batch / 2);
  WindowTensor turned;  // this epoch's imposed-turn conditions
  const VaeForward forward = [&](const torch::Tensor& s, const torch::Tensor& e, const torch::Tensor& m, const torch::Tensor& g) {
    return model->Forward(s, e, m, g);
  };
  torch::Tensor perm;
  const EpochsDone done = RunEpochs(
      run, loop,
      [&] {
        // Head only: the frozen rest runs as at inference (no dropout).
        if (o.only_contact_head) model->eval();
        else model->train();
        // Each epoch's copies turn anew: the same windows (so N stays), new
        // turns. The first epoch redraws too (the set-up's turns only fixed
        // the windows and N): then every epoch's turns come from its own
        // saved generator state, which is what makes a resumed run exact.
        if (o.turn_warp_redraw && !warp_sources.empty()) {
          set_copies(warp_sources, 1.0, device);
          if (tw.x.size(0) != N) throw motion::Error("train vae: the redrawn pivot-turned copies changed the window count");
        }
        perm = torch::tensor(ShuffledIndices(N, rng), torch::kLong).to(device);
        if (turn_term) {
          turned = BuildImposedTurnWindows(data, train, stats, c, static_cast<int>(steps_per_epoch * turn_batch), kImposedTurnMaxDeg, rng);
          turned = {turned.x.to(device), turned.gait.to(device)};
        }
      },
      [&](int64_t s) {
        const torch::Tensor idx = perm.narrow(0, s * o.batch, std::min<int64_t>(o.batch, N - s * o.batch));
        const VaeStepLoss loss = VaeTrainingLoss(forward, o, scale, tw.x.index_select(0, idx), tw.gait.index_select(0, idx),
                                                 contacts.defined() ? contacts.index_select(0, idx) : torch::Tensor());
        torch::Tensor total = loss.total, turn;
        if (turn_term) {
          const torch::Tensor noise = torch::randn({turn_batch, c.latent}, tw.x.options());
          turn = ImposedTurnLoss(*model, c, scale, turned.x.narrow(0, s * turn_batch, turn_batch),
                                 turned.gait.narrow(0, s * turn_batch, turn_batch), noise);
          total = total + o.w_turn * turn;
        }
        StepLosses l = {TrainStep(opt, *model, total), loss.mse.item<double>(), loss.kl.item<double>()};
        if (foot_term) l.push_back(loss.foot.item<double>());
        if (pos_term) l.push_back(loss.pos.item<double>());
        if (turn_term) l.push_back(turn.item<double>());
        if (c.contact_head) l.push_back(loss.contact.item<double>());
        return l;
      });
  rep.epochs_done = done.epochs_done;
  rep.steps = done.steps;
  rep.final_loss = done.final_loss;
  rep.final_mse = FinalTerm(loop, done, "mse");
  rep.final_kl = FinalTerm(loop, done, "kl");
  rep.final_foot_m_s = FinalTerm(loop, done, "foot");
  rep.final_pos_m = FinalTerm(loop, done, "pos");
  rep.final_turn = FinalTerm(loop, done, "turn");
  rep.final_contact = FinalTerm(loop, done, "contact");
  // Held-out reconstruction error (posterior z), in normalised units.
  if (vw.x.defined() && vw.x.size(0) > 0) {
    torch::NoGradGuard ng;
    model->eval();
    const torch::Tensor x = vw.x;
    const VaeOutput out = model->Forward(x.narrow(1, 0, c.t_s), x.narrow(1, c.t_s + c.t_b, c.t_e), x.narrow(1, c.t_s, c.t_b), vw.gait);
    rep.test_mse = torch::mse_loss(out.transition, x.narrow(1, c.t_s, c.t_b)).item<double>();
    if (c.contact_head) rep.val_contacts = MeasureContactAgreement(out.contact_logits, val_contacts);
  }
  rep.seconds = run.Seconds();
  char num[64];
  std::map<std::string, std::string> meta = {{"epochs_done", std::to_string(rep.epochs_done)},
                                             {"steps", std::to_string(rep.steps)},
                                             {"train_windows", std::to_string(rep.windows)},
                                             {"seed", std::to_string(o.seed)},
                                             {"command", o.command_line}};
  std::snprintf(num, sizeof num, "%.1f", turn_p95_deg);
  meta["turn_range_deg"] = num;
  meta["mirror"] = o.mirror ? "true" : "false";
  meta["balance_turns"] = std::to_string(o.balance_turns);
  if (o.turn_warp > 0.0) {
    std::snprintf(num, sizeof num, "%g", o.turn_warp);
    meta["turn_warp"] = num;
    if (o.turn_warp_redraw) meta["turn_warp_redraw"] = "true";
    if (o.tempo_warp > 0.0) {
      std::snprintf(num, sizeof num, "%g", o.tempo_warp);
      meta["tempo_warp"] = num;
    }
    if (o.stop_warp > 0.0) {
      std::snprintf(num, sizeof num, "%g", o.stop_warp);
      meta["stop_warp"] = num;
    }
  }
  if (turn_term) {
    std::snprintf(num, sizeof num, "%g", o.w_turn);
    meta["w_turn"] = num;
  }
  if (pos_term) {
    std::snprintf(num, sizeof num, "%g", o.w_pos);
    meta["w_pos"] = num;
  }
  if (o.lock_distill > 0.0) {
    std::snprintf(num, sizeof num, "%g", o.lock_distill);
    meta["lock_distill"] = num;
  }
  if (!o.init.empty()) meta["init"] = std::filesystem::path(o.init).filename().string();
  std::snprintf(num, sizeof num, "%.6f", rep.final_loss);
  meta["final_loss"] = num;
  SaveVae(model, o.out, c, stats, meta, true);

  // The model card beside the weights.
  std::string foot_text;
  if (foot_term) {
    char f[256];
    std::snprintf(f, sizeof f, " + %g*foot contact (FK on the canonical skeleton: ankle/toe speed where the real foot is planted, "
                  "last epoch %.1f cm/s)", o.w_foot, 100.0 * rep.final_foot_m_s);
    foot_text = f;
  }
  if (pos_term) {
    char f[200];
    std::snprintf(f, sizeof f, " + %g*global position (FK on the canonical skeleton: the joints' mean absolute error, "
                  "last epoch %.1f cm)", o.w_pos, 100.0 * rep.final_pos_m);
    foot_text += f;
  }
  if (turn_term) {
    char f[256];
    std::snprintf(f, sizeof f, " + %g*imposed-turn stance foot (prior samples into start contexts turned by up to %.0f deg, "
                  "batch %lld per step: ml::StanceFootLoss, the planted feet's speed + their hovering, last epoch %.4f)",
                  o.w_turn, kImposedTurnMaxDeg, static_cast<long long>(turn_batch), rep.final_turn);
    foot_text += f;
  }
  std::string card = "# AinB-VAE (" + c.VariantName() + ", T_b = " + std::to_string(c.t_b) + ")\n\n";
  char buf[8192];
  std::snprintf(buf, sizeof buf,
                "- Weights: `%s` (safetensors, F16; metadata holds the config and feature statistics)\n"
                "- Architecture: start/end/in-betweening Transformer encoders (dim %lld, %lld heads, %lld layers, FFN %lld, "
                "periodic positional encoding, period %lld; periodic causal bias in the in-betweening encoder), action MLP, "
                "root translation decoded as an offset from the line between the contexts: %s, "
                "%s: %s, "
                "posterior and learnable-prior MLPs (latent %lld), %s, output T_b x %lld features\n"
                "- Data: %s, gait clips (Walk/Jog/Run/Step), train split (docs/data.md)%s; %d windows of %lld+%lld+%lld "
                "frames at stride %d, canonicalised on the last start frame; %s\n"
                "- Training: Adam lr %g, batch %d, loss %g*MSE + %g*KL (root-translation features weighted x%g in the MSE)%s, seed %llu, %d of %d epoch(s)%s, %lld steps, %.1f min on %s\n"
                "- Heading change across the training windows: 95th percentile %.0f deg (the predictor's default turn range)\n"
                "- Final (last epoch means): loss %.4f, MSE %.4f, KL %.3f; validation-split reconstruction MSE %.4f (normalised features)\n"
                "- Command: `%s`\n",
                std::filesystem::path(o.out).filename().c_str(), static_cast<long long>(c.dim), static_cast<long long>(c.heads),
                static_cast<long long>(c.layers), static_cast<long long>(c.ffn), static_cast<long long>(c.period),
                c.root_residual ? "yes" : "no", kStanceRootCardName, c.stance_root ? "yes" : "no",
                static_cast<long long>(c.latent),
                c.decoder == VaeDecoder::kSelfAttention ? "self-attention decoder (ablation w. MHSA)"
                : c.orientation_extractors          ? "orientation-warping module + cross-attention decoder"
                                                    : "OWM without orientation feature extractors (ablation w.o. OFE) + cross-attention decoder",
                static_cast<long long>(c.feature_dim), data.root.c_str(),
                MirrorNote(o.mirror), rep.windows, static_cast<long long>(c.t_s),
                static_cast<long long>(c.t_b), static_cast<long long>(c.t_e), o.stride, windows_text.c_str(), o.lr, o.batch, o.w_mse, o.w_kl, o.w_root,
                foot_text.c_str(), static_cast<unsigned long long>(o.seed), rep.epochs_done, o.epochs,
                rep.epochs_done < o.epochs ? " (stopped by --max-minutes)" : "", static_cast<long long>(rep.steps),
                rep.seconds / 60.0, DeviceDescription(device).c_str(), turn_p95_deg, rep.final_loss, rep.final_mse, rep.final_kl, rep.test_mse, o.command_line.c_str());
  card += buf;
  card += ContactCardLines({o.init, o.only_contact_head, c.contact_head, "its frames and its diversity sampler are",
                            "per transition frame", "posterior z", o.w_contact, rep.final_contact, rep.val_contacts});
  card += "\nData: Bandai-Namco Research Motion Dataset (Kobayashi et al. 2023), CC BY-NC 4.0: the weights are "
          "derived from it and inherit its non-commercial terms.\n";
  motion::WriteFileAtomic(o.out + ".md", card);
  return rep;
}

}  // namespace ainb::ml
