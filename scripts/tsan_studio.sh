#!/usr/bin/env bash
# Runs the scripted studio smoke (load -> predict -> restart -> cancel ->
# retransition -> chain -> live target moves -> export) under ThreadSanitizer. The studio's own
# code (app/studio: the UI thread, the worker and their hand-over) and
# motion/ (which both threads call) are compiled with -fsanitize=thread and
# linked against an existing build's other libraries (ml/, renderer/,
# LibTorch: not instrumented; TSan sees their allocations and locks through
# its interceptors, not their memory accesses). Mixing in uninstrumented
# code that both threads run can make TSan report false races on
# function-local statics, which is why motion/ is instrumented too.
# Usage: scripts/tsan_studio.sh [BUILD_DIR]   (default build/, built first)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
B="${1:-$ROOT/build}"
OUT="$B/tsan"
mkdir -p "$OUT"
FLAGS=(-std=gnu++17 -O1 -g -fsanitize=thread -DIMGUI_IMPL_OPENGL_LOADER_CUSTOM -I"$ROOT" -isystem "$B/glad/include"
       -isystem /usr/include/imgui -isystem /usr/include/imgui/backends -isystem /usr/include/stb)
FLAGS+=(-DAINB_DEFAULT_SOURCE_DIR=\"$ROOT\")
export OUT
export FLAGS_STR="${FLAGS[*]}"
# Every studio source (shell, panels, document, jobs, script runner, session,
# playback) and motion/.
ls "$ROOT"/app/studio/*.cpp "$ROOT"/motion/*.cpp |
  xargs -P 2 -I{} bash -c 'c++ $FLAGS_STR -c "{}" -o "$OUT/$(basename {} .cpp).o"'
OBJS=$(ls "$ROOT"/app/studio/*.cpp "$ROOT"/motion/*.cpp | xargs -n1 basename | sed "s#\.cpp\$#.o#; s#^#$OUT/#")
LINK=$(sed -e 's#^.*-o ../bin/ainb-studio ##' "$B/app/CMakeFiles/ainb-studio.dir/link.txt")
(cd "$B/app" && eval c++ -fsanitize=thread $OBJS -o "$OUT/ainb-studio" "$LINK")
cat > "$OUT/script.txt" <<SCRIPT
load builtin
set samples 4
set steps 200
predict
frames 5
set steps 20
predict
frames 3
wait
expect_samples 4
set steps 1000
predict
frames 10
cancel
wait
retransition Jog
wait
chain bow Step
frames 2
wait
load builtin
set samples 4
predict
wait
place 1.0 2.0
place 1.5 2.5
frames 1
place 2.0 2.5
wait
seek 90
export_glb $OUT/tsan.glb
SCRIPT
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 report_signal_unsafe=0"
export OMP_NUM_THREADS=1
"$OUT/ainb-studio" --headless --script "$OUT/script.txt" --threads 1
echo "tsan: no data races reported"
