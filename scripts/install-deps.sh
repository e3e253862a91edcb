#!/usr/bin/env bash
# Installs radbake's build and test dependencies from Debian 12's packages.
# Idempotent: when every package is already installed it returns without touching apt.
# --fuzz adds clang and libFuzzer for scripts/fuzz.sh (the normal build does not need them).
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config
  libembree-dev libopenmesh-dev libcgal-dev libopenexr-dev libimath-dev libvtk9-dev
  libeigen3-dev libtbb-dev libcli11-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev libstb-dev
  libtinygltf-dev
  zlib1g-dev
  xvfb xauth clang-format
)
if [ "${1:-}" = --fuzz ]; then
  packages+=(clang-14 libfuzzer-14-dev libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages (${missing[*]}); run as root or install them" >&2
  exit 2
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
