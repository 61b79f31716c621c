#!/usr/bin/env bash
# The MDM's DDIM step count, chosen on the validation split: for each step
# count, `ainb eval --split val` with the cheapest transition (only the
# target table is read), then the MDM targets' FID_tr, AF and skating with
# their 95% intervals, and the smallest count whose three figures fall inside
# the 50-step intervals. The default step count and noise are chosen from
# these sweeps; assets/models/mdm.safetensors.md records them and the choice
# (with the noise, 20 steps: only its AF lies outside, above).
#   bash scripts/ddim_sweep.sh [STEPS...]   (default: 10 20 30 50)
# Env: AINB (default build/bin/ainb), MODELS (default assets/models), OUT (default /tmp/ainb-ddim-sweep), SEEDS (1,2,3), CONDITIONS (300), THREADS (2),
# ETA (the DDIM noise, `--eta`; default: the tool's).
set -euo pipefail
cd "$(dirname "$0")/.."
steps=("$@")
[ ${#steps[@]} -gt 0 ] || steps=(10 20 30 50)
out=${OUT:-/tmp/ainb-ddim-sweep}
ainb=${AINB:-build/bin/ainb}
models=${MODELS:-assets/models}
mkdir -p "$out"
for s in "${steps[@]}"; do
  if [ ! -f "$out/steps_$s/metrics.json" ]; then
    "$ainb" eval --split val --methods inertialization --steps "$s" ${ETA:+--eta "$ETA"} --seeds "${SEEDS:-1,2,3}" \
      --max-conditions "${CONDITIONS:-300}" --stride 20 --threads "${THREADS:-2}" --models "$models" --out "$out/steps_$s" >/dev/null
  fi
done
python3 - "$out" "${steps[@]}" <<'PY'
import json, sys
out, steps = sys.argv[1], sys.argv[2:]
rows = {}
for s in steps:
    m = json.load(open(f"{out}/steps_{s}/metrics.json"))["prediction_targets"]["T40"]["mdm"]
    rows[int(s)] = {k: (m[k], m["ci95"][k]) for k in ("fid_tr", "af", "skating_ratio")}
print("| DDIM steps | FID_tr | AF | skating |")
print("|---:|---:|---:|---:|")
for s, r in sorted(rows.items()):
    f, a, k = r["fid_tr"], r["af"], r["skating_ratio"]
    print(f"| {s} | {f[0]:.1f} [{f[1][0]:.1f}, {f[1][1]:.1f}] | {100*a[0]:.1f}% [{100*a[1][0]:.1f}, {100*a[1][1]:.1f}] "
          f"| {100*k[0]:.1f}% [{100*k[1][0]:.1f}, {100*k[1][1]:.1f}] |")
if 50 in rows:
    ref = rows[50]
    inside = [s for s, r in sorted(rows.items())
              if all(ref[k][1][0] <= r[k][0] <= ref[k][1][1] for k in ("fid_tr", "af", "skating_ratio"))]
    print(f"\nsmallest step count inside the 50-step intervals: {inside[0] if inside else 'none'}")
PY
