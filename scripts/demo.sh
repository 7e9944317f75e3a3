#!/usr/bin/env bash
# Sets up, builds and runs the main job: the README's run command.
#   bash scripts/demo.sh [papertrack demo options, e.g. --out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${PAPERTRACK_JOBS:-2}
bash scripts/setup.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$jobs" --target papertrack
exec build/services/papertrack/papertrack demo "$@"
