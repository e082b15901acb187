#!/usr/bin/env bash
# The main job on data the project generates: the paper's banana and apple
# (a bent, tapered capsule and a dimpled sphere), each in a random pose, and a
# second, straighter banana. shapesim compares banana with banana and banana
# with apple, writing what shows why into out/demo/<pair>/ (aligned surfaces
# with deviation maps, distance fields, histograms as CSV and PNG, a picture,
# report.json), and prints the scores.
set -euo pipefail
shapesim="${1:?usage: demo.sh path/to/shapesim}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$here/out/demo"
mkdir -p "$out"

"$shapesim" generate banana --radius 0.3 --length 2.0 --bend 1.4 --taper 0.5 \
  --random-pose 7 -o "$out/banana.vtp" -q
"$shapesim" generate banana --radius 0.3 --length 2.0 --bend 0.9 --taper 0.4 \
  --random-pose 8 -o "$out/banana_straighter.vtp" -q
"$shapesim" generate apple --radius 1.0 --dimple 0.25 --random-pose 11 -o "$out/apple.vtp" -q

echo "== shapesim props $out/banana.vtp --json" >&2
"$shapesim" props "$out/banana.vtp" --json

for pair in "banana_straighter banana" "apple banana"; do
  set -- $pair
  echo "== shapesim compare $1.vtp $2.vtp --out $out/$1_vs_$2 --json" >&2
  "$shapesim" compare "$out/$1.vtp" "$out/$2.vtp" --out "$out/$1_vs_$2" --json
done
echo "== pictures: $out/*_vs_*/histograms.png and compare.png; open the .vtp/.vti files in ParaView" >&2
