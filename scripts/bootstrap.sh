#!/usr/bin/env bash
# Installs what a fresh Debian 12 machine lacks to build and test seabed, from
# Debian's packages only. Idempotent: quick when everything is there.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libbullet-dev libeigen3-dev liburdfdom-dev liburdfdom-tools libassimp-dev
  libcpp-httplib-dev nlohmann-json3-dev libwebsocketpp-dev libasio-dev
  liborocos-kdl-dev libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev libspdlog-dev
  python3-jsonschema
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]})); then
  echo "bootstrap: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "bootstrap: all system packages present"
fi
