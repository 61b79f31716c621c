// The studio's playback state machine: stopped / playing / paused, seek,
// loop and speed over a clip of N frames at some fps. Plain class, no UI.
#pragma once

namespace ainb::studio {

enum class PlaybackState { kStopped, kPlaying, kPaused };

class Playback {
 public:
  // frame_count >= 1, fps > 0.
  Playback(int frame_count, float fps);

  PlaybackState State() const { return state_; }
  // The frame to show (0 .. frame_count - 1).
  int Frame() const { return static_cast<int>(position_frames_); }
  int FrameCount() const { return frame_count_; }

  // Transitions: Play from stopped starts at frame 0; from paused resumes.
  void Play();
  void Pause();  // only from playing
  void Stop();   // any state -> stopped at frame 0
  void TogglePlayPause();
  // Seek keeps the state; clamps to the clip.
  void Seek(int frame);
  void Step(int frames);  // pauses a playing clip, then moves
  void SetLoop(bool loop) { loop_ = loop; }
  bool Loop() const { return loop_; }
  void SetSpeed(float speed);  // 0.1 .. 4
  float Speed() const { return speed_; }
  // Advances by dt_s of wall time while playing; at the end either wraps
  // (loop) or stops on the last frame in the paused state.
  void Advance(double dt_s);
  // A new clip length (keeps the state, clamps the frame).
  void Reset(int frame_count, float fps);

 private:
  PlaybackState state_ = PlaybackState::kStopped;
  int frame_count_;
  float fps_;
  double position_frames_ = 0.0;
  bool loop_ = true;
  float speed_ = 1.0f;
};

}  // namespace ainb::studio
