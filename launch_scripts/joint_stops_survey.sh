#!/usr/bin/env bash
# Every shipped Hyon 2007 run twice through the DDS graph, with the simulator's joint
# stops off and on (urdf.joint_stops, the default: the URDF's position limits enforced),
# and a table of what changes: the CoM's largest and final horizontal distance from its
# start, whether the robot fell, and which joints left their URDF range (off) or were held
# at it (on), from sim_robot's closing log lines. docs/realism.md shows its output.
#
#   launch_scripts/joint_stops_survey.sh [WORK_DIR]     (default: a temporary one)
#
# Two runs at a time (about 8 minutes on two cores); no bags (RECORD=0).
set -euo pipefail
cd "$(dirname "$0")/.."
. launch_scripts/runs.sh
work_dir "${1:-}"
cargo build --release -q --workspace --bins
export PIN=0 RECORD=0 BALANCE_BIN_DIR="${BALANCE_BIN_DIR:-target/release}"
push=config/hyon2007_push.yaml
layers=(push squat fig9 leg_reach fig10 arm_shake lateral reach hand_force step twist gcomp_only)
run() { # layer stops(true|false)
  local layer=$1 stops=$2 args=()
  [[ $layer != push ]] && args=(--params-file "config/hyon2007_$layer.yaml")
  launch_scripts/experiment.sh "$push" "$work/${layer}_$stops" "${args[@]}" \
    -p "sim_robot:urdf.joint_stops:=$stops" >"$work/${layer}_$stops.log" 2>&1 || true
}
# The two runs of a pair at once, each on its own domain (spawn).
for layer in "${layers[@]}"; do
  spawn "$layer" false
  spawn "$layer" true
  wait
done
# The table: one row per run and setting.
"${BALANCE_VENV:-.venv}/bin/python" - "$work" "${layers[@]}" <<'EOF'
import csv, math, pathlib, re, sys

work = pathlib.Path(sys.argv[1])
print("| run | joint stops | outcome | CoM peak [cm] | CoM at the end [cm] | joints beyond their range (off) / at their stop (on), largest substeps |")
print("|---|---|---|---|---|---|")
for layer in sys.argv[2:]:
    for stops in ("false", "true"):
        d = work / f"{layer}_{stops}"
        outcome = (d / "outcome.txt").read_text().strip() if (d / "outcome.txt").exists() else "no outcome"
        peak = end = float("nan")
        rows = list(csv.DictReader((d / "trajectory.csv").open())) if (d / "trajectory.csv").exists() else []
        if rows:
            x0, y0 = float(rows[0]["com_x"]), float(rows[0]["com_y"])
            away = [math.hypot(float(r["com_x"]) - x0, float(r["com_y"]) - y0) for r in rows]
            peak, end = max(away), away[-1]
        log = (d / "sim_robot.log").read_text() if (d / "sim_robot.log").exists() else ""
        beyond = sorted(
            ((int(n), j) for j, n in re.findall(r"joint (\S+): (\d+) substeps beyond", log)),
            reverse=True,
        )
        joints = ", ".join(f"{j} {n}" for n, j in beyond[:4]) + (" ..." if len(beyond) > 4 else "")
        print(f"| {layer} | {'on' if stops == 'true' else 'off'} | {outcome} | {100 * peak:.2f} | {100 * end:.2f} | {joints or '–'} |")
EOF
