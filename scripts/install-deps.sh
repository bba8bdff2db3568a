#!/usr/bin/env bash
# Installs the Debian 12 packages hosmo needs, only those that are missing.
# Runs apt-get as root (or through sudo when not root).
set -euo pipefail
packages=(build-essential cmake ninja-build pkg-config
          libeigen3-dev libyaml-cpp-dev libcli11-dev
          libceres-dev libgoogle-glog-dev libsuitesparse-dev libnlopt-cxx-dev
          libgtest-dev libgmock-dev libbenchmark-dev libssl-dev gnuplot-nox
          liburdfdom-dev libconsole-bridge-dev  # URDF robot descriptions (the robot-file loader)
          liborocos-kdl-dev  # KDL: test oracle of the spatial chain only
          libopenmpi-dev openmpi-bin  # MPI: tune and campaign under mpirun (docs/campaigns.md)
          git  # scripts/docs-test.sh runs the docs in a fresh clone
          procps  # pkill: tests/campaign.sh kills a running campaign
          python3  # scripts/tune-comparison.sh, decision-comparison.sh (the main job's tables)
          clang libclang-rt-14-dev)  # clang: the libFuzzer targets (scripts/fuzz.sh)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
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
