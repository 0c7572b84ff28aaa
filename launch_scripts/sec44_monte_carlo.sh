#!/usr/bin/env bash
# Ito 2017 Sec. 4.4 (Fig. 14) as a Monte Carlo of seeded runs: the 9° board flattened from
# 9.5 s by hand at a speed drawn for each run (flat after 0.25-1.0 s, uniform), sensor
# noise with the run's own seed, the Sec. 4.3 gains, and the gravity compensation as the
# caption says (off by default; GC=1 turns it on). The band over the runs is then a
# run-to-run spread, as the paper's, not five deterministic runs that differ only in the
# board's speed. Writes OUT/run_NN/ (experiments), OUT/band/ (report band over the runs
# that kept their balance) and OUT/runs.md (one row per run).
#
#   launch_scripts/sec44_monte_carlo.sh OUT_DIR [N=20]   # N runs of 20 s, 2 at a time
#
# Runs already in OUT_DIR (with an outcome.txt) are kept: the script resumes.
#
# Noise (sim_robot noise.*): load cells 0.2 N (0.4 % of the paper's 50 N cells) with a
# 0.025 N step (a 12-bit converter over 100 N), encoders stepped at 1.1e-4 rad (500 counts,
# x4, behind the 28:1 ankle gear). Board friction MU (default 1.0) is contact.mu.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: sec44_monte_carlo.sh OUT_DIR [N]}
n=${2:-20}
gc=${GC:-0}
mu=${MU:-1.0}
mkdir -p "$out"
cargo build --release -q --workspace --bins
gc_value=$([ "$gc" = 1 ] && echo true || echo false)

one() { # index
  local i=$1 dir
  dir=$(printf '%s/run_%02d' "$out" "$i")
  # A run already done is kept (the script resumes; delete a run's directory to redo it).
  [ -f "$dir/outcome.txt" ] && return 0
  # The board's time to flat, drawn from the run's seed (Python's Mersenne Twister).
  local flat
  flat=$(python3 -c "import random; r = random.Random($i); print('%.3f' % (9.5 + r.uniform(0.25, 1.0)))")
  # Domains 201-230: outside the 101-200 that experiment.sh claims from, so that a sweep
  # started beside this one cannot share a domain with one of its runs.
  ROS_DOMAIN_ID=$((201 + i % 30)) PIN=0 launch_scripts/experiment.sh config/ito2017_gifu_slope.yaml "$dir" \
    --params-file config/ito2017_sec44_9deg.yaml \
    -p "balance_controller:gravity_compensation:=$gc_value" \
    -p "sim_robot:ground.times:=[9.5,$flat]" \
    -p "sim_robot:noise.seed:=$i" -p sim_robot:noise.load_cell:=0.2 \
    -p sim_robot:noise.load_cell_step:=0.025 -p sim_robot:noise.encoder_step:=0.00011 \
    -p "sim_robot:contact.mu:=$mu" > "$dir.log" 2>&1 || true
  echo "$flat" > "$dir/board_flat_at.txt"
}

for ((i = 1; i <= n; i += 2)); do
  one "$i" &
  if ((i + 1 <= n)); then one $((i + 1)) & fi
  wait
  echo "runs $i-$((i + 1 <= n ? i + 1 : i)) of $n done" >&2
done

kept=()
rows=("| run | board flat at [s] | outcome | CoP x after 9.5 s [m] |" "|---|---|---|---|")
for ((i = 1; i <= n; i++)); do
  dir=$(printf '%s/run_%02d' "$out" "$i")
  outcome=$(cat "$dir/outcome.txt" 2>/dev/null || echo failed)
  target/release/report figures "$dir" -o "$dir/report" --window 9.5,20 > /dev/null 2>&1 || true
  range=$(python3 -c "
import json, sys
s = json.load(open('$dir/report/summary.json'))[0]
w = s.get('cop_x_window')
print('%.3f .. %.3f' % tuple(w) if w else '-')" 2>/dev/null || echo -)
  rows+=("| $i | $(cat "$dir/board_flat_at.txt") | $outcome | $range |")
  [ "$outcome" = completed ] && kept+=("$dir")
done
printf '%s\n' "${rows[@]}" > "$out/runs.md"
cat "$out/runs.md"
echo "kept their balance: ${#kept[@]} of $n" | tee -a "$out/runs.md"
if ((${#kept[@]} >= 2)); then
  target/release/report band "${kept[@]}" -o "$out/band" --after 9.5 --threshold 0.05 \
    --lean-joints l_ankle_pitch,r_ankle_pitch --lean-sign -1
fi
