#!/usr/bin/env bash
# Installs the Debian 12 packages PROPS twin builds and tests with. Idempotent: a package that is
# already installed is left as it is, and nothing is downloaded when all are present.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libompl-dev
  liburdfdom-dev liburdfdom-headers-dev libconsole-bridge-dev libtinyxml2-dev
  libbullet-dev libbullet-extras-dev libpng-dev zlib1g-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libsqlite3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  liborocos-kdl-dev libkdl-parser-dev
  libocct-foundation-dev libocct-modeling-data-dev libocct-modeling-algorithms-dev
  libocct-data-exchange-dev libocct-ocaf-dev libocct-visualization-dev libtbb-dev
  libegl-dev libopengl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri ffmpeg chromium
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup-debian: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "setup-debian: installing ${missing[*]}"
$sudo env DEBIAN_FRONTEND=noninteractive apt-get update -q
$sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
