#include "ml/distill_windows.h"

#include <utility>

#include "ml/eval_cell.h"
#include "ml/windows.h"
#include "motion/error.h"
#include "motion/foot_lock.h"
#include "motion/transitions.h"

namespace ainb::ml {

motion::Dataset LockDistilledWindows(const motion::Dataset& d, const std::vector<motion::ClipWindow>& windows,
                                     const TransitionModel& model, int t_s, int t_b, int t_e, int count,
                                     float max_turn_deg, std::mt19937_64& rng, std::vector<motion::ClipWindow>& out,
                                     LockDistillStats* stats) {
  if (model.TransitionFrames() != t_b || model.ContextFrames() != t_s || t_s != t_e)
    throw motion::Error("lock distillation: the model's transition or context frames differ from the training windows'");
  motion::Dataset copies;
  copies.root = d.root;
  out.clear();
  LockDistillStats sum;
  const ImposedTurnDraw draw(d, windows, t_s, t_b, t_e, max_turn_deg);
  if (draw.Empty() || count <= 0) {
    if (stats) *stats = sum;
    return copies;
  }
  int64_t unreachable = 0;
  for (int i = 0; i < count; ++i) {
    const ImposedTurnCondition k = draw.Next(rng);
    const uint64_t seed = rng();
    const GeneratedTransitions g = model.Generate(k.history, {k.target}, k.gait, seed, false, true);
    const motion::Clip end = k.target.Slice(0, t_e);
    const motion::Clip whole = motion::ConcatClips({&k.history, &g.transitions[0], &end}, "distilled window");
    motion::FootLockResult locked = motion::LockFeet(whole, t_s, {}, motion::FootLockParams{}, t_s + t_b);
    sum.raw_sliding_cm_s += MeasureJoinedFeet(whole, t_s, t_s + t_b).sliding_cm_s;
    sum.locked_sliding_cm_s += MeasureJoinedFeet(locked.clip, t_s, t_s + t_b).sliding_cm_s;
    unreachable += locked.unreachable_frames;
    const motion::DatasetClip& from = d.clips[k.window.clip_index];
    out.push_back({static_cast<int>(copies.clips.size()), 0, locked.clip.FrameCount()});
    copies.clips.push_back({from.path, from.dataset, from.content, from.style, from.gait, from.split, std::move(locked.clip)});
  }
  sum.windows = count;
  sum.raw_sliding_cm_s /= count;
  sum.locked_sliding_cm_s /= count;
  sum.unreachable_share = static_cast<double>(unreachable) / (static_cast<double>(count) * t_b);
  if (stats) *stats = sum;
  return copies;
}

}  // namespace ainb::ml
