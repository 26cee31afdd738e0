#!/usr/bin/env bash
# Installs every build, test and plot dependency from Debian packages, only those missing.
# Safe to run again: it does nothing when all packages are present.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libboost-dev libspdlog-dev libfmt-dev libcli11-dev libsodium-dev
  libmujoco-dev libtomlplusplus-dev nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev
  libzstd-dev zlib1g-dev
  clang libclang-rt-dev clang-format
  python3 python3-matplotlib python3-cryptography python3-nacl python3-evdev python3-websocket python3-pil
  python3-distributed chromium
  iproute2 time dpkg-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
else
  echo "install_deps: installing ${missing[*]}"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The reference tools the tests check the project's own code against (tools/node: MCAP's reader
# @mcap/core and the pure-JS zstd it decompresses chunks with; the Foxglove WebSocket protocol's
# client @foxglove/ws-protocol and the `ws` WebSocket it runs on under Node), at the versions
# package-lock.json pins. Nothing here is used at build time.
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if command -v npm >/dev/null && { [ ! -d "$here/tools/node/node_modules/@mcap/core" ] ||
  [ ! -d "$here/tools/node/node_modules/@foxglove/ws-protocol" ] || [ ! -d "$here/tools/node/node_modules/ws" ]; }; then
  echo "install_deps: npm ci in tools/node"
  (cd "$here/tools/node" && npm ci --no-audit --no-fund --silent)
fi
