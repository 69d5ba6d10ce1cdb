#!/usr/bin/env bash
# Prints the Debian packages that hold the shared libraries BINARY loads (ldd), one a line:
# what the runtime stage of the Dockerfile installs, so that the image carries the libraries
# and none of the -dev packages or the compiler the build stage needed.
#   deploy/docker/runtime_packages.sh build/bin/camrl
set -euo pipefail
bin=${1:?usage: runtime_packages.sh BINARY}
[[ -x "$bin" ]] || { echo "runtime_packages.sh: $bin is not an executable" >&2; exit 1; }
if ldd "$bin" | grep -q 'not found'; then
  echo "runtime_packages.sh: $bin has unresolved libraries:" >&2
  ldd "$bin" | grep 'not found' >&2
  exit 1
fi
owner() {
  # Debian 12 merges /lib into /usr/lib, but dpkg still records some files under one name
  # only: ask for the path as ldd gives it, then under the other prefix, then the real file.
  local p=$1 alt q hit
  if [[ $p == /usr/* ]]; then alt=${p#/usr}; else alt=/usr$p; fi
  for q in "$p" "$alt" "$(readlink -f "$p")"; do
    if hit=$(dpkg-query -S "$q" 2>/dev/null); then
      echo "${hit%%:*}"   # "libfoo1:amd64: /usr/lib/..." -> libfoo1
      return 0
    fi
  done
  echo "runtime_packages.sh: no package holds $p" >&2
  return 1
}
ldd "$bin" | awk '/=> \// {print $3} /^\t\/[^ ]+ \(/ {print $1}' | while read -r lib; do
  owner "$lib"
done | sort -u
