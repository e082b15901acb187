#!/usr/bin/env bash
# The main job on data the project generates: the paper's banana and apple
# (a bent, tapered capsule and a dimpled sphere), each in a random pose, then
# their validated mass properties. Outputs go to out/demo/.
set -euo pipefail
shapesim="${1:?usage: demo.sh path/to/shapesim}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$here/out/demo"
mkdir -p "$out"

"$shapesim" generate banana --radius 0.3 --length 2.0 --bend 1.4 --taper 0.5 \
  --random-pose 7 -o "$out/banana.vtp"
"$shapesim" generate apple --radius 1.0 --dimple 0.25 --random-pose 11 -o "$out/apple.vtp"

for shape in banana apple; do
  echo "== shapesim props $out/$shape.vtp --json" >&2
  "$shapesim" props "$out/$shape.vtp" --json
done
