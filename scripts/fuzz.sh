#!/usr/bin/env bash
# Coverage-guided fuzzing of every input parser (docs/safety.md, "Fuzzing"): installs clang and
# libFuzzer if missing, builds the targets of tests/fuzz into build-fuzz (ASan + UBSan, no test
# suite), and runs each for SECONDS (default 20) on a copy of its seed corpus in a temporary
# folder (nothing is written into the repository). Exits non-zero when any target reports a
# crash, a leak, a timeout (hang), an out-of-memory or a sanitizer report, naming the target and
# the reproducer; rerun one with `build-fuzz/tests/fuzz/fuzz_<target> <reproducer>`.
#   scripts/fuzz.sh [SECONDS]            every target
#   FUZZ_TARGETS="records trace" scripts/fuzz.sh 60
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
seconds=${1:-20}
if ! [[ "$seconds" =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: scripts/fuzz.sh [SECONDS per target, default 20]" >&2
  exit 2
fi
targets=(${FUZZ_TARGETS:-dataset controller scenario sweep_config trace records dpomdp gnuplot})

bash scripts/install-deps.sh --fuzz

build_dir=build-fuzz
extra=(-DMACDEC_FUZZ=ON -DMACDEC_BUILD_TESTS=OFF -DMACDEC_BUILD_BENCHMARKS=OFF -DMACDEC_WITH_MPI=OFF
       -DMACDEC_SANITIZE=OFF
       # -O1 with assertions (no NDEBUG): Eigen's and the standard library's checks stay on.
       -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g")
if command -v ccache >/dev/null 2>&1; then extra+=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
jobs=$(nproc 2>/dev/null || echo 2)
CC=clang CXX=clang++ cmake -S . -B "$build_dir" "${extra[@]}" >/dev/null
cmake --build "$build_dir" -j "$jobs" --target macdec_fuzzers

work=$(mktemp -d "${TMPDIR:-/tmp}/macdec-fuzz.XXXXXX")
symbolizer=$(command -v llvm-symbolizer-14 || command -v llvm-symbolizer || true)
if [ -n "$symbolizer" ]; then export ASAN_SYMBOLIZER_PATH="$symbolizer"; fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}"

# The seed corpus of a target, copied into $1 from files of the repository (small ones are cut
# from bigger files here).
seed() {
  local target=$1 dir=$2 f
  mkdir -p "$dir"
  case "$target" in
    dataset)
      # The header and the first two episodes of the v1 files, with the count they announce.
      for f in tests/data/*.jsonl; do
        head -n 3 "$f" | sed -E '1s/"episodes":[0-9]+/"episodes":2/' > "$dir/$(basename "$f" .jsonl)-2.jsonl"
      done ;;
    scenario) cp configs/scenarios/*.json "$dir/" ;;
    sweep_config) cp configs/*.json "$dir/" ;;
    records)
      # Lines of results/quick (the grid fuzz_records checks against), and one with a partial last line.
      head -n 1 results/quick/records.jsonl > "$dir/one.jsonl"
      sed -n '2,4p' results/quick/records.jsonl > "$dir/three.jsonl"
      { head -n 1 results/quick/records.jsonl; sed -n '5p' results/quick/records.jsonl | head -c 200; } > "$dir/partial.jsonl"
      [ -d results/select-axes ] && head -n 1 results/select-axes/records.jsonl > "$dir/other-grid.jsonl" ;;
    dpomdp) for f in configs/problems/*.dpomdp tests/dpomdp/data/*.dpomdp; do cp "$f" "$dir/"; done ;;
  esac
  # Seeds that no other file of the repository provides (a controller, a trace, a v2 dataset).
  if [ -d "tests/fuzz/seeds/$target" ]; then cp tests/fuzz/seeds/"$target"/* "$dir/"; fi
}

failed=()
printf '%-13s %10s %8s %7s  %s\n' target executions corpus seconds result
for t in "${targets[@]}"; do
  bin="$build_dir/tests/fuzz/fuzz_$t"
  [ -x "$bin" ] || { echo "fuzz.sh: no target $bin" >&2; exit 2; }
  corpus="$work/$t/corpus" artifacts="$work/$t/artifacts" log="$work/$t/log.txt"
  seed "$t" "$corpus"
  # The targets' private input files go there too (kept with the reproducer when a target aborts).
  mkdir -p "$artifacts" "$work/$t/tmp"
  args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
        -artifact_prefix="$artifacts/")
  if [ -f "tests/fuzz/dict/$t.dict" ]; then args+=(-dict="$root/tests/fuzz/dict/$t.dict"); fi
  start=$(date +%s)
  rc=0
  TMPDIR="$work/$t/tmp" "$bin" "${args[@]}" "$corpus" >"$log" 2>&1 || rc=$?
  took=$(( $(date +%s) - start ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  size=$(find "$corpus" -type f | wc -l)
  reproducers=$(find "$artifacts" -type f | sort)
  if [ "$rc" -ne 0 ] || [ -n "$reproducers" ] ||
     grep -aqE 'ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error:|SUMMARY: (Address|Leak|UndefinedBehavior)Sanitizer' "$log"; then
    printf '%-13s %10s %8s %7s  %s\n' "$t" "${execs:-?}" "$size" "$took" "FAILED (exit $rc)"
    failed+=("$t")
    echo "---- fuzz_$t: $(grep -a -m1 -oE '(ERROR|SUMMARY): [^ ].*|deadly signal|timeout after [0-9]+ seconds|out-of-memory[^)]*\)?' "$log" || echo "exit $rc")"
    for r in $reproducers; do echo "     reproducer: $r  (rerun: $bin $r)"; done
    echo "     log: $log"
    grep -a -m 20 -E '^ *#[0-9]+ |terminate called|what\(\)|runtime error' "$log" | sed 's/^/     /' || true
  else
    printf '%-13s %10s %8s %7s  %s\n' "$t" "${execs:-?}" "$size" "$took" ok
  fi
done

if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz.sh: ${#failed[@]} target(s) failed: ${failed[*]}; corpora, logs and reproducers are in $work" >&2
  exit 1
fi
rm -rf "$work"
echo "fuzz.sh: ${#targets[@]} targets, $seconds s each: no crash, leak, hang, out-of-memory or sanitizer report"
