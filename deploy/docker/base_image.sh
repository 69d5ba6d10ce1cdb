#!/usr/bin/env bash
# Makes the local image debian:12 (Debian bookworm, minbase) with debootstrap, for machines
# that reach a Debian mirror but no image registry. Does nothing when debian:12 exists.
#   deploy/docker/base_image.sh [MIRROR]   (default: the first deb.debian.org-style mirror
#                                           apt uses here, else http://deb.debian.org/debian)
set -euo pipefail
DOCKER=${DOCKER:-docker}
if $DOCKER image inspect debian:12 >/dev/null 2>&1; then
  echo "base_image.sh: debian:12 present"
  exit 0
fi
mirror=${1:-}
if [[ -z "$mirror" ]]; then
  # The mirror apt already uses for bookworm's main archive (deb822 or one-line sources).
  mirror=$(grep -hs -E '^(URIs:|deb )' /etc/apt/sources.list /etc/apt/sources.list.d/* 2>/dev/null \
             | grep -oE 'https?://[^ ]*/debian/?( |$)' | head -1 | tr -d ' ' || true)
  mirror=${mirror:-http://deb.debian.org/debian}
fi
if ! command -v debootstrap >/dev/null; then
  if [[ $(id -u) -ne 0 ]]; then
    echo "base_image.sh: debootstrap missing; run as root or install it (apt-get install debootstrap)" >&2
    exit 1
  fi
  apt-get install -y -qq debootstrap >/dev/null
fi
dir=$(mktemp -d /var/tmp/camrl-debian12.XXXXXX)
trap 'rm -rf "$dir"' EXIT
echo "base_image.sh: debootstrap bookworm from $mirror"
debootstrap --variant=minbase bookworm "$dir" "$mirror" >"$dir.log" 2>&1 \
  || { echo "base_image.sh: debootstrap failed, log: $dir.log" >&2; tail -5 "$dir.log" >&2; exit 1; }
rm -f "$dir.log"
# Leave no package lists or caches in the base; the Dockerfile runs apt-get update itself.
rm -rf "$dir"/var/lib/apt/lists/* "$dir"/var/cache/apt/archives/*.deb
tar -C "$dir" -c . | $DOCKER import -c 'CMD ["/bin/bash"]' - debian:12 >/dev/null
echo "base_image.sh: made debian:12"
