#!/usr/bin/env bash
# Installs the Debian packages the project builds and tests with, when any is missing.
# Sourced by run-demo and run-tests; safe to run again (it installs nothing when all are there).
set -euo pipefail

IRL_PACKAGES=(
  cmake make g++ pkg-config
  clang libclang-rt-14-dev
  googletest libgtest-dev libbenchmark-dev
  libeigen3-dev libceres-dev libbullet-dev nlohmann-json3-dev libcli11-dev
  g++-aarch64-linux-gnu qemu-user
  gcc-arm-none-eabi binutils-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib
  qemu-system-arm
  python3 python3-matplotlib python3-scipy
  valgrind
)

irl_missing_packages() {
  local p
  for p in "${IRL_PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
      printf '%s\n' "$p"
    fi
  done
}

irl_install_packages() {
  local missing
  mapfile -t missing < <(irl_missing_packages)
  if ((${#missing[@]} == 0)); then
    return 0
  fi
  echo "installing: ${missing[*]}" >&2
  local sudo=()
  if [ "$(id -u)" != 0 ]; then sudo=(sudo); fi
  "${sudo[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
}
