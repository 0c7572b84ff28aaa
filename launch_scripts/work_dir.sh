# Sourced by the scripts that run experiments into a WORK_DIR (figures.sh,
# figures_ito2017.sh, joint_stops_survey.sh): `work_dir [DIR]` sets `work` to DIR (default:
# a new temporary directory) and creates it; a DIR that is not empty is refused with exit
# 2, because experiment.sh refuses a run whose directory exists and the old outcome.txt
# there would pass for the new run's.
work_dir() {
  work="${1:-$(mktemp -d)}"
  if [[ -d $work && -n $(ls -A "$work") ]]; then
    echo "$(basename "$0"): $work is not empty: give a new WORK_DIR" >&2
    exit 2
  fi
  mkdir -p "$work"
}
