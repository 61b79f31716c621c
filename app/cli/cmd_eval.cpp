// `ainb eval`: runs the evaluation (ml/evaluate.h) and writes report.md,
// metrics.json and PNG plots (cairo) into --out.
#include <cairo.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <sstream>

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cli/commands.h"
#include "app/cli/eval_report.h"
#include "app/cli/options.h"
#include "ml/evaluate.h"
#include "ml/metrics.h"
#include "ml/runtime.h"
#include "motion/error.h"
#include "motion/file_util.h"

namespace ainb::cli {
namespace {

using nlohmann::json;

struct EvalArgs {
  ml::EvalOptions o;
  std::string out;
  std::string methods;
  std::string seeds;
  std::string image_prefix;
  int threads = 0;
  bool no_prediction = false;
  std::string command_line;
};

// A grouped bar chart: groups (x) x series (colours) of values, PNG.
void BarChart(const std::string& path, const std::string& title, const std::string& y_label,
              const std::vector<std::string>& groups, const std::vector<std::string>& series,
              const std::vector<std::vector<double>>& values /* [series][group], NaN = missing */) {
  const int W = 900, H = 480, left = 70, right = 170, top = 50, bottom = 60;
  cairo_surface_t* surf = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, W, H);
  cairo_t* cr = cairo_create(surf);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  double vmax = 1e-9;
  for (const auto& s : values)
    for (double v : s)
      if (std::isfinite(v)) vmax = std::max(vmax, v);
  vmax *= 1.1;
  const double pw = W - left - right, ph = H - top - bottom;
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_font_size(cr, 16);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_move_to(cr, left, 30);
  cairo_show_text(cr, title.c_str());
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 12);
  // Axes and grid.
  for (int i = 0; i <= 5; ++i) {
    const double y = top + ph - ph * i / 5.0;
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, left, y);
    cairo_line_to(cr, left + pw, y);
    cairo_stroke(cr);
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", vmax * i / 5.0);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_text_extents_t e;
    cairo_text_extents(cr, b, &e);
    cairo_move_to(cr, left - 6 - e.x_advance, y + 4);  // right-aligned, clear of the axis label
    cairo_show_text(cr, b);
  }
  cairo_save(cr);
  cairo_move_to(cr, 18, top + ph / 2 + 60);
  cairo_rotate(cr, -M_PI / 2);
  cairo_show_text(cr, y_label.c_str());
  cairo_restore(cr);
  static const double palette[][3] = {{0.20, 0.40, 0.75}, {0.85, 0.45, 0.10}, {0.30, 0.65, 0.30}, {0.60, 0.35, 0.70},
                                      {0.55, 0.55, 0.55}, {0.80, 0.25, 0.30}, {0.20, 0.65, 0.70}, {0.75, 0.70, 0.20},
                                      {0.45, 0.30, 0.20}, {0.10, 0.10, 0.10}, {0.95, 0.60, 0.75}, {0.55, 0.75, 0.95},
                                      {0.98, 0.80, 0.45}, {0.65, 0.85, 0.55}};
  // One colour per series up to the most a table has (13 with every method locked).
  const size_t colours = sizeof palette / sizeof palette[0];
  const double gw = pw / std::max<size_t>(groups.size(), 1), bw = gw * 0.8 / std::max<size_t>(series.size(), 1);
  for (size_t g = 0; g < groups.size(); ++g) {
    for (size_t s = 0; s < series.size(); ++s) {
      const double v = values[s][g];
      if (!std::isfinite(v)) continue;
      const double x = left + g * gw + gw * 0.1 + s * bw, h = ph * v / vmax;
      const double* c = palette[s % colours];
      cairo_set_source_rgb(cr, c[0], c[1], c[2]);
      cairo_rectangle(cr, x, top + ph - h, bw * 0.9, h);
      cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_text_extents_t e;
    cairo_text_extents(cr, groups[g].c_str(), &e);
    cairo_move_to(cr, left + g * gw + gw / 2 - e.width / 2, top + ph + 20);
    cairo_show_text(cr, groups[g].c_str());
  }
  for (size_t s = 0; s < series.size(); ++s) {
    const double* c = palette[s % colours];
    cairo_set_source_rgb(cr, c[0], c[1], c[2]);
    cairo_rectangle(cr, W - right + 15, top + 20 * s, 14, 14);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_move_to(cr, W - right + 35, top + 20 * s + 12);
    cairo_show_text(cr, series[s].c_str());
  }
  cairo_destroy(cr);
  const std::string tmp = path + ".tmp.png";
  const cairo_status_t st = cairo_surface_write_to_png(surf, tmp.c_str());
  cairo_surface_destroy(surf);
  if (st != CAIRO_STATUS_SUCCESS) throw motion::Error(path + ": cannot write the plot (" + cairo_status_to_string(st) + ")");
  std::filesystem::rename(tmp, path);
}

// Sliding by heading bin for the methods of a table's setting prefix.
void SlidingPlot(const json& table, const std::string& prefix, const std::string& path, const std::string& title) {
  std::vector<std::string> series;
  std::vector<std::vector<double>> values;
  const auto& bins = ml::HeadingBinNames();
  for (const std::string& m : EvalMethodOrder()) {
    std::vector<double> v;
    bool any = false;
    for (const std::string& b : bins) {
      const std::string key = prefix + "_" + b;
      if (table.contains(key) && table[key].contains(m) && table[key][m].contains("sliding_cm_s")) {
        v.push_back(table[key][m]["sliding_cm_s"].get<double>());
        any = true;
      } else {
        v.push_back(NAN);
      }
    }
    if (any) {
      series.push_back(m);
      values.push_back(v);
    }
  }
  BarChart(path, title, "foot sliding in contact (cm/s)", {"0-45 deg", "45-90 deg", "90-180 deg"}, series, values);
}

void RunEval(EvalArgs& a) {
  ml::SetThreads(a.threads);
  std::error_code ec;
  std::filesystem::create_directories(a.out, ec);
  if (ec) throw motion::Error(a.out + ": cannot create the output folder (" + ec.message() + ")");
  if (!a.methods.empty()) {
    std::stringstream ss(a.methods);
    for (std::string m; std::getline(ss, m, ',');) {
      if (std::find(EvalMethods().begin(), EvalMethods().end(), m) == EvalMethods().end())
        throw motion::Error("eval: unknown method '" + m + "' (valid: ainb, ainb_sampler, ainb_mhsa, ainb_no_ofe, rmi, wat, "
                            "interp, inertialization, hard_cut, hold, real)");
      a.o.methods.push_back(m);
    }
  }
  a.o.prediction_table = !a.no_prediction;
  if (!a.seeds.empty()) {
    a.o.seeds.clear();
    std::stringstream ss(a.seeds);
    for (std::string k; std::getline(ss, k, ',');) {
      char* end = nullptr;
      const unsigned long long v = std::strtoull(k.c_str(), &end, 10);
      if (k.empty() || *end != '\0' || k[0] == '-') throw motion::Error("eval: --seeds takes comma-separated non-negative integers (got '" + a.seeds + "')");
      if (std::find(a.o.seeds.begin(), a.o.seeds.end(), v) != a.o.seeds.end()) throw motion::Error("eval: --seeds lists " + k + " twice");
      a.o.seeds.push_back(v);
    }
  }
  std::string last_stage;
  // A redrawn bar on a terminal; into a log (CI, a pipe) one line per 10%.
  const bool terminal = isatty(fileno(stderr)) != 0;
  int last_decile = -1;
  a.o.progress = [&](const std::string& stage, int k, int n) {
    const int width = 30, filled = n > 0 ? width * (k + 1) / n : width;
    if (!terminal) {
      const int decile = n > 0 ? 10 * (k + 1) / n : 10;
      if (stage == last_stage && decile == last_decile) return;
      last_stage = stage;
      last_decile = decile;
      std::fprintf(stderr, "%s %d/%d\n", stage.c_str(), k + 1, n);
      return;
    }
    if (stage != last_stage && !last_stage.empty()) std::fprintf(stderr, "\n");
    last_stage = stage;
    std::fprintf(stderr, "\r%-22s [%s%s] %d/%d", stage.c_str(), std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), k + 1, n);
  };
  const auto t0 = std::chrono::steady_clock::now();
  const json r = ml::RunEvaluation(a.o);
  if (terminal) std::fprintf(stderr, "\n");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json metrics = r;
  metrics.erase("per_action_af");
  metrics["per_action_af"] = r.value("per_action_af", json::object());
  motion::WriteFileAtomic(a.out + "/metrics.json", motion::JsonText(metrics) + "\n");
  if (r.contains("inbetweening"))
    SlidingPlot(r["inbetweening"], "T40", a.out + "/sliding_vs_heading_T40.png", "In-betweening T40: foot sliding by heading change");
  if (r.contains("prediction")) {
    SlidingPlot(r["prediction"], "T40", a.out + "/sliding_vs_heading_prediction.png",
                "Prediction: transition foot sliding by heading change");
    std::vector<std::string> acts;
    std::vector<double> af;
    for (const auto& [k, v] : r["per_action_af"].items()) {
      acts.push_back(k.size() > 7 ? k.substr(0, 7) : k);
      af.push_back(100.0 * v.get<double>());
    }
    BarChart(a.out + "/per_action_af.png", "Action faithfulness of MDM targets (action recogniser)", "AF (%)", acts, {"two-stage"}, {af});
  }
  ReportInfo info;
  info.command_line = a.command_line;
  info.seconds = seconds;
  info.threads = ml::Threads();
  info.image_prefix = a.image_prefix;
  motion::WriteFileAtomic(a.out + "/report.md", EvalReport(r, info));
  std::printf("wrote %s/report.md, metrics.json and plots (%.0f s)\n", a.out.c_str(), seconds);
}

}  // namespace

void AddEvalCommand(CLI::App& app, int argc, char** argv) {
  auto a = std::make_shared<EvalArgs>();
  a->command_line = "ainb";
  for (int i = 1; i < argc; ++i) a->command_line += " " + std::string(argv[i]);
  CLI::App* cmd = app.add_subcommand("eval", "Evaluate every method on a split: report.md, metrics.json and plots");
  cmd->add_option("--data", a->o.data_dir, "Data folder laid out like ../shared/data/bandai-namco (default: that)");
  cmd->add_option("--split", a->o.split, "train, val, test or all (docs/data.md); choices are made on val")
      ->check(CLI::IsMember({"train", "val", "test", "all"}));
  cmd->add_option("--samples", a->o.samples, "Samples per condition (stochastic methods)")->check(CLI::Range(1, 64));
  auto* seed = cmd->add_option_function<uint64_t>("--seed", [a](uint64_t k) { a->o.seeds = {k}; }, "Random seed (one; default 1)");
  cmd->add_option("--seeds", a->seeds, "Comma-separated seeds, e.g. 1,2,3: every condition once per seed, intervals over seeds too")
      ->excludes(seed);
  cmd->add_option("--image-prefix", a->image_prefix, "Prefix of the plots' links in report.md (e.g. results/ when it is moved up)");
  cmd->add_option("--out", a->out, "Output folder")->required();
  cmd->add_option("--methods", a->methods, "Comma-separated subset (default: all available)");
  cmd->add_option("--max-conditions", a->o.max_conditions, "At most N conditions per setting (0 = all)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--stride", a->o.stride, "Frames between in-betweening conditions")->check(CLI::PositiveNumber);
  cmd->add_option("--steps", a->o.diffusion_steps, "MDM sampling steps in the prediction table")->check(CLI::Range(1, 1000));
  cmd->add_option("--eta", a->o.ddim_eta, ml::kDdimEtaHelp)->check(FiniteIn(ml::kMinDdimEta, ml::kMaxDdimEta));
  cmd->add_option("--guidance", a->o.guidance, "MDM classifier-free guidance scale (default: the model's)")
      ->check(FiniteIn(0.0, 20.0));
  cmd->add_option("--models", a->o.model_dir, "Model folder (default assets/models)");
  cmd->add_option("--threads", a->threads, "CPU threads (0 = all cores)")->check(CLI::Range(0, ml::kMaxThreads));
  cmd->add_option("--end-shift", a->o.end_shift,
                  "In-betweening: take the end context K frames after the real one (before: K < 0), a mis-timed end as a "
                  "placed target makes; ADE, L2P, L2Q, NPSS and the real row then compare with motion that does not reach it")
      ->check(CLI::Range(-ml::kMaxEndShift, ml::kMaxEndShift));
  cmd->add_flag("--no-prediction", a->no_prediction, "Skip the prediction table (MDM)");
  cmd->add_flag("--foot-lock", a->o.foot_lock, "Also every method through the foot lock, as rows <method>_lock");
  cmd->add_option("--foot-lock-speed", a->o.foot_lock_speed, "The foot lock's contact speed limit, m/s (default: its own)")
      ->check(FiniteIn(0.1, 10.0));
  cmd->add_option("--foot-lock-release", a->o.foot_lock_release,
                  "The foot lock lets a planted foot go when its hold is farther from the hip than this fraction of the leg (default: its own)")
      ->check(FiniteIn(0.5, 1.0));
  cmd->add_option("--foot-lock-lookahead", a->o.foot_lock_lookahead,
                  "The foot lock also lets a planted foot go when it will be that far within this many frames (default: its own)")
      ->check(CLI::Range(0, 30));
  cmd->add_option("--foot-lock-landing", a->o.foot_lock_landing,
                  "The foot lock starts a hold after up to this many landing frames of its contact run, where the foot still slows "
                  "down from 1 m/s or faster (0 = none; default: its own)")
      ->check(CLI::Range(0, 30));
  cmd->add_option("--foot-lock-step-height", a->o.foot_lock_step_height,
                  "How high the foot lock lifts a stepping foot at the middle of its step, m (default: its own)")
      ->check(FiniteIn(0.0, 0.3));
  cmd->add_option("--foot-lock-clearance", a->o.foot_lock_clearance,
                  "The foot lock lifts a free toe skimming the floor up to this height, m (0 = never; default: its own)")
      ->check(FiniteIn(0.0, 0.3));
  cmd->add_option("--foot-lock-end-slide", a->o.foot_lock_end_slide,
                  "In-betweening: the foot lock slides a held foot at most this far (m) to meet the end context, and steps there "
                  "when it is farther (default: its own)")
      ->check(FiniteIn(0.0, 10.0));
  cmd->add_flag("--foot-lock-fade", a->o.foot_lock_fade,
                "The foot lock lets a foot go by fading its last correction on top of the generated motion, not by easing "
                "it from the hold (to compare with)");
  cmd->add_flag("--foot-lock-no-heel-holds", a->o.foot_lock_no_heel_holds,
                "The foot lock holds a foot only from its toe's landing on, not an ankle down while its toe is up (to compare with)");
  cmd->add_flag("--foot-lock-heel-pivot", a->o.foot_lock_heel_pivot,
                "The foot lock holds a heel by the floor point below its ankle, the ankle rolling about it as the foot comes "
                "down, not by the ankle joint itself (to compare with)");
  cmd->add_flag("--foot-lock-hold", a->o.foot_lock_hold,
                "The foot lock without steps or swing lift: every hold lasts its whole contact run (to compare with)");
  cmd->add_option_function<std::string>(
         "--lock-contacts", [a](const std::string& v) { a->o.lock_contacts = ml::ParseLockContactSource(v); },
         std::string("The foot lock's contacts: rule (the height/speed rule), model (the models' contact heads where they "
                     "made the frames, the rule elsewhere) or either (a contact where either says so) (default ") +
             ml::LockContactSourceName(ml::kDefaultLockContacts) + ")")
      ->check(CLI::IsMember({"rule", "model", "either"}));
  cmd->callback([a] { RunEval(*a); });
}

}  // namespace ainb::cli
