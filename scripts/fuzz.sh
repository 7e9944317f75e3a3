#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz (clang, ASan + UBSan) and runs each for a bounded
# time over its committed corpus (docs/reliability.md). CI runs it with the default 20 s each;
# run it for as long as you like with:   PAPERTRACK_FUZZ_SEED=0 bash scripts/fuzz.sh 3600 [harness...]
# New inputs go to out/fuzz/<harness>/corpus (not the committed corpus: copy the ones worth
# keeping, and every input that broke a contract, into tests/fuzz/corpus/<harness>).
# Harnesses run PAPERTRACK_JOBS (2) at a time. A crash, a leak, a timeout or a broken contract
# fails the run (after the others finish) with the input saved under
# out/fuzz/<harness>/ and a non-zero exit.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
shift || true
jobs=${PAPERTRACK_JOBS:-2}
# A fixed seed by default, so that the test command's short run is the same sequence of inputs on
# every machine like this one (a slower one runs a prefix of it); PAPERTRACK_FUZZ_SEED=0 lets
# libFuzzer pick one, for runs that search (docs/reliability.md).
seed=${PAPERTRACK_FUZZ_SEED:-1}

CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPAPERTRACK_FUZZ=ON -DPAPERTRACK_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j"$jobs" --target papertrack_fuzzers

harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  # Every harness but those an open upstream crash stops at once (tests/fuzz/known_upstream).
  for dir in tests/fuzz/corpus/*/; do
    name=$(basename "$dir")
    if grep -qx "$name" tests/fuzz/known_upstream/skip.txt; then
      echo "fuzz: $name left out (tests/fuzz/known_upstream/README.md); name it to run it"
      continue
    fi
    harnesses+=("$name")
  done
fi
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

# One harness: one libFuzzer process. -timeout: an input slower than 10 s is a hang;
# -rss_limit_mb: 2 GB is a leak or a decoder bomb.
fuzz_one() {
  local name=$1 out=out/fuzz/$1
  mkdir -p "$out/corpus"
  build-fuzz/tests/fuzz/fuzz_"$name" -max_total_time="$seconds" -seed="$seed" -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$out/" \
    "$out/corpus" "tests/fuzz/corpus/$name" >"$out/log.txt" 2>&1
}

# $jobs harnesses at a time (each is one single-threaded process).
pids=()
for name in "${harnesses[@]}"; do
  fuzz_one "$name" &
  pids+=("$!")
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 0.2; done
done
failed=()
for k in "${!pids[@]}"; do
  wait "${pids[$k]}" || failed+=("${harnesses[$k]}")
done

printf '%-20s %10s %8s %8s %8s\n' harness executions exec/s cov features
for name in "${harnesses[@]}"; do
  log=out/fuzz/$name/log.txt
  [ -s "$log" ] || { printf '%-20s %10s\n' "$name" "(did not run)"; continue; }
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | cut -d' ' -f2 || true)
  ft=$(grep -oE 'ft: [0-9]+' "$log" | tail -1 | cut -d' ' -f2 || true)
  printf '%-20s %10s %8s %8s %8s\n' "$name" "${runs:--}" "${rate:--}" "${cov:--}" "${ft:--}"
done
for name in "${failed[@]}"; do
  echo "fuzz: $name broke (input and log in out/fuzz/$name/):"
  grep -E 'ERROR|contract broken|SUMMARY|Test unit written|what\(\)|No such' "out/fuzz/$name/log.txt" | head -5 || true
done
[ ${#failed[@]} -eq 0 ]
