#!/usr/bin/env bash
# Installs every Debian 12 package fgnmpc needs. Idempotent: runs apt-get only for what is missing,
# and apt-get update only when something is missing. Uses sudo when not root.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libfcl-dev libccd-dev
  libprotobuf-dev protobuf-compiler
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  python3-matplotlib python3-protobuf
  cyclonedds-dev cyclonedds-tools libfastrtps-dev libfastcdr-dev fastddsgen tshark iproute2 openssl
  docker-compose clang-format
)
# The container engine of the container tests (tests/containers), unless FG_SETUP_CONTAINER_ENGINE=0
# (docker/Dockerfile's build stage): runc, not crun, whose Debian 12 build fails on a cgroup-v1 host
# (deploy/podman/containers.conf).
if [ "${FG_SETUP_CONTAINER_ENGINE:-1}" != 0 ]; then
  packages+=(podman podman-compose runc catatonit netavark aardvark-dns debootstrap)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present" >&2
  exit 0
fi

as_root=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: not root and no sudo; install: ${missing[*]}" >&2; exit 1; }
  as_root=(sudo)
fi
echo "setup: installing ${missing[*]}" >&2
"${as_root[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
