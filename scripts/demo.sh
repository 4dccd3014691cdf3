#!/usr/bin/env bash
# Fresh machine to first result. The main job is the seed's touch experiment (Table 4.1) re-run in
# simulation, last, so that its table ends the output; before it, a quick check of the shipped data:
# the hypothesis log fused, and every generator on the four sensor logs (the last frame's strongest
# contact against the log's true contact point). Outputs go to build/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCONTACTFUSE_BUILD_BENCH=OFF -DCONTACTFUSE_BUILD_TESTS=OFF
cmake --build build -j2 --target contactfuse_cli

./build/contactfuse fuse data/sample_fuse.jsonl -o build/sample_frames.jsonl
echo "fuse: last frame (of $(wc -l < build/sample_frames.jsonl)) in build/sample_frames.jsonl:"
tail -n 1 build/sample_frames.jsonl
echo
for log in tactile_touch force_touch finger_touch camera_push; do
  ./build/contactfuse run "data/logs/$log.jsonl" --robot data/robot --config data/config/defaults.yml \
    -o "build/$log.frames.jsonl"
  python3 - "build/$log.frames.jsonl" "data/logs/$log.truth.json" "$log" <<'PY'
import json, math, sys
frames = [json.loads(line) for line in open(sys.argv[1])]
truth = json.load(open(sys.argv[2]))["contacts"]
best = frames[-1]["contacts"][0]  # contacts are sorted by mass
error = min(math.dist(best["position"], t) for t in truth)
print(f"run {sys.argv[3]}: {len(frames)} frames; strongest contact at t = {frames[-1]['t']} s from "
      f"{'+'.join(best['sources'])}, {1000 * error:.1f} mm from the true contact")
PY
done

# The seed's touch experiment (Table 4.1) re-run in simulation: 3 objects × 15 touches (docs/experiment.md).
echo
./build/contactfuse experiment --out build/experiment
echo "table, figure (Fig. 4.15 style) and one touch's hypothesis space (PLY, OctoMap) in build/experiment/"
