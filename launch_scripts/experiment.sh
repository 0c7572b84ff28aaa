#!/usr/bin/env bash
# Runs one experiment headlessly: every node of the planar graph from one parameter file.
#
#   launch_scripts/experiment.sh CONFIG.yaml OUT_DIR [--realtime] [--params-file MORE.yaml ...]
#                                [-p node:name:=value ...]
#
# Every node reads CONFIG.yaml, then each MORE.yaml (a later file wins, as with several
# --params-file in ROS 2: e.g. a scenario's changes layered on its set-up), then the -p's.
# Builds the binaries if needed, starts bag_recorder (recording every topic of the suite),
# cop_estimator, state_estimator and balance_controller, waits until the recorder has
# found their publishers, then starts sim_robot (which waits until the estimators and the
# recorder subscribe and every peer answers before step 0), runs to `duration`, stops the
# nodes with SIGINT, then the recorder, and waits for all. OUT_DIR receives:
#   bag/             the rosbag2 (MCAP) of the run: metadata.yaml, bag_0.mcap
#   trajectory.csv   one row per step (columns in README.md), written by sim_robot
#   <node>.log       each node's log
#   outcome.txt      completed | fell | failed (exit status N)
# CPU placement (PIN=0 turns it off; needs 2 CPUs): sim_robot and balance_controller on
# CPU 0 — on this kind of VM a wake-up across CPUs costs more than the whole hop. In
# realtime everything else joins them (a subscriber off the loop's path on CPU 1 still
# costs the simulator's publish a cross-CPU wake-up; RECORDER_CPU=1 moves the recorder),
# leaving CPU 1 to the user. In lockstep, where throughput counts, the estimators go to
# CPU 1 with the recorder when the controller reads the sensors (inputs: sensors).
# Set RECORD=0 to run without a bag; RT_PRIORITY=80 for the realtime set-up the bench
# measures (below); NODE_ARGS (e.g. "--rt-priority 80 --mlockall", or
# "--stats DIR/x.json" is not per node: use the bench) goes to every node before --ros-args.
# Exit status: 0 the run completed, 3 the robot fell, anything else a failure. No process
# is left behind, also when a node fails or the script is interrupted.
set -euo pipefail

if [[ $# -lt 2 ]]; then
  echo "usage: $0 CONFIG.yaml OUT_DIR [--realtime] [--params-file MORE.yaml ...] [-p node:name:=value ...]" >&2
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
LAYERS=()
MODE_ARGS=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --realtime) MODE_ARGS=(-p sim_robot:mode:=realtime -p balance_controller:mode:=realtime -p loop_qos:=sensor_data); shift ;;
    -p) EXTRA+=(-p "$2"); shift 2 ;;
    --params-file)
      [[ -f ${2:-} ]] || { echo "error: --params-file ${2:-}: no such file" >&2; exit 2; }
      LAYERS+=(--params-file "$(cd "$(dirname "$2")" && pwd)/$(basename "$2")"); shift 2 ;;
    *) echo "error: unknown option $1" >&2; exit 2 ;;
  esac
done

BIN=${BALANCE_BIN_DIR:-$ROOT/target/release}
if [[ -z ${BALANCE_BIN_DIR:-} ]]; then
  (cd "$ROOT" && cargo build --release --quiet --bins)
fi
# Without ROS_DOMAIN_ID the run claims a free domain of 101-200: a lock file per domain
# (in XDG_RUNTIME_DIR or /tmp), held by this script and its nodes for the run's life, so
# that two runs started at once on this machine never share one (a robot with two
# controllers, which the simulator refuses: docs/safety.md). A random draw met about once
# per 100 pairs of runs. Other DDS users of a domain, or other machines, are not seen.
if [[ -z ${ROS_DOMAIN_ID:-} ]]; then
  LOCKS=${XDG_RUNTIME_DIR:-/tmp}/balance_domains
  mkdir -p "$LOCKS"
  start=$(( RANDOM % 100 ))
  for k in $(seq 0 99); do
    d=$(( (start + k) % 100 + 101 ))
    exec {DOMAIN_LOCK}>"$LOCKS/$d.lock"
    if flock -n "$DOMAIN_LOCK"; then ROS_DOMAIN_ID=$d; break; fi
    exec {DOMAIN_LOCK}>&-
  done
  [[ -n ${ROS_DOMAIN_ID:-} ]] || { echo "error: every ROS domain of 101-200 is held by a run (locks in $LOCKS)" >&2; exit 2; }
fi
export ROS_DOMAIN_ID
echo "experiment: config $CONFIG, output $OUT, ROS_DOMAIN_ID $ROS_DOMAIN_ID"

PIDS=()
RECORDER=
stop() {  # SIGINT to the given pids, SIGKILL after 10 s (a node waits up to 5 s for its
          # subscribers to take its last samples), then reap them
  for pid in "$@"; do kill -INT "$pid" 2>/dev/null || true; done
  for pid in "$@"; do
    for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
}
cleanup() {  # the nodes first, the recorder last, so it records their final messages
  stop "${PIDS[@]}"
  PIDS=()
  if [[ -n $RECORDER ]]; then stop "$RECORDER"; RECORDER=; fi
}
trap 'cleanup; exit 130' INT TERM
trap cleanup EXIT

# Waits up to 30 s until FILE has COUNT lines matching PATTERN.
wait_for_log() {
  local file=$1 pattern=$2 count=$3
  for _ in $(seq 300); do
    [[ $(grep -c -- "$pattern" "$file" 2>/dev/null || true) -ge $count ]] && return 0
    [[ -n $RECORDER ]] && ! kill -0 "$RECORDER" 2>/dev/null && break
    sleep 0.1
  done
  echo "error: $file: no $count lines matching '$pattern' (see the log)" >&2
  tail -n 5 "$file" >&2
  return 1
}

cd "$ROOT"
# RT_PRIORITY=P: the shipped realtime set-up of the bench — SCHED_FIFO by role (the
# simulator at P+5 above the controller at P, the estimators at P-10), mlockall, and the
# idle wake-up limit on the loop's CPU 0 (--cpu-latency-us 0 for the processes there);
# refused rights are logged by each node and not fatal.
rt_args() {  # rt_args ROLE_OFFSET ON_CPU0
  [[ -z ${RT_PRIORITY:-} ]] && return 0
  local p=$(( RT_PRIORITY + $1 ))
  (( p > 99 )) && p=99
  (( p < 1 )) && p=1
  echo "--rt-priority $p --mlockall"
  [[ $2 == 1 ]] && echo "--cpu-latency-us 0"
  return 0
}
CRIT=() EST=() AUX=()
if [[ ${PIN:-1} != 0 && $(nproc) -ge 2 ]]; then
  CRIT=(--cpus 0) EST=(--cpus 0) AUX=(--cpus "${RECORDER_CPU:-0}")
  if [[ ${#MODE_ARGS[@]} -eq 0 ]]; then
    AUX=(--cpus "${RECORDER_CPU:-1}")
    if grep -qE 'inputs:[[:space:]]*sensors' "$CONFIG" || [[ " ${EXTRA[*]} " == *"inputs:=sensors"* ]]; then
      EST=(--cpus 1)
    fi
  fi
fi
# With ROS_SECURITY_ENABLE=true (and ROS_SECURITY_KEYSTORE, ROS_SECURITY_STRATEGY) every
# node runs in its own enclave, /<node> (launch_scripts/keystore.sh create makes them).
enclave() {
  [[ ${ROS_SECURITY_ENABLE:-} == true ]] && echo "--enclave /$1"
  return 0
}
SIM_ARGS=()
if [[ ${RECORD:-1} != 0 ]]; then
  [[ -e $OUT/bag ]] && { echo "error: $OUT/bag already exists: choose a new OUT_DIR" >&2; exit 2; }
  # shellcheck disable=SC2046
  "$BIN/bag_recorder" "${AUX[@]}" -o "$OUT/bag" ${BAG_ARGS:-} --ros-args $(enclave bag_recorder) >"$OUT/bag_recorder.log" 2>&1 &
  RECORDER=$!
  wait_for_log "$OUT/bag_recorder.log" "recording .* topics" 1
  SIM_ARGS=(-p sim_robot:handshake_min_subscribers:=2)
fi
for node in cop_estimator state_estimator balance_controller; do
  if [[ $node == balance_controller ]]; then PLACE=("${CRIT[@]}") ROLE=0; else PLACE=("${EST[@]}") ROLE=-10; fi
  ON0=0; [[ ${PLACE[*]:-} == "--cpus 0" ]] && ON0=1
  # shellcheck disable=SC2046
  "$BIN/$node" "${PLACE[@]}" $(rt_args $ROLE $ON0) ${NODE_ARGS:-} --ros-args $(enclave $node) --params-file "$CONFIG" "${LAYERS[@]}" "${MODE_ARGS[@]}" "${EXTRA[@]}" >"$OUT/$node.log" 2>&1 &
  PIDS+=($!)
done
if [[ -n $RECORDER ]]; then
  # The loop topics of the nodes just started (they publish robot_description and /tf
  # too, found in any order: each is waited for by name)
  for topic in /cop /kinematic_state /joint_commands /controller/status; do
    wait_for_log "$OUT/bag_recorder.log" "publisher found on $topic " 1
  done
fi
set +e
ON0=0; [[ ${CRIT[*]:-} == "--cpus 0" ]] && ON0=1
# shellcheck disable=SC2046
"$BIN/sim_robot" "${CRIT[@]}" $(rt_args 5 $ON0) ${NODE_ARGS:-} --ros-args $(enclave sim_robot) --params-file "$CONFIG" "${LAYERS[@]}" "${MODE_ARGS[@]}" "${EXTRA[@]}" "${SIM_ARGS[@]}" -p "sim_robot:output_csv:=$OUT/trajectory.csv" >"$OUT/sim_robot.log" 2>&1 &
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
if [[ -s $OUT/trajectory.csv ]]; then
  echo "experiment: $(cat "$OUT/outcome.txt"); trajectory in $OUT/trajectory.csv"
else
  echo "experiment: $(cat "$OUT/outcome.txt"); no trajectory (the simulator wrote no step; see $OUT/sim_robot.log)"
fi
[[ -d $OUT/bag ]] && echo "experiment: bag in $OUT/bag ($(tail -n 1 "$OUT/bag_recorder.log" | sed 's/^.*bag_recorder: //'))"
exit $STATUS
