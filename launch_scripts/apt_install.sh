#!/usr/bin/env bash
# Installs Debian packages for the test command (a font, cmake), refreshing the package
# lists only when the first try fails (a fresh machine has none): apt_install.sh PKG...
set -euo pipefail
SUDO=$([[ $(id -u) == 0 ]] || echo sudo)
$SUDO apt-get install -y -q "$@" >/dev/null || { $SUDO apt-get update -q >/dev/null && $SUDO apt-get install -y -q "$@" >/dev/null; }
