#!/usr/bin/env bash
# `auger calibrate` and `auger run` (repose): bad [calibrate]/[repose] input exits 2 naming the
# key before any DEM run.
set -euo pipefail
auger="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

expect_input_error() {  # key, then the arguments
  local key="$1"; shift
  set +e
  "$auger" "$@" --quiet 2> "$dir/err"
  local rc=$?
  set -e
  test "$rc" -eq 2 || { echo "expected exit 2, got $rc for $*"; cat "$dir/err"; exit 1; }
  grep -q "$key" "$dir/err" || { echo "message does not name $key"; cat "$dir/err"; exit 1; }
}
expect_input_error calibrate.target_angle_deg calibrate --out "$dir/a" --set calibrate.target_angle_deg=95
expect_input_error calibrate.chosen_factors calibrate --out "$dir/b" --set calibrate.chosen_factors=9
expect_input_error repose.clump_weights run --out "$dir/c" --set scenario.kind=repose --set repose.clump_weights=[1.0]
