#!/usr/bin/env bash
# Everything the tests need on a fresh machine, then the whole suite:
#  - a Python venv with the independent references: rosbags (re-checks the CDR fixtures,
#    reads our bags), mcap + mcap-ros2-support (reads our bags from their schemas) and
#    cyclonedds (an independent DDS peer, the C library of rmw_cyclonedds) and catkin_pkg
#    (the package.xml parser colcon uses), Pinocchio (pin) for the kinematics fixtures and
#    the floating-base state oracle, MuJoCo for the simulator's dynamics fixtures and
#    SciPy's Riccati solver for the gain-design fixtures,
#  - a TrueType font for the report figures (Debian's fonts-dejavu-core when none is found),
#  - the release binaries the integration tests spawn,
#  - cargo test (unit, golden, integration; realtime tests serialised in their own binary).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${BALANCE_VENV:-.venv}
if [[ ! -x $VENV/bin/python ]]; then
  python3 -m venv "$VENV"
fi
"$VENV/bin/pip" install --quiet --disable-pip-version-check rosbags==0.11.9 numpy mcap==1.6.0 mcap-ros2-support==0.6.0 cyclonedds==11.0.1 catkin_pkg==1.1.1 pin==4.1.0 mujoco==4.0.1 scipy==1.17.1
# The committed CDR fixtures must be what the independent implementation writes today,
# the kinematics fixtures what Pinocchio computes, the dynamics ones what MuJoCo does,
# the LQR ones what SciPy does.
"$VENV/bin/python" msgs/fixtures/make_fixtures.py --check
"$VENV/bin/python" nodes/robot_model/fixtures/make_fixtures.py --check
"$VENV/bin/python" nodes/multibody_sim/fixtures/make_mujoco_fixtures.py --check
"$VENV/bin/python" nodes/balance_core/fixtures/make_lqr_fixtures.py --check
if [[ -z ${BALANCE_FONT:-} && ! -f /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ]]; then
  SUDO=$([[ $(id -u) == 0 ]] || echo sudo)
  $SUDO apt-get install -y -q fonts-dejavu-core >/dev/null || { $SUDO apt-get update -q >/dev/null && $SUDO apt-get install -y -q fonts-dejavu-core >/dev/null; }
fi
cargo build --release --workspace --bins
cargo test --release --workspace
