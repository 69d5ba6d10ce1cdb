#!/usr/bin/env bash
# ONNX's own checker (python3-onnx, full_check: the schema of every operator and shape
# inference) on exported models: the fixture's random networks and two checkpoints exported
# through bin/camrl. Exit 77 (ctest SKIP_RETURN_CODE) when python3-onnx is absent.
#   onnx_checker_test.sh FIXTURE_BIN CAMRL_BIN DDPG_CKPT OUT_DIR
set -euo pipefail
fixture=$1 camrl=$2 ddpg_ckpt=$3 out=$4
py=/usr/bin/python3
if ! "$py" -c "import onnx" 2>/dev/null; then
  echo "SKIP: $py has no onnx module (Debian package python3-onnx)"
  exit 77
fi
rm -rf "$out"
mkdir -p "$out"
"$fixture" "$out"
"$camrl" export --checkpoint "$out/dqn.ckpt" --out "$out/dqn_cli.onnx" >/dev/null
"$camrl" export --checkpoint "$ddpg_ckpt" --out "$out/ddpg_cli.onnx" >/dev/null
checked=0
for f in "$out"/*.onnx; do
  "$py" -c "import onnx,sys; onnx.checker.check_model(onnx.load(sys.argv[1]), full_check=True)" "$f"
  echo "onnx.checker (full_check) accepts $(basename "$f")"
  checked=$((checked + 1))
done
[[ $checked -eq 6 ]] || { echo "expected 6 models, checked $checked"; exit 1; }
