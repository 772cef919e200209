#!/usr/bin/env bash
# Configures, builds and runs the add_subdirectory consumer against the source tree.
# Usage: run_subdirectory_consumer.sh <source-dir> <work-dir> [consumer args...]
set -euo pipefail
src=$1 work=$2
shift 2
rm -rf "$work" && mkdir -p "$work"
cmake -S "$src/tests/install/subdirectory_consumer" -B "$work/build" -G Ninja -DIMUPOSE_SOURCE_DIR="$src" >/dev/null
cmake --build "$work/build" >/dev/null
"$work/build/consumer" "$@"
