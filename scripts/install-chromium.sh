#!/usr/bin/env bash
# Installs Debian's Chromium (and a font for the page text) for the headless-browser test
# of `flexarm report` (crates/flexarm-cli/tests/cli_report.rs), unless already present.
# Debian's package on purpose: test tools that download a browser of their own fail on
# this project's machines. Idempotent; needs root (or sudo) only when it installs.
set -euo pipefail

packages=()
[ -x /usr/bin/chromium ] || packages+=(chromium)
[ -e /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf ] || packages+=(fonts-dejavu-core)

if [ "${#packages[@]}" -gt 0 ]; then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q
  $sudo apt-get install -y -q --no-install-recommends "${packages[@]}"
fi
# Debian's wrapper script may print a harmless shell warning on stderr.
echo "chromium: $(/usr/bin/chromium --version 2>/dev/null)"
