#!/usr/bin/env bash
# The main job: the Table 1 experiment of Ito et al. 2017 (planar model, 0.1 rad slope,
# law 2 with gravity compensation) as a distributed lockstep run, recorded as a rosbag2
# (MCAP) bag, with the paper-style figures and the run's summary.
#   launch_scripts/demo.sh [OUT_DIR]      (default out/table1; a previous demo there is replaced)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/table1}
rm -rf "$OUT/bag" "$OUT/report"
launch_scripts/build_deps.sh
cargo build --release --quiet --bins
BALANCE_BIN_DIR=$PWD/target/release launch_scripts/experiment.sh config/ito2017_table1.yaml "$OUT"
awk -F, 'NR > 1 { t = $1; th = $2; tau = $5; fh = $6; ft = $7; cop = $8; if (min == "" || $6 < min) min = $6 }
  END {
    printf "summary: t = %.3f s, theta = %.6f rad (paper: -alpha = -0.1), F_H - F_T = %.2e N, tau = %.2e N m, CoP = %.2e m, min F_H = %.3f N\n", t, th, fh - ft, tau, cop, min
  }' "$OUT/trajectory.csv"
target/release/report figures "$OUT" -o "$OUT/report" --labels "Table 1"
echo "outputs: bag $OUT/bag, figures and summary $OUT/report, trajectory $OUT/trajectory.csv, logs $OUT/*.log"
