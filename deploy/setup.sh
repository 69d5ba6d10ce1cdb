#!/usr/bin/env bash
# Installs every Debian package camrl needs (when missing) and builds an optimised
# Release into build/ (build/bin/camrl). Idempotent: with everything present it only
# runs an incremental build.
#
#   deploy/setup.sh              install what is missing, configure, build
#   CAMRL_PORTABLE=1 deploy/setup.sh   build for a generic x86-64 CPU (no -march=native)
#   CAMRL_BUILD_DIR=dir deploy/setup.sh  build somewhere else than build/
#   CAMRL_BINARY_ONLY=1 deploy/setup.sh  only what bin/camrl needs: no tests, no Python
#                                        module, no fuzz or test tools (the container image)
#   CAMRL_VIDEO=0 CAMRL_BINARY_ONLY=1 deploy/setup.sh  and without video files (no OpenCV
#                                        videoio, no FFmpeg: the container image)
#   CAMRL_PACKAGES_ONLY=1 deploy/setup.sh  install the packages, build nothing
set -euo pipefail
cd "$(dirname "$0")/.."

# What building bin/camrl needs.
PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  cyclonedds-dev
  cyclonedds-tools            # idlc, which generates the DDS types; ddsperf for bench transport
  libeigen3-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev libopencv-videoio-dev
  libopencv-dnn-dev           # agent onnx: exported models run by OpenCV DNN
  libjpeg62-turbo-dev libpng-dev  # picture files (common/image)
  protobuf-compiler libprotobuf-dev
  libcli11-dev nlohmann-json3-dev
)
# What the tests, the Python module and the scripts beside them need as well.
if [[ "${CAMRL_BINARY_ONLY:-0}" != 1 ]]; then
  PACKAGES+=(
    libgtest-dev libgmock-dev
    iproute2 openssl procps
    qemu-user                   # isa_dispatch_test: the kernels on CPUs without AVX / AVX-512
    python3                     # deploy/soak.sh report
    python3-onnx                # onnx_checker_test: ONNX's own checker on exported models
    clang libclang-rt-14-dev
    # The Python module (tools/python) and its tests; python3-torch for examples/torch_dqn.py
    # (about 390 MB installed with its ~95 dependencies on a fresh machine, 86 MB to download).
    pybind11-dev python3-dev python3-numpy python3-pytest python3-torch
  )
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  if [[ $(id -u) -ne 0 ]]; then
    echo "setup.sh: missing packages: ${missing[*]}; run as root (or install them) first" >&2
    exit 1
  fi
  echo "setup.sh: installing ${#missing[@]} package(s): ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "setup.sh: all ${#PACKAGES[@]} packages present"
fi
[[ "${CAMRL_PACKAGES_ONLY:-0}" == 1 ]] && exit 0

BUILD_DIR=${CAMRL_BUILD_DIR:-build}
PORTABLE=OFF
[[ "${CAMRL_PORTABLE:-0}" == 1 ]] && PORTABLE=ON
CONFIGURE=(-DCAMRL_PORTABLE=$PORTABLE)
TARGETS=()
if [[ "${CAMRL_BINARY_ONLY:-0}" == 1 ]]; then
  CONFIGURE+=(-DCAMRL_BUILD_TESTS=OFF -DCAMRL_PYTHON=OFF)
  TARGETS=(--target camrl)
fi
if [[ "${CAMRL_VIDEO:-1}" == 0 ]]; then
  if [[ "${CAMRL_BINARY_ONLY:-0}" != 1 ]]; then
    echo "setup.sh: CAMRL_VIDEO=0 builds bin/camrl alone: set CAMRL_BINARY_ONLY=1 too" >&2
    exit 1
  fi
  CONFIGURE+=(-DCAMRL_VIDEO=OFF)
fi
if [[ ! -f "$BUILD_DIR/build.ninja" ]]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release "${CONFIGURE[@]}" >/dev/null
fi
jobs=$(nproc)
echo "setup.sh: building into $BUILD_DIR/ ($jobs jobs)"
cmake --build "$BUILD_DIR" -j "$jobs" "${TARGETS[@]}"
echo "setup.sh: done: $BUILD_DIR/bin/camrl"
[[ "${CAMRL_BINARY_ONLY:-0}" == 1 ]] || deploy/python_path.sh "$BUILD_DIR"
