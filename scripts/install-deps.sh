#!/usr/bin/env bash
# Idempotent install of the Debian packages this project needs.
# Checks what is present and installs only what is missing.
# With --fuzz, also clang with libFuzzer and the sanitizer runtimes (libclang-rt-14-dev) and
# llvm-symbolizer (llvm-14), for scripts/fuzz.sh.
set -euo pipefail

packages=(
  build-essential cmake ccache
  libeigen3-dev
  libboost-dev libboost-program-options-dev
  zlib1g-dev
  nlohmann-json3-dev
  catch2
  gnuplot-nox
  openmpi-bin libopenmpi-dev libboost-mpi-dev libboost-serialization-dev
  pybind11-dev python3-dev python3-numpy python3-pytest
)
if [ "${1:-}" = "--fuzz" ]; then
  packages+=(clang libclang-rt-14-dev llvm-14)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
