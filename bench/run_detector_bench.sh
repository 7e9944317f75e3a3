#!/usr/bin/env bash
# Builds detector_bench (Release), runs it and prints the markdown tables of docs/benchmarks.md.
#
#   bench/run_detector_bench.sh [-B BUILD_DIR] [extra Google Benchmark flags...]
#
# BUILD_DIR defaults to ./build of the source tree. The raw results stay in
# BUILD_DIR/detector_bench.json. Needs cmake, ninja (for a new build dir) and python3 (stdlib).
set -euo pipefail

src="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$src/build"
if [[ "${1:-}" == "-B" ]]; then
  [[ $# -ge 2 ]] || { echo "run_detector_bench: -B needs a directory" >&2; exit 2; }
  build="$2"
  shift 2
fi
command -v python3 >/dev/null || { echo "run_detector_bench: python3 not found" >&2; exit 1; }

generator=()
[[ -f "$build/CMakeCache.txt" ]] || generator=(-G Ninja)
if grep -q '^PAPERTRACK_SANITIZE:BOOL=ON' "$build/CMakeCache.txt" 2>/dev/null; then
  echo "run_detector_bench: $build is a sanitizer build (no benchmarks); use -B with another dir" >&2
  exit 1
fi
cmake -S "$src" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target detector_bench >&2

json="$build/detector_bench.json"
"$build/bench/detector_bench" --benchmark_out="$json" --benchmark_out_format=json "$@" >&2

python3 - "$json" "$*" <<'PY'
import json, sys

path, extra = sys.argv[1], sys.argv[2]
data = json.load(open(path))
medians = {b["run_name"]: b for b in data["benchmarks"]
           if b.get("run_type") == "aggregate" and b.get("aggregate_name") == "median"}

def ms(b, key="real_time"):
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b["time_unit"]]
    return b[key] * scale

def name_of(prefix):
    for k in medians:
        if k.split("/")[0] == prefix:
            return k
    return None

ours = medians.get(name_of("BM_Papertrack"))
rows = [
    ("BM_Papertrack", "papertrack MarkerDetector, 1 thread"),
    ("BM_ArucoDetect", "OpenCV 4.6 ArUco, DICT_4X4_50, defaults, 1 thread"),
    ("BM_ArucoDetectOpenCvThreads", "OpenCV 4.6 ArUco, same, OpenCV's default threads"),
    ("BM_AprilTag3Detect", "AprilTag 3, tag36h11, defaults, 1 thread"),
]
ctx = data.get("context", {})
cpu = "unknown CPU"
try:
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
except OSError:
    pass
load = ", ".join(f"{x:.2f}" for x in ctx.get("load_avg", []))
print(f"Run {ctx.get('date', '?')} on {cpu}, {ctx.get('num_cpus', '?')} CPUs, "
      f"load average {load or '?'}.")
print()
print("Command: `bench/run_detector_bench.sh" + (" " + extra if extra else "") + "`")
print()
print("| Detector | Median per frame (wall) | CPU | papertrack faster by | Markers found "
      "| Correct ids | Point error (RMS) | Allocations per frame |")
print("|---|---:|---:|---:|---:|---:|---:|---:|")
for prefix, label in rows:
    b = medians.get(name_of(prefix))
    if b is None:
        continue
    t = ms(b)
    ratio = "n/a"
    if ours and ms(ours) > 0:
        ratio = f"{t / ms(ours):.1f}x (CPU {ms(b, 'cpu_time') / ms(ours, 'cpu_time'):.1f}x)"
    if "dot_rms_px" in b:
        err = f"{b['dot_rms_px']:.3f} px (dots)"
    elif "corner_rms_px" in b:
        err = f"{b['corner_rms_px']:.3f} px (corners)"
    else:
        err = "n/a"
    allocs = f"{b['allocs_per_frame']:.0f}" if "allocs_per_frame" in b else "not counted (C malloc)"
    print(f"| {label} | {t:.3f} ms | {ms(b, 'cpu_time'):.3f} ms | {ratio} "
          f"| {b.get('markers', 0):.0f} of 30 "
          f"| {b.get('correct_ids', 0):.0f} | {err} | {allocs} |")

if ours:
    print()
    print("papertrack stages (median over repetitions of the per-frame mean):")
    print()
    print("| threshold | median | regions | identify | sum of stages | working memory |")
    print("|---:|---:|---:|---:|---:|---:|")
    print(f"| {ours['threshold_ms']:.3f} ms | {ours['median_ms']:.3f} ms | {ours['regions_ms']:.3f} ms "
          f"| {ours['identify_ms']:.3f} ms | {ours['stages_total_ms']:.3f} ms "
          f"| {ours['working_memory_x_frame']:.2f} x frame |")
    print()
    aruco = medians.get(name_of("BM_ArucoDetect"))
    april = medians.get(name_of("BM_AprilTag3Detect"))
    def verdict(ok):
        return "met" if ok else "**missed**"
    t = ms(ours)
    print("Targets:")
    print(f"- whole detection <= 1.0 ms median, one thread: {t:.3f} ms, {verdict(t <= 1.0)}")
    if aruco:
        r = ms(aruco) / t
        print(f"- >= 5x faster than ArUco (1 thread): {r:.1f}x, {verdict(r >= 5)}")
    if april:
        r = ms(april) / t
        print(f"- >= 5x faster than AprilTag 3: {r:.1f}x, {verdict(r >= 5)}")
    a = ours["allocs_per_frame"]
    print(f"- no allocation per frame after warm-up: {a:.2f}, {verdict(a == 0)}")
    w = ours["working_memory_x_frame"]
    print(f"- working memory <= 4x the frame: {w:.2f}x, {verdict(w <= 4)}")
    print(f"- all 30 markers found: {ours.get('markers', 0):.0f}, "
          f"{verdict(ours.get('markers', 0) == 30 and ours.get('correct_ids', 0) == 30)}")
PY
