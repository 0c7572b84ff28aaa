#!/usr/bin/env bash
# The robot-model benchmark (issue #6): our algorithms and Pinocchio's on the same
# machine in the same run (Pinocchio through Python, its empty-call overhead subtracted),
# for the Gifu biped and the CB humanoid; prints a Markdown table with the ratios.
#   launch_scripts/bench_model.sh      (needs the test venv: launch_scripts/test.sh makes it)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${BALANCE_VENV:-.venv}/bin/python
cargo build --release --quiet -p robot_model --example model_bench
echo "| robot | algorithm | ours [ns] | Pinocchio [ns] | ratio |"
echo "|---|---|---|---|---|"
for spec in "gifu_biped l_cell_toe_left,l_cell_heel_right,r_cell_toe_right,r_cell_heel_left" \
            "cb_humanoid l_sole_toe_out,l_sole_heel_in,r_sole_toe_out,r_sole_heel_in"; do
  set -- $spec
  ours=$(target/release/examples/model_bench "urdf/$1.urdf" "$2")
  pin=$("$PY" nodes/robot_model/fixtures/pinocchio_bench.py "urdf/$1.urdf" "$2")
  "$PY" - "$1" "$ours" "$pin" <<'PYEOF'
import json, sys
name, o, p = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3])
fd = "forward dynamics (" + ("ABA" if o["aba"] else "CRBA + Cholesky: mimic joints") + ")"
rows = [("com_jacobians_gravity_ns", "CoM + CoM Jacobian + contact Jacobians + gravity"),
        ("rnea_ns", "RNEA"), ("crba_ns", "CRBA (mass matrix)"), ("aba_ns", fd)]
for k, label in rows + [("floating_" + k, "floating base: " + label) for k, label in rows]:
    pv = p.get(k)
    ratio = f"{o[k] / pv:.2f}" if pv else "-"
    print(f"| {name} (nq {o['nq']}) | {label} | {o[k]:.0f} | {pv if pv is None else round(pv)} | {ratio} |")
PYEOF
done
