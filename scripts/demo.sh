#!/usr/bin/env bash
# strapcal's main job (README "Quick start", line 1). Installs what it needs, builds the host
# preset, then runs the chain that exists: encode a parameter set to the binary image and decode
# it back, printing both.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh build
cmake --preset host >/dev/null
cmake --build --preset host -j"$(nproc)" >/dev/null
tool=build/host/host/strapcal
out=${SC_DEMO_OUT:-out/demo}
mkdir -p "$out"
echo "== parameter set (JSON)"
cat tests/data/params_example.json
"$tool" image encode tests/data/params_example.json -o "$out/params.bin"
echo "== image bytes"
od -A d -t x1 "$out/params.bin" | head -20
echo "== decoded back"
"$tool" image decode "$out/params.bin"
