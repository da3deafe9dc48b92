#!/bin/bash
# E-step before/after in one run (docs/benchmarks.md, "E-step"): interleaves rounds of
# `bench_learning 3` (synthetic data) and `bench_estep_data` (a collected SAR dataset) for an old
# build and this one, and prints each one's median and the median of the per-round ratios.
#   scripts/estep_before_after.sh OLD_TREE ROUNDS DATASET
# OLD_TREE: a worktree of the old commit with build/ holding its bench_learning (the old
# bench_estep_data is compiled here from this tree's source against its headers and libraries).
set -euo pipefail
OLD=$1; ROUNDS=$2; DATA=$3
NEW=$(cd "$(dirname "$0")/.." && pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
g++ -O3 -DNDEBUG -std=c++20 -I"$OLD" -isystem /usr/include/eigen3 "$NEW/tests/benchmarks/bench_estep_data.cpp" \
  -o "$TMP/old_estep_data" -L"$OLD/build/learning" -L"$OLD/build/engine" -lmacdec_learning -lmacdec_engine \
  -Wl,-rpath,"$OLD/build/learning:$OLD/build/engine"
ms() { sed -nE 's/.*thread CPU time: *([0-9.]+) ms.*/\1/p'; }
for r in $(seq 1 "$ROUNDS"); do
  echo "synthetic $r old $("$OLD/build/tests/benchmarks/bench_learning" 3 | ms)"
  echo "synthetic $r new $("$NEW/build/tests/benchmarks/bench_learning" 3 | ms)"
  echo "sar $r old $("$TMP/old_estep_data" "$DATA" 10 | ms)"
  echo "sar $r new $("$NEW/build/tests/benchmarks/bench_estep_data" "$DATA" 10 | ms)"
done > "$TMP/runs"
python3 - "$TMP/runs" <<'PY'
import sys, statistics as st, collections
t = collections.defaultdict(dict)
for line in open(sys.argv[1]):
    data, r, v, ms = line.split()
    t[(data, v)][r] = float(ms)
for data in ("synthetic", "sar"):
    old, new = t[(data, "old")], t[(data, "new")]
    ratios = [new[r] / old[r] for r in old]
    print(f"{data}: old median {st.median(old.values()):.3f} ms, new median {st.median(new.values()):.3f} ms, "
          f"new/old median of {len(ratios)} per-round ratios {st.median(ratios):.3f} "
          f"(range {min(ratios):.3f}-{max(ratios):.3f})")
PY
