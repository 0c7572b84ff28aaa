#!/usr/bin/env bash
# Everything the tests need on a fresh machine, then the whole suite:
#  - a Python venv with the independent references: rosbags (re-checks the CDR fixtures,
#    reads our bags) and mcap + mcap-ros2-support (reads our bags from their schemas),
#  - the release binaries the integration tests spawn,
#  - cargo test (unit, golden, integration; realtime tests serialised in their own binary).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${BALANCE_VENV:-.venv}
if [[ ! -x $VENV/bin/python ]]; then
  python3 -m venv "$VENV"
fi
"$VENV/bin/pip" install --quiet --disable-pip-version-check rosbags==0.11.9 numpy mcap==1.6.0 mcap-ros2-support==0.6.0
# The committed CDR fixtures must be what the independent implementation writes today.
"$VENV/bin/python" msgs/fixtures/make_fixtures.py --check
cargo build --release --workspace --bins
cargo test --release --workspace
