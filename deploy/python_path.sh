#!/usr/bin/env bash
# Makes `import camrl` work for Debian's /usr/bin/python3 (and, when it is another build of
# the same Python minor version, for the `python3` first on PATH): a camrl.pth in its
# site-packages naming BUILD/python, where the build assembles the package (the .py files and
# the _camrl extension). Called by deploy/setup.sh after the build.
#
# Why a .pth and not a copy (`cmake --install BUILD --component python` makes one): the .pth
# survives every rebuild, so `import camrl` always loads the module of the last build, the
# same C++ as BUILD/bin/camrl, whichever way the build ran (ninja, setup.sh, test.sh); a
# copy goes stale at the first rebuild that skips the install. The price: the build tree
# must stay where it is, and the last clone to run setup.sh is the one Python imports (each
# setup.sh re-points it).
#
#   deploy/python_path.sh [BUILD_DIR]     (default build)
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${1:-${CAMRL_BUILD_DIR:-build}}
pkg_dir="$BUILD_DIR/python"
if ! ls "$pkg_dir"/camrl/_camrl*.so >/dev/null 2>&1; then
  echo "setup.sh: the Python module was not built (pybind11-dev / python3-dev missing?); no camrl.pth"
  exit 0
fi
pkg_dir=$(cd "$pkg_dir" && pwd)

# write_pth PYTHON: puts camrl.pth into PYTHON's first site-packages directory.
write_pth() {
  local py=$1 site
  site=$("$py" -c 'import site; print(site.getsitepackages()[0])')
  if mkdir -p "$site" 2>/dev/null && printf '%s\n' "$pkg_dir" > "$site/camrl.pth" 2>/dev/null; then
    echo "setup.sh: $site/camrl.pth -> $pkg_dir"
  else
    echo "setup.sh: cannot write $site/camrl.pth (not root?): use PYTHONPATH=$pkg_dir"
    return 1
  fi
}

if [[ -x /usr/bin/python3 ]]; then
  if write_pth /usr/bin/python3; then
    if (cd / && /usr/bin/python3 -c 'import camrl, numpy') 2>/dev/null; then
      echo "setup.sh: /usr/bin/python3 -c 'import camrl' works ($(/usr/bin/python3 -c 'import sys; print(sys.version.split()[0])'))"
    else
      echo "setup.sh: /usr/bin/python3 cannot import camrl:" >&2
      (cd / && /usr/bin/python3 -c 'import camrl, numpy') >&2 || true
      exit 1
    fi
  fi
fi

# The python3 first on PATH, when it is another interpreter (e.g. a pyenv build).
if other=$(command -v python3) && [[ -n "$other" ]]; then
  real=$(python3 -c 'import sys; print(sys.executable)' 2>/dev/null || true)
  if [[ -n "$real" && "$real" != /usr/bin/python3* && "$real" != /bin/python3* ]]; then
    mine=$(/usr/bin/python3 -c 'import sys; print("%d.%d" % sys.version_info[:2])')
    theirs=$(python3 -c 'import sys; print("%d.%d" % sys.version_info[:2])')
    if [[ "$mine" == "$theirs" ]]; then
      if write_pth python3; then
        if python3 -c 'import numpy' 2>/dev/null; then
          echo "setup.sh: python3 on PATH ($real) imports camrl too"
        else
          echo "setup.sh: python3 on PATH ($real) imports camrl, but has no numpy, which observations need: use /usr/bin/python3 (it has numpy, pytest, torch)"
        fi
      fi
    else
      echo "setup.sh: python3 on PATH is $real (Python $theirs); camrl is built for /usr/bin/python3 (Python $mine): use /usr/bin/python3"
    fi
  fi
fi
