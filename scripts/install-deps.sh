#!/usr/bin/env bash
# Installs the Debian packages sfrcdem needs, only those that are missing.
set -euo pipefail
packages=(g++ cmake ninja-build libeigen3-dev libxsimd-dev nlohmann-json3-dev libxxhash-dev doctest-dev python3-matplotlib python3-vtk9)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "sfrcdem: installing Debian packages: ${missing[*]}" >&2
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
