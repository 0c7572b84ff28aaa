#!/usr/bin/env bash
# Builds tests/fastdds_peer (a secured Fast DDS participant, the other vendor in the DDS
# Security interop tests) against Debian's libfastrtps 2.9, into target/fastdds_peer/;
# installs libfastrtps-dev and cmake when missing. Skips the build when it is up to date.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ! -f /usr/include/fastdds/dds/domain/DomainParticipant.hpp ]]; then
  launch_scripts/apt_install.sh libfastrtps-dev
fi
command -v cmake >/dev/null || launch_scripts/apt_install.sh cmake
mkdir -p target/fastdds_peer
cmake -S tests/fastdds_peer -B target/fastdds_peer -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build target/fastdds_peer --parallel 2 >/dev/null
echo "fastdds_peer.sh: target/fastdds_peer/fastdds_peer built"
