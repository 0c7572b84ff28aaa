# Sourced by the scripts that run experiments into a WORK_DIR (figures.sh,
# figures_ito2017.sh, joint_stops_survey.sh), each of which defines `run` (one experiment).

# `work_dir [DIR]` sets `work` to DIR (default: a new temporary directory) and creates it;
# a DIR that is not empty is refused with exit 2, because experiment.sh refuses a run
# whose directory exists and the old outcome.txt there would pass for the new run's.
work_dir() {
  work="${1:-$(mktemp -d)}"
  if [[ -d $work && -n $(ls -A "$work") ]]; then
    echo "$(basename "$0"): $work is not empty: give a new WORK_DIR" >&2
    exit 2
  fi
  mkdir -p "$work"
}

# `spawn ARGS...` starts `run ARGS...` in the background. Each run's experiment.sh claims
# a ROS domain no other run on this machine holds, so runs at once never meet on one
# (two controllers for one robot, which the simulator refuses: docs/safety.md).
spawn() {
  run "$@" &
}

# `all_completed OUTCOME.TXT...` exits 1 naming the first run that did not complete. A
# background run's failure ends only its own subshell (and `wait` returns 0), so its
# outcome is checked before any figure is made from it.
all_completed() {
  local o
  for o in "$@"; do
    [[ $(cat "$o") == completed ]] || { echo "$(basename "$0"): ${o%/outcome.txt}: $(cat "$o")" >&2; exit 1; }
  done
}
