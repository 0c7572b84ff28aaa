#!/usr/bin/env bash
# Remakes every figure of docs/figures from fresh runs, the counterparts of both papers'
# figures listed in docs/reproduction.md:
#
#   launch_scripts/figures.sh [--all] [WORK_DIR]     (default WORK_DIR: a temporary one)
#
#   Ito 2017 Sec. 3   report ito-sec3 (in process, 2 s)         docs/figures/ito_sec3/*.png
#   Ito 2017 Sec. 4   launch_scripts/figures_ito2017.sh (10 DDS runs, ~3 min)
#   Table 1 demo      the planar graph's overview                table1_overview.png
#   Hyon 2007         chest push, lateral push, squat with the torso swinging, the hand's
#                     reach, Fig. 10's two backward pushes (report hyon-fig10; the
#                     squat also as Fig. 6, report hyon-fig6), Figs. 7-8's leg reach
#                     (report hyon-fig8), Fig. 11's shaken arm (report hyon-fig11),
#                     Fig. 13 from the lateral push with and without the joint stops
#                     (report hyon-fig13), Figs. 14-16's pushes at the chest, hip and
#                     knee (report hyon-fig14-16), each
#                     through the DDS graph, and Figs. 5 and 7's animations (the squat,
#                     the leg reach; report animate) (~6 min)   hyon2007_*.png, *.gif
#   Fig. 4's K_f sweep and the replay diff (~3 min)   kf_sweep_theta.png, replay_diff_kf.png
#   with --all        the Sec. 4.4 Monte Carlo (20 runs, ~15 min) and the realism map
#                     (47 runs, ~40 min)                        ito2017_sec44_monte_carlo.png,
#                                                                realism_viscous_*_cop.png
#
# The runs stay in WORK_DIR. A run that does not complete stops the script (exit 1),
# naming it; no figure of a failed run is copied. Figures of one-process checks
# (multibody_sim/tests/hyon_balance.rs) are numbers in the docs, not figures.
set -euo pipefail
cd "$(dirname "$0")/.."
all=0
if [[ ${1:-} == --all ]]; then all=1; shift; fi
. launch_scripts/runs.sh
work_dir "${1:-}"
cargo build --release -q --workspace --bins
export PIN="${PIN:-0}" BALANCE_BIN_DIR="${BALANCE_BIN_DIR:-target/release}"
report="$BALANCE_BIN_DIR/report"
fig=docs/figures

# An experiment into $work/NAME that must complete.
run() { # name config [experiment args...]
  local name=$1 config=$2
  shift 2
  launch_scripts/experiment.sh "$config" "$work/$name" "$@" >"$work/$name.log" 2>&1 || true
  local outcome
  outcome=$(cat "$work/$name/outcome.txt" 2>/dev/null || echo "no outcome")
  [[ $outcome == completed ]] || { echo "figures: $name: $outcome (see $work/$name.log)" >&2; exit 1; }
}

echo "== Ito 2017 Sec. 3 (in process)" >&2
"$report" ito-sec3 -o "$work/ito_sec3" >/dev/null
s3="$work/ito_sec3"
cp "$s3/identified_pinned/fig4.png" "$fig/ito_sec3/fig4.png"
cp "$s3/point_mass_pinned/fig4.png" "$fig/ito_sec3/fig4_point_mass.png"
for n in 5 6 7 8 9; do cp "$s3/identified_pinned/fig$n.png" "$fig/ito_sec3/fig$n.png"; done
cp "$s3/identified_free/fig7.png" "$fig/ito_sec3/fig7_free_foot.png"

echo "== Ito 2017 Sec. 4 (DDS graph)" >&2
launch_scripts/figures_ito2017.sh "$work/ito2017" >/dev/null

echo "== Table 1 and Hyon 2007 (DDS graph)" >&2
push=config/hyon2007_push.yaml
spawn table1 config/ito2017_table1.yaml
spawn hyon_push "$push"
wait
spawn hyon_lateral "$push" --params-file config/hyon2007_lateral.yaml
spawn hyon_squat "$push" --params-file config/hyon2007_squat.yaml
wait
spawn hyon_reach "$push" --params-file config/hyon2007_reach.yaml
spawn hyon_fig10 "$push" --params-file config/hyon2007_fig10.yaml
wait
spawn hyon_arm_shake "$push" --params-file config/hyon2007_arm_shake.yaml
spawn hyon_leg_reach "$push" --params-file config/hyon2007_leg_reach.yaml
wait
spawn hyon_lateral_no_stops "$push" --params-file config/hyon2007_lateral.yaml -p sim_robot:urdf.joint_stops:=false
# Figs. 15 and 16: the push at the hip (sideways) and at the left knee (backwards); Fig. 14's
# is the chest push (hyon_push).
spawn hyon_hip_push "$push" -p 'sim_robot:pushes.frames:=[pelvis]' -p 'sim_robot:pushes.forces:=[0.0, 60.0, 0.0]'
wait
run hyon_knee_push "$push" -p 'sim_robot:pushes.frames:=[l_shank]' -p 'sim_robot:pushes.forces:=[-40.0, 0.0, 0.0]'
all_completed "$work"/*/outcome.txt
for r in 14:hyon_push 15:hyon_hip_push 16:hyon_knee_push; do
  "$report" hyon-fig14-16 "$work/${r#*:}" -o "$work/${r#*:}/fig14-16" >/dev/null
  cp "$work/${r#*:}/fig14-16/fig14-16.png" "$fig/hyon2007_fig${r%%:*}.png"
done
for r in hyon_lateral hyon_lateral_no_stops; do
  "$report" hyon-fig13 "$work/$r" -o "$work/$r/fig13" >/dev/null
done
cp "$work/hyon_lateral/fig13/fig13.png" "$fig/hyon2007_fig13.png"
cp "$work/hyon_lateral_no_stops/fig13/fig13.png" "$fig/hyon2007_fig13_no_joint_stops.png"
"$report" hyon-fig8 "$work/hyon_leg_reach" -o "$work/hyon_leg_reach/fig8" >/dev/null
cp "$work/hyon_leg_reach/fig8/fig8.png" "$fig/hyon2007_fig8.png"
"$report" hyon-fig11 "$work/hyon_arm_shake" -o "$work/hyon_arm_shake/fig11" >/dev/null
cp "$work/hyon_arm_shake/fig11/fig11.png" "$fig/hyon2007_fig11.png"
"$report" hyon-fig10 "$work/hyon_fig10" -o "$work/hyon_fig10/report" >/dev/null
cp "$work/hyon_fig10/report/fig10.png" "$fig/hyon2007_fig10.png"
"$report" hyon-fig6 "$work/hyon_squat" -o "$work/hyon_squat/fig6" >/dev/null
cp "$work/hyon_squat/fig6/fig6.png" "$fig/hyon2007_fig6.png"
"$report" figures "$work/table1" -o "$work/table1/report" --labels "Table 1" >/dev/null
for r in hyon_push hyon_lateral hyon_squat hyon_reach; do
  "$report" figures "$work/$r" -o "$work/$r/report" >/dev/null
done
"$report" animate "$work/hyon_push" -o "$fig/hyon_push.gif" --start 0.9 --end 1.6 --every 0.02 >/dev/null
# Figs. 5 and 7, the paper's animations: the squat with the torso swinging, the leg's reach.
"$report" animate "$work/hyon_squat" -o "$fig/hyon2007_fig5.gif" --start 0.5 --end 4.0 --every 0.05 >/dev/null
"$report" animate "$work/hyon_leg_reach" -o "$fig/hyon2007_fig7.gif" --start 7 --end 17 --every 0.2 >/dev/null
cp "$work/table1/report/overview.png" "$fig/table1_overview.png"
cp "$work/hyon_push/report/overview.png" "$fig/hyon2007_chest_push.png"
cp "$work/hyon_lateral/report/overview.png" "$fig/hyon2007_lateral_push.png"
cp "$work/hyon_squat/report/overview.png" "$fig/hyon2007_squat_torso_swing.png"
cp "$work/hyon_reach/report/task.png" "$fig/hyon2007_reach_task.png"

echo "== The K_f sweep of Fig. 4 (DDS graph, 7 runs) and a replay's diff" >&2
"$report" sweep config/ito2017_table1.yaml -o "$work/kf_sweep" --param balance_controller:kf \
  --values 0,0.025,0.05,0.075,0.1,0.2,0.3 >/dev/null 2>&1
cp "$work/kf_sweep/theta.png" "$fig/kf_sweep_theta.png"
cp "$work/kf_sweep/summary.txt" "$fig/kf_sweep_summary.txt"
BALANCE_SAVE_FIGURE="$PWD/$fig/replay_diff_kf.png" \
  cargo test --release -q -p integration_tests --test replay \
  with_kf_changed_the_commands_differ_from_the_first_step_the_integral_acts >/dev/null

if ((all)); then
  echo "== Ito 2017 Sec. 4.4 Monte Carlo and the realism map (long)" >&2
  launch_scripts/sec44_monte_carlo.sh "$work/sec44_mc" 20 >/dev/null
  cp "$work/sec44_mc/band/band.png" "$fig/ito2017_sec44_monte_carlo.png"
  launch_scripts/realism_map.sh "$work/realism" >/dev/null
  v="$work/realism/viscous"
  "$report" figures "$v/joint_damping=0.08" "$v/joint_damping=0.065" \
    --labels "joint_damping=0.08,joint_damping=0.065" -o "$work/realism_nogc" >/dev/null
  cp "$work/realism_nogc/cop.png" "$fig/realism_viscous_nogc_cop.png"
  cp "$work/realism/viscous_gc/cop.png" "$fig/realism_viscous_gc_cop.png"
fi
echo "figures: docs/figures remade from the runs in $work$( ((all)) || echo ' (without --all: the Monte Carlo and realism figures kept)')"
