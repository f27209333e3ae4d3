#!/usr/bin/env bash
# Installs, from Debian 12's archive, whatever the project needs and the machine
# lacks. Nothing else is downloaded: every dependency is a Debian package.
# Arguments name further packages a script needs (scripts/fuzz.sh: clang).
set -euo pipefail

packages=(
  cmake ninja-build g++ git
  libeigen3-dev libsundials-dev libceres-dev libnlopt-cxx-dev
  nlohmann-json3-dev libcli11-dev libgtest-dev libbenchmark-dev
  gnuplot-nox python3 python3-jsonschema
  libopenmpi-dev openmpi-bin
  libfuzzylite-dev
  liburdfdom-dev
  "$@"
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages are present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
if [[ $(id -u) -eq 0 ]]; then
  sudo=()
elif command -v sudo >/dev/null 2>&1; then
  sudo=(sudo)
else
  echo "install-deps: need root to run: apt-get install -y --no-install-recommends ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
