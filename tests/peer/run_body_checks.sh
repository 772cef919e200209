#!/usr/bin/env bash
# Runs a C++ test that writes its files for an independent Python check, then the check in the peer venv.
#   run_body_checks.sh bvh <test_bvh_export>            bvhio reads the exported BVH (bvh_peer_positions.py)
#   run_body_checks.sh lcm <test_poseexport> <types dir> the Python LCM example's positions (body_positions_check.py)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
py=$("$root/scripts/peer-venv")
case "$1" in
  bvh)
    IMUPOSE_BVH_PEER_DIR=$dir "$2" --gtest_filter='BvhExport.PosepredictBvhReadsBack*'
    "$py" "$here/bvh_peer_positions.py" "$dir"
    ;;
  lcm)
    IMUPOSE_PY_BODY_DIR=$dir "$2" --gtest_filter='PoseExport.BvhAndCsvOfTheSession'
    "$py" "$here/body_positions_check.py" "$dir" --types "$3"
    ;;
  *)
    echo "run_body_checks.sh: unknown check '$1' (bvh or lcm)" >&2
    exit 2
    ;;
esac
