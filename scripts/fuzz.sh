#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz (clang, ASan + UBSan) and runs each for a bounded
# time over its committed corpus (docs/reliability.md). CI runs it with the default 20 s each;
# run it for as long as you like with:   bash scripts/fuzz.sh 3600 [harness...]
# New inputs go to out/fuzz/<harness>/corpus (not the committed corpus: copy the ones worth
# keeping, and every input that broke a contract, into tests/fuzz/corpus/<harness>).
# A crash, a leak, a timeout or a broken contract stops the run with the input saved under
# out/fuzz/<harness>/ and a non-zero exit.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
shift || true
jobs=${PAPERTRACK_JOBS:-2}

CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPAPERTRACK_FUZZ=ON -DPAPERTRACK_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j"$jobs" --target papertrack_fuzzers

harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  for dir in tests/fuzz/corpus/*/; do harnesses+=("$(basename "$dir")"); done
fi
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
printf '%-20s %10s %8s %8s %8s\n' harness executions exec/s cov features
for name in "${harnesses[@]}"; do
  out=out/fuzz/$name
  mkdir -p "$out/corpus"
  log=$out/log.txt
  # One process; -timeout: an input slower than 10 s is a hang; -rss_limit_mb: 2 GB a leak or a
  # decoder bomb.
  if ! build-fuzz/tests/fuzz/fuzz_"$name" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$out/" \
      "$out/corpus" "tests/fuzz/corpus/$name" >"$log" 2>&1; then
    echo "fuzz: $name broke (input and log in $out/):"
    grep -E 'ERROR|contract broken|SUMMARY|Test unit written' "$log" | head -5
    exit 1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | cut -d' ' -f2)
  ft=$(grep -oE 'ft: [0-9]+' "$log" | tail -1 | cut -d' ' -f2)
  printf '%-20s %10s %8s %8s %8s\n' "$name" "$runs" "$rate" "$cov" "$ft"
done
