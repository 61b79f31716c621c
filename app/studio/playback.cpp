#include "app/studio/playback.h"

#include <algorithm>
#include <cmath>

namespace ainb::studio {

Playback::Playback(int frame_count, float fps) : frame_count_(std::max(frame_count, 1)), fps_(fps > 0 ? fps : 30.0f) {}

void Playback::Play() {
  if (state_ == PlaybackState::kStopped) position_frames_ = 0.0;
  state_ = PlaybackState::kPlaying;
}

void Playback::Pause() {
  if (state_ == PlaybackState::kPlaying) state_ = PlaybackState::kPaused;
}

void Playback::Stop() {
  state_ = PlaybackState::kStopped;
  position_frames_ = 0.0;
}

void Playback::TogglePlayPause() {
  if (state_ == PlaybackState::kPlaying) Pause();
  else Play();
}

void Playback::Seek(int frame) { position_frames_ = std::clamp(frame, 0, frame_count_ - 1); }

void Playback::Step(int frames) {
  Pause();
  if (state_ == PlaybackState::kStopped) state_ = PlaybackState::kPaused;
  Seek(Frame() + frames);
}

void Playback::SetSpeed(float speed) { speed_ = std::clamp(speed, 0.1f, 4.0f); }

void Playback::Advance(double dt_s) {
  if (state_ != PlaybackState::kPlaying || dt_s <= 0.0) return;
  position_frames_ += dt_s * fps_ * speed_;
  if (position_frames_ > frame_count_ - 1) {
    if (loop_ && frame_count_ > 1) {
      position_frames_ = std::fmod(position_frames_, static_cast<double>(frame_count_));
    } else {
      position_frames_ = frame_count_ - 1;
      state_ = PlaybackState::kPaused;
    }
  }
}

void Playback::Reset(int frame_count, float fps) {
  frame_count_ = std::max(frame_count, 1);
  fps_ = fps > 0 ? fps : 30.0f;
  Seek(Frame());
}

}  // namespace ainb::studio
