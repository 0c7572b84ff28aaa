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

# `spawn ARGS...` starts `run ARGS...` in the background on a ROS domain of its own (101,
# 102, ... in turn): experiment.sh draws one at random, and two runs at once on one domain
# would be one robot with two controllers, which the simulator refuses (docs/safety.md).
domain=100
spawn() {
  domain=$((domain + 1))
  ROS_DOMAIN_ID=$domain run "$@" &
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
