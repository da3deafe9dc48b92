#!/usr/bin/env bash
# Installs what is missing, builds (Release) and runs the main job on the built-in default
# config. Extra arguments are passed to the main job.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$jobs" --target macdec
./build/experiments/macdec demo "$@"
