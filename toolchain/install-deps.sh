#!/usr/bin/env bash
# Installs the Debian 12 packages phalanx builds and tests with. Idempotent:
# packages already present are skipped, so a warm machine pays nothing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  clang clang-format clang-tidy libclang-rt-14-dev
  libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev libinih-dev
  gnuplot-nox
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib
  qemu-system-arm
  can-utils
  # The VM stage (tests/vm): a Debian kernel with vcan under qemu, an initramfs
  # of busybox, dash, iproute2 and can-utils; tshark and python3-can read its captures.
  qemu-system-x86 busybox-static dash iproute2 cpio python3 tshark python3-can
  # The hand description (URDF, issue 11) and the DDS bridge (CycloneDDS C API + idlc, issue 12).
  liburdfdom-dev cyclonedds-dev cyclonedds-tools
  # The web dashboard (issue 13): civetweb (HTTP + WebSocket); headless
  # chromium for the browser test (node and npm below).
  libcivetweb-dev chromium
)
# node and npm (the page's uPlot, the browser test's puppeteer-core, both by
# `npm ci` from lockfiles): Debian's nodejs + npm unless a node with its own
# npm is already there (NodeSource's nodejs provides and conflicts with npm).
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]})); then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "install-deps: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
