#!/usr/bin/env bash
# Runs one experiment headlessly: every node of the planar graph from one parameter file.
#
#   launch_scripts/experiment.sh CONFIG.yaml OUT_DIR [--realtime] [-p node:name:=value ...]
#
# Builds the binaries if needed, starts cop_estimator, state_estimator and
# balance_controller, then sim_robot (which waits until every peer answers before step 0),
# runs to `duration`, stops everything with SIGINT and waits for it. OUT_DIR receives:
#   trajectory.csv   one row per step (columns in README.md), written by sim_robot
#   <node>.log       each node's log
#   outcome.txt      completed | fell | failed (exit status N)
# Exit status: 0 the run completed, 3 the robot fell, anything else a failure. No process
# is left behind, also when a node fails or the script is interrupted.
set -euo pipefail

if [[ $# -lt 2 ]]; then
  echo "usage: $0 CONFIG.yaml OUT_DIR [--realtime] [-p node:name:=value ...]" >&2
  exit 2
fi
CONFIG=$1
OUT=$2
shift 2
ROOT=$(cd "$(dirname "$0")/.." && pwd)
[[ -f $CONFIG ]] || { echo "error: config file $CONFIG does not exist" >&2; exit 2; }
CONFIG=$(cd "$(dirname "$CONFIG")" && pwd)/$(basename "$CONFIG")
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)

EXTRA=()
MODE_ARGS=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --realtime) MODE_ARGS=(-p sim_robot:mode:=realtime -p balance_controller:mode:=realtime); shift ;;
    -p) EXTRA+=(-p "$2"); shift 2 ;;
    *) echo "error: unknown option $1" >&2; exit 2 ;;
  esac
done

BIN=${BALANCE_BIN_DIR:-$ROOT/target/release}
if [[ -z ${BALANCE_BIN_DIR:-} ]]; then
  (cd "$ROOT" && cargo build --release --quiet --bins)
fi
: "${ROS_DOMAIN_ID:=$(( (RANDOM % 100) + 101 ))}"
export ROS_DOMAIN_ID
echo "experiment: config $CONFIG, output $OUT, ROS_DOMAIN_ID $ROS_DOMAIN_ID"

PIDS=()
cleanup() {
  for pid in "${PIDS[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  PIDS=()
}
trap 'cleanup; exit 130' INT TERM
trap cleanup EXIT

cd "$ROOT"
for node in cop_estimator state_estimator balance_controller; do
  "$BIN/$node" --ros-args --params-file "$CONFIG" "${MODE_ARGS[@]}" "${EXTRA[@]}" >"$OUT/$node.log" 2>&1 &
  PIDS+=($!)
done
set +e
"$BIN/sim_robot" --ros-args --params-file "$CONFIG" "${MODE_ARGS[@]}" "${EXTRA[@]}" -p "sim_robot:output_csv:=$OUT/trajectory.csv" >"$OUT/sim_robot.log" 2>&1 &
SIM=$!
PIDS+=($SIM)
wait $SIM
STATUS=$?
set -e
cleanup
case $STATUS in
  0) echo completed >"$OUT/outcome.txt" ;;
  3) echo fell >"$OUT/outcome.txt" ;;
  *) echo "failed (exit status $STATUS)" >"$OUT/outcome.txt"; tail -n 5 "$OUT"/*.log >&2 ;;
esac
echo "experiment: $(cat "$OUT/outcome.txt"); trajectory in $OUT/trajectory.csv"
exit $STATUS
