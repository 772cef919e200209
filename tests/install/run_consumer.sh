#!/usr/bin/env bash
# Installs the header library into a scratch prefix, then configures, builds and runs the out-of-tree
# consumer against it with find_package(imupose). Usage: run_consumer.sh <build-dir> <source-dir> <work-dir>
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" --component dev >/dev/null
# The consumer must see only the installed copy: no path into the source tree.
cmake -S "$src/tests/install/consumer" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
"$work/build/consumer"
