// ml/eval_tables.h (eval::LockParams): the foot lock's settings as `ainb eval`'s options give
// them (every default is the lock's own; each option changes its field).
#include <gtest/gtest.h>

#include "ml/eval_tables.h"

using namespace ainb::ml;
using ainb::ml::eval::LockParams;

TEST(EvalTables, LockParamsAreTheLocksOwnUnlessAnOptionSaysOtherwise) {
  const ainb::motion::FootLockParams lock;
  const ainb::motion::FootLockParams d = LockParams(EvalOptions{});
  EXPECT_EQ(d.contact_speed_m_s, lock.contact_speed_m_s);
  EXPECT_EQ(d.release_reach_fraction, lock.release_reach_fraction);
  EXPECT_EQ(d.release_lookahead_frames, lock.release_lookahead_frames);
  EXPECT_EQ(d.landing_frames, lock.landing_frames);
  EXPECT_EQ(d.swing_clearance_m, lock.swing_clearance_m);
  EXPECT_EQ(d.step_height_m, lock.step_height_m);
  EXPECT_EQ(d.end_slide_limit_m, lock.end_slide_limit_m);
  EXPECT_EQ(d.steps, lock.steps);
  EXPECT_EQ(d.fade_release, lock.fade_release);
  EXPECT_EQ(d.heel_holds, lock.heel_holds);
  EXPECT_EQ(d.heel_pivot, lock.heel_pivot);

  EvalOptions o;
  o.foot_lock_speed = 1.0;
  o.foot_lock_landing = 0;
  o.foot_lock_end_slide = 0.2;
  o.foot_lock_fade = true;
  o.foot_lock_no_heel_holds = true;
  o.foot_lock_heel_pivot = true;
  const ainb::motion::FootLockParams p = LockParams(o);
  EXPECT_EQ(p.contact_speed_m_s, 1.0f);
  EXPECT_EQ(p.landing_frames, 0);
  EXPECT_EQ(p.end_slide_limit_m, 0.2f);
  EXPECT_EQ(p.fade_release, !lock.fade_release);
  EXPECT_FALSE(p.heel_holds);
  EXPECT_TRUE(p.heel_pivot);

  EvalOptions hold;
  hold.foot_lock_hold = true;
  const ainb::motion::FootLockParams h = LockParams(hold);
  EXPECT_FALSE(h.steps);
  EXPECT_EQ(h.swing_clearance_m, 0.0f);
}
