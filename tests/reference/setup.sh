#!/bin/sh
# Installs what tests/reference/ddpg_reference.py needs (Debian 12 packages), as root.
set -eu
missing=""
/usr/bin/python3 -c 'import torch' 2>/dev/null || missing="$missing python3-torch"
/usr/bin/python3 -c 'import cv2' 2>/dev/null || missing="$missing python3-opencv"
if [ -n "$missing" ]; then
  apt-get update
  # shellcheck disable=SC2086
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $missing
fi
/usr/bin/python3 -c 'import torch, cv2; print("torch", torch.__version__, "opencv", cv2.__version__)'
