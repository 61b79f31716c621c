// The studio's scripted mode: a text file of commands that drive the real UI
// (load, predict, scrub, export), one command per line, '#' comments. CI
// runs it under Xvfb. Parsing is separate from running so it is testable.
//
// Commands (arguments are whitespace-separated; paths may not hold spaces):
//   load PATH|builtin        now FRAME               history FRAMES
//   set KEY VALUE            (action, gait, samples, seed, steps, eta E, turn DEG|random,
//                             distance M|auto, sampler on|off, guidance S|auto,
//                             foot_lock on|off; with a prediction shown, turn and
//                             distance move its last stage's targets, as the
//                             panel's controls do)
//   predict                  wait                    cancel
//   retransition [GAIT]      chain ACTION GAIT
//   place X Z                (the target's start moved to this ground point, metres,
//                             as Ctrl+drag does: with a prediction, only the
//                             transitions are regenerated; repeated = a live drag)
//   select SAMPLE            show_all on|off         compare none|interp|inertialization
//   seek FRAME               play                    pause
//   frames N                 (let N UI frames pass)
//   export_glb PATH [whole|segments]                 export_bvh PATH
//   screenshot PATH          filmstrip PATH
//   save PATH                open PATH               (a session file)
//   expect_samples N         expect_state idle|done|failed
//   quit
#pragma once

#include <string>
#include <vector>

namespace ainb::studio {

struct ScriptCommand {
  std::string verb;
  std::vector<std::string> args;
  int line = 0;  // 1-based, for messages
};

// Throws motion::Error("<source>:<line>: <problem>") on an unknown verb or a
// wrong argument count.
std::vector<ScriptCommand> ParseScript(const std::string& text, const std::string& source);
std::vector<ScriptCommand> ReadScriptFile(const std::string& path);

}  // namespace ainb::studio
