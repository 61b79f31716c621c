#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang (ASan + UBSan) and runs each for
# SECONDS (default 300). Crashes land in build-fuzz/crash-*; copy any into
# tests/fuzz/regressions/ once fixed so the unit tests replay them.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-300}
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DAINB_FUZZ=ON -DAINB_WITH_TORCH=OFF -DAINB_WITH_GL=OFF -DAINB_BUILD_TESTS=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined" >/dev/null
cmake --build build-fuzz -j2 --target fuzz_bvh fuzz_npz fuzz_gltf fuzz_joint_map fuzz_session fuzz_safetensors fuzz_training_data
status=0
for h in bvh npz gltf joint_map session safetensors training_data; do
  mkdir -p build-fuzz/corpus-$h build-fuzz/artifacts-$h
  echo "fuzz: $h for ${SECONDS_EACH}s"
  (cd build-fuzz && ./tests/fuzz/fuzz_$h -max_total_time="$SECONDS_EACH" -max_len=65536 -rss_limit_mb=2048 \
     -artifact_prefix=artifacts-$h/ corpus-$h $(ls -d ../tests/fuzz/corpus/$h 2>/dev/null) ../tests/fuzz/regressions > fuzz-$h.log 2>&1) || status=1
  grep -E "DONE|SUMMARY|runtime error|Test unit written" "build-fuzz/fuzz-$h.log" | tail -3 || true
done
exit $status
