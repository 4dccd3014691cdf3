#!/usr/bin/env bash
# Fresh machine to first result: installs dependencies, builds, and fuses the shipped sample log.
# Frames go to build/sample_frames.jsonl and the last one is printed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCONTACTFUSE_BUILD_BENCH=OFF -DCONTACTFUSE_BUILD_TESTS=OFF
cmake --build build -j2 --target contactfuse_cli
./build/contactfuse fuse data/sample_fuse.jsonl -o build/sample_frames.jsonl
echo "last frame (of $(wc -l < build/sample_frames.jsonl)) in build/sample_frames.jsonl:"
tail -n 1 build/sample_frames.jsonl
