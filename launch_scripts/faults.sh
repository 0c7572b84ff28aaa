#!/usr/bin/env bash
# The loop across two hosts under network faults (issue #20): Table 1 in realtime with the
# simulator and a recorder in one network namespace and the estimators and the controller
# in another, joined by tests' fault_link (loss, delay with jitter, duplication,
# reordering, partitions; a userspace netem, as the kernel may have no sch_netem), one run
# per fault, plus the same graph on one host for reference. Prints the Markdown table of
# docs/robustness.md and writes it to OUT (default out/faults.md). Needs root (ip netns,
# /dev/net/tun). About 2 minutes with the default 10 s runs.
#   launch_scripts/faults.sh [SECONDS] [CASE...]   (cases by the start of their name)
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ $(id -u) != 0 ]]; then
  echo "faults.sh: needs root (ip netns and /dev/net/tun make the two hosts)" >&2
  exit 2
fi
VENV=${BALANCE_VENV:-.venv}
if [[ ! -x $VENV/bin/python ]]; then
  python3 -m venv "$VENV"
fi
# The bag readers the runs check the recording with.
"$VENV/bin/pip" install --quiet --disable-pip-version-check rosbags==0.11.9 numpy mcap==1.6.0 mcap-ros2-support==0.6.0
cargo build --release --quiet --workspace --bins
OUT=${OUT:-out/faults.md}
mkdir -p "$(dirname "$OUT")"
target/release/fault_table "$@" | tee "$OUT"
