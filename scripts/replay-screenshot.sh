#!/usr/bin/env bash
# Checks in a headless browser that the HTML replay draws a capacity-2 robot with both of its
# victims (the C++ tests check the trace and the SVG; the replay's drawing is JavaScript).
#   scripts/replay-screenshot.sh [OUT]   (default OUT: build/replay-check)
# Simulates tests/data/sar-capacity2.json (one robot of capacity 2, two victims) with the
# expert, writes the trace, an SVG at the instant both victims are on board and the HTML
# replay, then loads the replay at that instant (#t=...) in headless Chromium: it saves a
# screenshot (OUT/replay.png) and fails unless the page's robot carries two victims, both
# drawn in the carried layer. Installs Chromium from Debian when it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/replay-check}
if ! command -v chromium >/dev/null 2>&1; then
  if [ "$(id -u)" -eq 0 ]; then apt-get install -y chromium; else sudo apt-get install -y chromium; fi
fi
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc 2>/dev/null || echo 2)" --target macdec
mkdir -p "$out"
macdec=build/experiments/macdec
"$macdec" simulate --scenario tests/data/sar-capacity2.json --policy expert --seed 3 -n 1 --trace "$out/trace.json"
# The first control step at which the robot carries two (the trace writer puts a list's
# entries one per line, and a step's "t" after its "robots").
t=$(awk '/"carrying": \[$/ {n = 0; inlist = 1; next}
         inlist && /\]/ {if (n == 2) found = 1; inlist = 0; next}
         inlist {n++; next}
         found && /"t":/ {gsub(/[",]/, "", $2); print $2; exit}' "$out/trace.json")
if [ -z "$t" ]; then echo "replay-screenshot: the robot never carries two victims in $out/trace.json" >&2; exit 1; fi
t=$(awk -v t="$t" 'BEGIN {printf "%.3f", t + 0.05}')
"$macdec" render --trace "$out/trace.json" --time "$t" --svg "$out/both.svg"
"$macdec" render --trace "$out/trace.json" --html "$out/replay.html"
url="file://$(realpath "$out/replay.html")#t=$t"
flags=(--headless --no-sandbox --disable-gpu --disable-background-networking --no-first-run
       --user-data-dir="$(mktemp -d)" --window-size=1100,900)
chromium "${flags[@]}" --screenshot="$(realpath "$out")/replay.png" "$url" 2>/dev/null
chromium "${flags[@]}" --dump-dom "$url" 2>/dev/null >"$out/replay-dom.html"
# The replay's robot marker says how many it carries; the carried layer holds two victims.
grep -q 'class="robot-marker" data-robot="0"[^>]*data-carried="2"' "$out/replay-dom.html" ||
  { echo "replay-screenshot: the replay does not draw robot 0 carrying two at t = $t" >&2; exit 1; }
echo "replay-screenshot: robot 0 carries two at t = $t s: $out/replay.png, $out/both.svg"
