#!/usr/bin/env bash
# Sets up, builds and runs every test: the README's test command, and what CI runs.
#   1. Release build with warnings as errors; all tests (unit, tool, integration).
#   2. AddressSanitizer + UndefinedBehaviorSanitizer build of the unit tests; they run again.
#   3. The fuzz harnesses (clang, libFuzzer), a short bounded run of each (scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${PAPERTRACK_JOBS:-2}

bash scripts/setup.sh

echo "== release build"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPAPERTRACK_WERROR=ON >/dev/null
cmake --build build -j"$jobs"
echo "== release tests"
ctest --test-dir build -j"$jobs" --output-on-failure --timeout 600

echo "== sanitizer build (ASan + UBSan)"
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPAPERTRACK_WERROR=ON \
  -DPAPERTRACK_SANITIZE=ON >/dev/null
cmake --build build-sanitize -j"$jobs" --target papertrack_unit_tests
echo "== sanitizer unit tests"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-sanitize -j"$jobs" -L unit --output-on-failure --timeout 900

echo "== fuzzing (libFuzzer + ASan + UBSan, each harness ${PAPERTRACK_FUZZ_SECONDS:-20} s over its corpus)"
bash scripts/fuzz.sh "${PAPERTRACK_FUZZ_SECONDS:-20}"
