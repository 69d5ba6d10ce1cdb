#!/usr/bin/env bash
# The test command: set-up (packages + build), then every test under ctest.
#   deploy/test.sh [extra ctest args]
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
BUILD_DIR=${CAMRL_BUILD_DIR:-build}
cd "$BUILD_DIR"
ctest --output-on-failure --timeout 600 -j "$(nproc)" "$@"
