#!/bin/bash
# Runs representative shapesim commands with two binaries (OLD, NEW) and
# diffs everything the user sees: exit code, stdout (JSON without timings),
# stderr (seconds masked) and every file written (bytes). Usage:
#   Scripts/diff-command-outputs.sh OLD_SHAPESIM NEW_SHAPESIM [DATA] [GROUP...]
# GROUP: matrix compare sdf align mpi (default: all). Prints one line per case
# and exits 1 when any case differs.
set -u
OLD=$(readlink -f "$1"); NEW=$(readlink -f "$2"); DATA=$(readlink -f "${3:-../shared/data}")
shift $(( $# < 3 ? $# : 3 ))
GROUPS_WANTED="${*:-matrix compare sdf align mpi}"
WORK=$(mktemp -d); trap 'rm -rf "$WORK"' EXIT
M=$DATA/meshes; B=$DATA/bones
failures=0

normalise_json() {
  /usr/bin/python3 -c '
import json, re, sys
text = sys.stdin.read()
def strip(o):
    if isinstance(o, dict):
        return {k: strip(v) for k, v in o.items() if k not in ("timings", "seconds")}
    if isinstance(o, list):
        return [strip(v) for v in o]
    return o
try:
    print(json.dumps(strip(json.loads(text)), indent=1, sort_keys=False))
except Exception:
    sys.stdout.write(text)'
}

# run NAME PREFIX ARGS...: PREFIX is "" or an mpirun command line.
run() {
  local name=$1 prefix=$2; shift 2
  for side in old new; do
    local exe=$OLD; [ $side = new ] && exe=$NEW
    local dir=$WORK/$name/$side; mkdir -p "$dir"
    (cd "$dir" && timeout 600 $prefix "$exe" "$@" >../$side.out 2>../$side.err; echo $? >../$side.rc)
    sed -E -e 's/[0-9]+(\.[0-9]+)?(e-?[0-9]+)? s\b/X s/g' -e 's/Process name: .*/Process name: (masked)/' -e 's/^\[[a-z0-9]+:[0-9]+\]/[host:pid]/' "$WORK/$name/$side.err" > "$WORK/$name/$side.err.n"
    normalise_json < "$WORK/$name/$side.out" > "$WORK/$name/$side.out.n"
  done
  local d=$WORK/$name verdict=same
  cmp -s $d/old.rc $d/new.rc || verdict="exit $(cat $d/old.rc) vs $(cat $d/new.rc)"
  cmp -s $d/old.out.n $d/new.out.n || verdict="$verdict; stdout differs"
  cmp -s $d/old.err.n $d/new.err.n || verdict="$verdict; stderr differs"
  diff -r -q $d/old $d/new >/dev/null || verdict="$verdict; files differ: $(diff -r -q $d/old $d/new | head -3 | tr '\n' ' ')"
  [ "$verdict" = same ] || { failures=$((failures + 1)); diff $d/old.out.n $d/new.out.n | head -10; diff $d/old.err.n $d/new.err.n | head -10; }
  printf '%-28s exit %s  %s\n' "$name" "$(cat $d/new.rc)" "$verdict"
}

JIA=$(ls $B/JIA_MRI/*.ply | head -8)
TWO="$(ls $B/JIA_MRI/*.ply | head -6) $(ls $B/TLEM2_MRI/*.ply | head -6)" # with misses
MPI="mpirun --allow-run-as-root --oversubscribe -np 2"
printf 'file,class\nnot_there.stl,none\n' > $WORK/nolabels.csv
for group in $GROUPS_WANTED; do
  case $group in
  matrix)
    run matrix-csv "" matrix $M/cube.OBJ $M/box.obj $M/cylinder.stl $M/capsule.obj -o m.csv --resolution 12
    run matrix-json "" matrix $M/cube.OBJ $M/box.obj $M/cylinder.stl --json --resolution 12 --refine none
    run matrix-labels "" matrix $JIA --labels $B/labels.csv --group 0.35 -o m.csv --resolution 12
    run matrix-labels-json "" matrix $JIA --labels $B/labels.csv --label-by class,side --unseen-by subject --json --resolution 12 --png p.png
    run matrix-misses-json "" matrix $TWO --labels $B/labels.csv --label-by class,side --json --resolution 8 -o m.csv
    run matrix-misses-text "" matrix $TWO --labels $B/labels.csv --label-by class,side --unseen-by subject --group 0.5 --resolution 8 -o m.csv
    run matrix-bad "" matrix $M/cube.OBJ $M/plane.ply $M/box.obj --resolution 12
    run matrix-skip-bad "" matrix $M/cube.OBJ $M/plane.ply $M/box.obj $M/empty.obj $M/cylinder.stl --skip-bad --json --resolution 12 -o m.csv
    run matrix-too-few "" matrix $M/cube.OBJ $M/plane.ply --skip-bad --resolution 12
    run matrix-no-label "" matrix $JIA $M/box.obj --labels $B/labels.csv --resolution 12
    run matrix-no-label-skip "" matrix $JIA $M/plane.ply --labels $B/labels.csv --skip-bad --json --resolution 12
    run matrix-bad-labels "" matrix $M/cube.OBJ $M/box.obj --labels $WORK/nope.csv --resolution 12
    run matrix-usage "" matrix $M/cube.OBJ --resolution 12
    run matrix-folder "" matrix $B/JIA_MRI --resolution 8 --json --pose-criterion nve --allow-reflection
    ;;
  compare)
    run compare-text "" compare $M/cube.OBJ $M/box.obj --resolution 32
    run compare-json "" compare $B/JIA_MRI/femur_l.ply $B/JIA_MRI/femur_r.ply --resolution 32 --allow-reflection --json
    run compare-out "" compare $B/JIA_MRI/patella_l.ply $B/JIA_MRI/patella_r.ply --resolution 32 --out out --json
    run compare-zbuffer "" compare $M/cube.OBJ $M/cylinder.stl --resolution 32 --backend zbuffer --gl osmesa --json
    run compare-bad "" compare $M/cube.OBJ $M/plane.ply --resolution 32
    run compare-missing "" compare $M/cube.OBJ $M/nothere.stl
    run compare-out-exists "" compare $M/cube.OBJ $M/box.obj --out $M
    ;;
  sdf)
    run sdf-default "" sdf $M/cube.OBJ -o f.vti --resolution 24 --json
    run sdf-canonical "" sdf $B/JIA_MRI/talus_l.ply -o f.vti --resolution 24 --canonical --json
    run sdf-zbuffer "" sdf $M/cylinder.stl -o f.vti --resolution 24 --backend zbuffer --gl osmesa --json
    run sdf-text "" sdf $M/box.obj -o f.vti --resolution 24
    run sdf-bad "" sdf $M/plane.ply -o f.vti
    run sdf-ext "" sdf $M/box.obj -o f.vtk
    ;;
  align)
    run align-text "" align $B/JIA_MRI/femur_l.ply $B/JIA_MRI/femur_r.ply --resolution 24
    run align-json "" align $B/JIA_MRI/femur_l.ply $B/JIA_MRI/femur_r.ply --resolution 24 --allow-reflection --json -o a.vtp
    run align-bad-b "" align $M/cube.OBJ $M/plane.ply
    run align-bad-a "" align $M/empty.obj $M/cube.OBJ
    ;;
  mpi)
    run mpi-matrix-labels "$MPI" matrix $TWO --labels $B/labels.csv --label-by class,side --group 0.35 -o m.csv --json --resolution 8
    run mpi-matrix-skip-bad "$MPI" matrix $M/cube.OBJ $M/plane.ply $M/box.obj $M/cylinder.stl --skip-bad --json --resolution 12 -o m.csv
    run mpi-matrix-bad "$MPI" matrix $M/cube.OBJ $M/box.obj $M/plane.ply --resolution 12
    run mpi-matrix-no-label "$MPI" matrix $JIA $M/box.obj --labels $B/labels.csv --resolution 12
    ;;
  esac
done
echo "$failures case(s) differ"
[ $failures = 0 ]
