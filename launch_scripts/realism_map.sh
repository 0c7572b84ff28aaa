#!/usr/bin/env bash
# Ito 2017 Sec. 4.3 without gravity compensation (Fig. 13) on the simulated Gifu biped,
# one realism knob at a time from the ideal plant, over values a robot like the paper's
# could have: where (if anywhere) does the CoP oscillate with the paper's amplitude of
# "almost 0.06 m"? Writes OUT/<knob>/ (one experiment per value, their figures and
# summaries, as `report sweep` does) and OUT/map.md, the table of docs/realism.md.
#
#   launch_scripts/realism_map.sh OUT_DIR        # 47 runs of 20 s, about 40 min
#
# The window [2.5, 10) s is the law's (it starts at 2 s) on the 5° board, before the board
# flattens at 10 s; the CoP's peak-to-peak over it is the oscillation's size. Where a knob
# makes the loop swing, its values near the edge run again with gravity compensation, the
# paper's Fig. 12 beside Fig. 13.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: realism_map.sh OUT_DIR}
mkdir -p "$out"
cargo build --release -q --workspace --bins
window=2.5,10
common=(config/ito2017_gifu_slope.yaml --params-file config/ito2017_sec43_5deg.yaml
        --window "$window")
nogc=(-p balance_controller:gravity_compensation:=false)

sweep() { # name param values [extra report args...]
  local name=$1 param=$2 values=$3
  shift 3
  echo "== $name: $param = $values" >&2
  target/release/report sweep "${common[@]}" -o "$out/$name" --param "$param" --values "$values" "$@" \
    > "$out/$name.log" 2>&1 || { cat "$out/$name.log" >&2; exit 1; }
}

# The viscous friction the configs give the ankles (0.3 N m s/rad, the ideal plant's
# default) and less of it: the paper designed its gains after identifying its robot's.
sweep viscous sim_robot:urdf.joint_damping 0.3,0.2,0.1,0.08,0.065,0.05 "${nogc[@]}"
sweep coulomb sim_robot:actuator.coulomb_friction 0.02,0.05,0.1,0.2 "${nogc[@]}"
sweep lag sim_robot:actuator.torque_lag 0.002,0.005,0.01,0.013,0.016,0.02 "${nogc[@]}"
sweep delay sim_robot:actuator.delay 0.001,0.002,0.005,0.006,0.007,0.008,0.01 "${nogc[@]}"
sweep cell_noise sim_robot:noise.load_cell 0.1,0.5,1.0 "${nogc[@]}"
sweep cell_step sim_robot:noise.load_cell_step 0.05,0.2 "${nogc[@]}"
sweep velocity_filter state_estimator:velocity_filter_cutoff 50,20,10 "${nogc[@]}" \
  -p state_estimator:velocity_source:=differentiate
# Gear backlash, half the gap (the RE25 rotor behind 28:1 and a 50 N m/rad gear, the
# parameters' defaults): small planetary gearheads have about 1° of it.
sweep backlash sim_robot:actuator.backlash 0.002,0.005,0.01 "${nogc[@]}"
# The edges again, with gravity compensation.
sweep viscous_gc sim_robot:urdf.joint_damping 0.08,0.065,0.05
sweep lag_gc sim_robot:actuator.torque_lag 0.013,0.016,0.02
sweep delay_gc sim_robot:actuator.delay 0.006,0.007,0.008,0.01
sweep backlash_gc sim_robot:actuator.backlash 0.002,0.005,0.01

python3 - "$out" "$window" <<'EOF'
import json, sys, pathlib
out, window = pathlib.Path(sys.argv[1]), sys.argv[2]
rows = ["| knob | gravity compensation | value | CoP x over [%s) s [m] | peak to peak [m] | CoP x after the board flattens [m] | fell |" % window,
        "|---|---|---|---|---|---|---|"]
fmt = lambda r: "%.3f .. %.3f" % (r[0], r[1]) if r else "–"
for name in ["viscous", "coulomb", "lag", "delay", "cell_noise", "cell_step", "velocity_filter",
             "backlash", "viscous_gc", "lag_gc", "delay_gc", "backlash_gc"]:
    runs = json.loads((out / name / "summary.json").read_text())
    knob, gc = name.removesuffix("_gc"), name.endswith("_gc")
    for s in sorted(runs, key=lambda s: float(s["label"].split("=", 1)[1]),
                    reverse=knob in ("viscous", "velocity_filter")):
        w, after = s.get("cop_x_window"), s.get("cop_x_after_slope_settled")
        if s.get("fell_at") is not None:
            fell = "at %.2f s" % s["fell_at"]
        else:
            fell = "no (0 of 8 down at the end)" if s["min_points_down"] == 0 else "no"
        rows.append("| %s | %s | %s | %s | %s | %s | %s |" % (
            knob, "on" if gc else "off", s["label"].split("=", 1)[1], fmt(w),
            "%.3f" % (w[1] - w[0]) if w else "–", fmt(after), fell))
(out / "map.md").write_text("\n".join(rows) + "\n")
print("\n".join(rows))
EOF
