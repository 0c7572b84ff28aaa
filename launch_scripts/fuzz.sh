#!/usr/bin/env bash
# Fuzzes every message decode + validate path (fuzz/: one cargo-fuzz target per type a
# node reads) for SECONDS each (default 20), starting from the committed seed corpus.
#
#   launch_scripts/fuzz.sh [SECONDS] [TARGET ...]
#
# Needs the nightly toolchain (libFuzzer's instrumentation) and cargo-fuzz, which it
# installs (cargo install --locked) when missing. Without nightly it says so and exits 0:
# the corpus and every past crash input are still replayed on stable by
# msgs/tests/fuzz_corpus.rs in the test command.
# A crash or hang is a failure (exit 1): libFuzzer's input is left in
# fuzz/artifacts/<target>/; copy it to fuzz/regressions/<target>/ once fixed, so that it
# is replayed from then on.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
SECONDS_EACH=${1:-20}
shift || true
if ! rustup run nightly rustc --version >/dev/null 2>&1; then
  echo "fuzz.sh: no nightly toolchain (rustup toolchain install nightly): fuzzing skipped; the corpus is replayed by cargo test"
  exit 0
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
  if ! cargo install cargo-fuzz --locked --quiet; then
    echo "fuzz.sh: cargo-fuzz could not be installed (crates.io unreachable?): fuzzing skipped; the corpus is replayed by cargo test"
    exit 0
  fi
fi
cd "$ROOT/fuzz"
TARGETS=("$@")
if ((${#TARGETS[@]} == 0)); then
  mapfile -t TARGETS < <(cargo +nightly fuzz list)
fi
failed=()
for t in "${TARGETS[@]}"; do
  # A scratch copy of the corpus: what the fuzzer finds interesting stays out of git.
  work=$(mktemp -d)
  cp "corpus/$t"/* "$work/"
  echo "fuzz.sh: $t for ${SECONDS_EACH} s"
  if ! cargo +nightly fuzz run "$t" "$work" -- -max_total_time="$SECONDS_EACH" -rss_limit_mb=4096 -timeout=10 2>"$work.log"; then
    tail -n 30 "$work.log"
    failed+=("$t")
  else
    grep -E '^Done|#[0-9]+.*DONE' "$work.log" | tail -n 1 || true
  fi
  rm -rf "$work" "$work.log"
done
if ((${#failed[@]})); then
  echo "fuzz.sh: crashes in: ${failed[*]} (inputs in fuzz/artifacts/)"
  exit 1
fi
echo "fuzz.sh: ${#TARGETS[@]} targets, ${SECONDS_EACH} s each, no crash"
