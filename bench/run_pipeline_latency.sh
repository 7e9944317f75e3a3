#!/usr/bin/env bash
# End-to-end latency of the running system: the demo's services on loopback DDS, five
# synthetic cameras at 15 and 30 Hz, each paper model; capture time -> Paper3D arrival at a
# subscriber (the demo's own reader), per frame, split at the frame's Paper2D arriving, and CPU
# per service. Twice: cameras that render every frame on this machine, and cameras that replay
# 30 preloaded frames (--preload 30: frames that cost the host nothing, as a real camera's).
# Prints a markdown table.
#
#   bench/run_pipeline_latency.sh [-B BUILD_DIR] [SECONDS]
#
# Each run lasts SECONDS (default 20) after start-up; runs use DDS domain 150. A synthetic
# frame's capture time is the end of its render (a camera's read-out), a preloaded frame's the
# moment it is delivered, so the latency is waiting for the detector + detection + transport +
# fusion + model + transport.
set -euo pipefail

src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$src/build"
if [[ "${1:-}" == "-B" ]]; then
  build="$2"
  shift 2
fi
seconds="${1:-20}"
cmake --build "$build" --target papertrack >&2
papertrack="$build/services/papertrack/papertrack"

echo "| cameras | frames | model | updates/s | frames/update | p50 ms | p90 ms | p99 ms | max ms | capture -> Paper2D p50 / p99 | Paper2D -> Paper3D p50 / p99 | CPU per service (% of a core) |"
echo "|---|---|---|---:|---:|---:|---:|---:|---:|---|---|---|"
for frames in rendered preloaded; do
  preload=0
  [[ "$frames" == preloaded ]] && preload=30
  for rate in 15 30; do
    for model in softmax physics isometric; do
      out=$(mktemp -d)
      "$papertrack" demo --quiet --duration "$seconds" --rate "$rate" --model "$model" \
        --preload "$preload" --domain 150 --out "$out" > "$out/summary.txt" 2>&1 || true
      python3 - "$out/summary.txt" "$rate" "$model" "$seconds" "$frames" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
rate, model, seconds, frames = sys.argv[2], sys.argv[3], float(sys.argv[4]), sys.argv[5]
m = re.search(r"model: (\d+) updates, first after ([\d.]+) s; end-to-end latency capture -> "
              r"Paper3D p50 ([\d.]+) ms, p90 ([\d.]+) ms, p99 ([\d.]+) ms, max ([\d.]+) ms "
              r"over \d+ frames \(([\d.]+) per update\)", text)
legs = re.search(r"capture -> Paper2D \(detection, transport\) p50 ([\d.]+) ms, p99 ([\d.]+) ms; "
                 r"Paper2D -> Paper3D \(fusion, model, transport\) p50 ([\d.]+) ms, p99 ([\d.]+) ms",
                 text)
cpu = re.search(r"CPU per service \(% of one core\): (.*)", text)
ran = re.search(r"ran ([\d.]+) s", text)
row = f"| 5 x {rate} Hz | {frames} | {model} |"
if not m:
    print(row + " no model output (see the demo's logs) | | | | | | | | |")
else:
    span = float(ran.group(1)) - float(m.group(2)) if ran else seconds
    hz = int(m.group(1)) / span if span > 0 else 0
    leg = (f"{legs.group(1)} / {legs.group(2)} | {legs.group(3)} / {legs.group(4)}" if legs
           else " | ")
    print(f"{row} {hz:.0f} | {m.group(7)} | {m.group(3)} | {m.group(4)} | {m.group(5)} | "
          f"{m.group(6)} | {leg} | {cpu.group(1) if cpu else ''} |")
PY
      rm -rf "$out"
    done
  done
done
