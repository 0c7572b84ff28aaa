#!/usr/bin/env bash
# What building the workspace needs beyond Rust: OpenSSL's headers and pkg-config, for the
# DDS Security plugins (rustdds's `security` feature links OpenSSL through openssl-sys;
# docs/security.md). Installs Debian's libssl-dev and pkg-config when they are missing.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v pkg-config >/dev/null || ! pkg-config --exists openssl; then
  launch_scripts/apt_install.sh libssl-dev pkg-config
fi
