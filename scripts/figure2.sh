#!/usr/bin/env bash
# All of the paper's Figure 2 at its scale: fig2b, then fig2c and fig2d taking fig2b's shared
# cells (--reuse-from), on the given threads, into OUT/fig2b, OUT/fig2c, OUT/fig2d. Prints the
# wall time of each panel and of the whole; compare the records with results/fig2*.
#   bash scripts/figure2.sh [OUT (default build/results)] [THREADS (default 2)]
# Builds macdec first (after installing what is missing). Resumes an interrupted run.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/results}
threads=${2:-2}
bash scripts/install-deps.sh
launcher=()
if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DMACDEC_WITH_MPI=ON "${launcher[@]}" >/dev/null
cmake --build build -j "$(nproc 2>/dev/null || echo 2)" --target macdec
macdec=./build/experiments/macdec
panel() {  # name, extra arguments
  local name=$1
  shift
  local start=$SECONDS
  "$macdec" sweep "configs/$name.json" --output-dir "$out/$name" --threads "$threads" "$@"
  echo "figure2: $name took $((SECONDS - start)) s"
}
start=$SECONDS
panel fig2b
panel fig2c --reuse-from "$out/fig2b"
panel fig2d --reuse-from "$out/fig2b"
echo "figure2: all of Figure 2 took $((SECONDS - start)) s of wall time on $threads threads"
