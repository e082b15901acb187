#!/usr/bin/env bash
# The main job on data the project generates: the paper's banana and apple
# (a bent, tapered capsule and a dimpled sphere), each in a random pose, and a
# second, straighter banana. shapesim compares banana with banana and banana
# with apple, writing what shows why into out/demo/<pair>/ (aligned surfaces
# with deviation maps, distance fields, histograms as CSV and PNG, a picture,
# report.json), and prints the scores. Then a small collection (bananas, apples,
# boxes and tori of several proportions, in random poses) is indexed, searched
# and compared all against all, with the groups the scores form, into
# out/demo/collection/.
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

# The collection work: index, search, all-pairs matrix with labels and groups.
coll="$out/collection"
rm -rf "$coll"
mkdir -p "$coll/shapes"
echo "file,class" > "$coll/shapes/labels.csv"
seed=100
add() { # class name generate-arguments...
  local class=$1 name=$2
  shift 2
  seed=$((seed + 1))
  "$shapesim" generate "$@" --random-pose $seed -o "$coll/shapes/$name.vtp" -q
  echo "$name.vtp,$class" >> "$coll/shapes/labels.csv"
}
for bend in 0.8 1.2 1.6; do add banana "banana_bend$bend" banana --radius 0.3 --length 2 --bend $bend; done
for dimple in 0.1 0.2 0.3; do add apple "apple_dimple$dimple" apple --dimple $dimple; done
for thick in 0.4 0.5; do add box "box_$thick" box --size 1 0.7 $thick; done
for tube in 0.25 0.35; do add torus "torus_tube$tube" torus --radius $tube --length 1; done
echo "== shapesim index $coll/shapes -o $coll/shapes.db --json" >&2
"$shapesim" index "$coll/shapes" -o "$coll/shapes.db" --json
echo "== shapesim search $coll/shapes/banana_bend1.2.vtp --index $coll/shapes.db -k 5 --out $coll/search --json" >&2
"$shapesim" search "$coll/shapes/banana_bend1.2.vtp" --index "$coll/shapes.db" -k 5 --out "$coll/search" --json
echo "== shapesim matrix --index $coll/shapes.db --labels $coll/shapes/labels.csv --group 8 -o $coll/matrix.csv" >&2
"$shapesim" matrix --index "$coll/shapes.db" --labels "$coll/shapes/labels.csv" --group 8 \
  -o "$coll/matrix.csv"
echo "== pictures: $coll/search/results.png and $coll/matrix.png" >&2
