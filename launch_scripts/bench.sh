#!/usr/bin/env bash
# The real-time loop benchmark (issue #7): builds the release binaries, then one run of
# tools/bench measures the realtime graph (60 s at 1 kHz: the shipped set-up and what it is
# measured against),
# beside each noisy peer, lockstep throughput, the in-process floor, the simulator alone, a
# raw DDS ping-pong against Cyclone's ddsperf (installed here, Debian's cyclonedds-tools)
# with the ratios, and memory over a 10-minute realtime run; it writes
# OUT_DIR/report.md and OUT_DIR/report.json (default out/bench). About 20 minutes.
# `target/release/bench graph --help`: one graph run alone, for paired comparisons.
#   launch_scripts/bench.sh [OUT_DIR] [bench options, e.g. --quick, --memory-minutes 0]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/bench}
shift || true
command -v ddsperf >/dev/null || launch_scripts/apt_install.sh cyclonedds-tools
cargo build --release --quiet --bins
exec target/release/bench run -o "$OUT" "$@"
