#!/usr/bin/env bash
# Remakes the Ito 2017 Sec. 4 figures in docs/figures from fresh runs of the DDS graph:
#   ito2017_gifu_slope.png   Sec. 4.2, report figures' overview
#   ito2017_sec43_cop.png    Sec. 4.3, the CoP with and without gravity compensation
#   ito2017_sec43_designed_cop.png   the same with the gains the paper's design gives this robot
#   ito2017_sec44_band.png   Sec. 4.4, report band over the five flattening speeds
#   ito2017_fig11.png, ito2017_fig12.png, ito2017_fig13.png, ito2017_fig14ab.png
#                            the paper's own layout (report ankle-cop): (a) the right
#                            ankle's angle, (b) the CoP's x, 0-20 s, broken lines at the
#                            law's start (2 s) and the board's change, the foot's ends dotted
#
#   launch_scripts/figures_ito2017.sh [WORK_DIR]    (default: a temporary directory)
#
# Ten lockstep experiments, two at a time (about 2.5 minutes on two cores), then the
# report tool; the runs stay in WORK_DIR. Needs `cargo build --release --bins`.
set -euo pipefail
cd "$(dirname "$0")/.."
. launch_scripts/runs.sh
work_dir "${1:-}"
export PIN="${PIN:-0}" BALANCE_BIN_DIR="${BALANCE_BIN_DIR:-target/release}"
run() { launch_scripts/experiment.sh config/ito2017_gifu_slope.yaml "$work/$1" "${@:2}" >/dev/null 2>&1; }
sec43=(--params-file config/ito2017_sec43_5deg.yaml -p)
designed=(--params-file config/ito2017_sec43_5deg.yaml --params-file config/ito2017_sec43_designed.yaml -p)
sec44=(--params-file config/ito2017_sec44_9deg.yaml -p)
spawn sec42; spawn sec43_with "${sec43[@]}" balance_controller:gravity_compensation:=true; wait
spawn sec43_designed_with "${designed[@]}" balance_controller:gravity_compensation:=true
spawn sec43_designed_without "${designed[@]}" balance_controller:gravity_compensation:=false; wait
spawn sec43_without "${sec43[@]}" balance_controller:gravity_compensation:=false
speeds=(1.0 0.7 0.5 0.35 0.25)
for i in "${!speeds[@]}"; do
  d=${speeds[$i]}
  spawn "sec44_$d" "${sec44[@]}" "sim_robot:ground.times:=[9.5,$(awk "BEGIN{printf \"%.3f\", 9.5+$d}")]"
  if (( i % 2 == 0 )); then wait; fi
done
wait
all_completed "$work"/sec4*/outcome.txt
report="$BALANCE_BIN_DIR/report"
"$report" figures "$work/sec42" --labels "Sec. 4.2" -o "$work/fig42" >/dev/null
"$report" figures "$work/sec43_with" "$work/sec43_without" \
  --labels "with gravity compensation,without" -o "$work/fig43" >/dev/null
"$report" figures "$work/sec43_designed_with" "$work/sec43_designed_without" \
  --labels "designed gains with gravity compensation,without" -o "$work/fig43d" >/dev/null
"$report" band "${speeds[@]/#/$work/sec44_}" -o "$work/fig44" --after 9.5 --threshold 0.05 \
  --lean-joints l_ankle_pitch,r_ankle_pitch --lean-sign -1
# The paper's layout: Fig. 11 (Sec. 4.2), 12 and 13 (Sec. 4.3 with and without gravity
# compensation, with the paper's gains), 14 (a, b) (Sec. 4.4's five runs).
# (Labels are comma-separated: none has a comma of its own.)
ankle() { "$report" ankle-cop "$@" >/dev/null; }
ankle "$work/sec42" --labels "Sec. 4.2 (6.3° slope)" -o "$work/fig11"
ankle "$work/sec43_with" --labels "Sec. 4.3 (5° slope) with gravity compensation" -o "$work/fig12"
ankle "$work/sec43_without" --labels "Sec. 4.3 (5° slope) without gravity compensation" -o "$work/fig13"
ankle "${speeds[@]/#/$work/sec44_}" --labels "$(printf 'board flat in %s s,' "${speeds[@]}" | sed 's/,$//')" \
  --marks 2,9.5 -o "$work/fig14"
for n in 11 12 13; do cp "$work/fig$n/ankle_cop.png" "docs/figures/ito2017_fig$n.png"; done
cp "$work/fig14/ankle_cop.png" docs/figures/ito2017_fig14ab.png
cp "$work/fig42/overview.png" docs/figures/ito2017_gifu_slope.png
cp "$work/fig43/cop.png" docs/figures/ito2017_sec43_cop.png
cp "$work/fig43d/cop.png" docs/figures/ito2017_sec43_designed_cop.png
cp "$work/fig44/band.png" docs/figures/ito2017_sec44_band.png
echo "docs/figures: the Ito 2017 Sec. 4 figures from the runs in $work"
