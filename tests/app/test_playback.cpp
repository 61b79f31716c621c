// The playback state machine, transition by transition.
#include <gtest/gtest.h>

#include "app/studio/playback.h"

using ainb::studio::Playback;
using ainb::studio::PlaybackState;

TEST(Playback, StartsStoppedAndPlaysFromZero) {
  Playback p(100, 30.0f);
  EXPECT_EQ(p.State(), PlaybackState::kStopped);
  p.Seek(40);
  p.Play();  // stopped -> playing restarts at 0
  EXPECT_EQ(p.State(), PlaybackState::kPlaying);
  EXPECT_EQ(p.Frame(), 0);
  p.Advance(0.5);
  EXPECT_EQ(p.Frame(), 15);
}

TEST(Playback, PauseResumeStop) {
  Playback p(100, 30.0f);
  p.Pause();  // stopped: pause does nothing
  EXPECT_EQ(p.State(), PlaybackState::kStopped);
  p.Play();
  p.Advance(1.0);
  p.Pause();
  EXPECT_EQ(p.State(), PlaybackState::kPaused);
  p.Advance(1.0);  // paused: time does not move the playhead
  EXPECT_EQ(p.Frame(), 30);
  p.Play();  // paused -> playing resumes where it was
  EXPECT_EQ(p.Frame(), 30);
  p.TogglePlayPause();
  EXPECT_EQ(p.State(), PlaybackState::kPaused);
  p.Stop();
  EXPECT_EQ(p.State(), PlaybackState::kStopped);
  EXPECT_EQ(p.Frame(), 0);
}

TEST(Playback, LoopWrapsAndNoLoopPausesAtTheEnd) {
  Playback p(31, 30.0f);
  p.Play();
  p.Advance(1.5);  // 45 frames into a 31-frame clip
  EXPECT_EQ(p.State(), PlaybackState::kPlaying);
  EXPECT_EQ(p.Frame(), 45 % 31);
  p.SetLoop(false);
  p.Advance(2.0);
  EXPECT_EQ(p.State(), PlaybackState::kPaused);
  EXPECT_EQ(p.Frame(), 30);
}

TEST(Playback, SeekStepSpeedAndReset) {
  Playback p(50, 30.0f);
  p.Seek(-5);
  EXPECT_EQ(p.Frame(), 0);
  p.Seek(500);
  EXPECT_EQ(p.Frame(), 49);
  p.Play();
  p.Step(-3);  // stepping pauses
  EXPECT_EQ(p.State(), PlaybackState::kPaused);
  EXPECT_EQ(p.Frame(), 3 - 3 + 0) << "play restarted at 0, step -3 clamps to 0";
  p.Step(10);
  EXPECT_EQ(p.Frame(), 10);
  p.SetSpeed(10.0f);
  EXPECT_FLOAT_EQ(p.Speed(), 4.0f);
  p.SetSpeed(2.0f);
  p.Play();
  p.Advance(0.5);
  EXPECT_EQ(p.Frame(), 40);
  p.Reset(20, 30.0f);
  EXPECT_EQ(p.Frame(), 19);
  EXPECT_EQ(p.State(), PlaybackState::kPlaying);
}
