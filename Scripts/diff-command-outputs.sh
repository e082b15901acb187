#!/bin/bash
# Runs representative shapesim commands with two binaries (OLD, NEW) and
# diffs everything the user sees: exit code, stdout (JSON without timings),
# stderr (seconds masked) and every file written (bytes; VTK XML files by
# their content, PNG pictures by their pixels). Usage:
#   Scripts/diff-command-outputs.sh OLD_SHAPESIM NEW_SHAPESIM [DATA] [GROUP...]
# GROUP: matrix compare sdf align mpi index index-mpi (default: all). Prints one line per case
# and exits 1 when any case differs.
set -u
OLD=$(readlink -f "$1"); NEW=$(readlink -f "$2"); DATA=$(readlink -f "${3:-../shared/data}")
shift $(( $# < 3 ? $# : 3 ))
GROUPS_WANTED="${*:-matrix compare sdf align mpi index index-mpi}"
WORK=$(mktemp -d); trap '[ -n "${KEEP_WORK:-}" ] && echo "outputs kept in $WORK" || rm -rf "$WORK"' EXIT # KEEP_WORK=1 keeps them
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
# One JSON document, or several one after the other and lines of text (a
# sequence of commands).
decoder, at = json.JSONDecoder(), 0
while text[at:].strip():
    at += len(text[at:]) - len(text[at:].lstrip())
    try:
        if text[at] not in "{[":
            raise ValueError("text")
        document, at = decoder.raw_decode(text, at)
        print(json.dumps(strip(document), indent=1, sort_keys=False))
    except ValueError:
        end = text.find("\n", at)
        end = len(text) if end < 0 else end + 1
        sys.stdout.write(text[at:end])
        at = end'
}

# VTK XML files (.vtp, .vti) compare by what they hold, not their bytes (the
# compressor and its level may change): each is replaced by a text digest of
# its geometry, cells and every array (name, type, components, values).
normalise_vtk_xml() {
  find "$1" \( -name '*.vtp' -o -name '*.vti' \) | /usr/bin/python3 -c '
import hashlib, sys
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader, vtkXMLImageDataReader
from vtkmodules.util.numpy_support import vtk_to_numpy
def digest(array):
    if array is None:
        return "none"
    values = vtk_to_numpy(array)
    return "%s %s %d %s" % (array.GetName(), array.GetDataTypeAsString(),
        array.GetNumberOfComponents(), hashlib.sha256(values.tobytes()).hexdigest())
for path in sys.stdin.read().split("\n"):
    if not path:
        continue
    reader = vtkXMLPolyDataReader() if path.endswith(".vtp") else vtkXMLImageDataReader()
    reader.SetFileName(path)
    reader.Update()
    data = reader.GetOutput()
    lines = [data.GetClassName()]
    if path.endswith(".vti"):
        lines.append("dims %s origin %s spacing %s direction %s" % (data.GetDimensions(),
            data.GetOrigin(), data.GetSpacing(),
            [data.GetDirectionMatrix().GetElement(i // 3, i % 3) for i in range(9)]))
    else:
        lines.append("points " + digest(data.GetPoints().GetData() if data.GetPoints() else None))
        for kind in ("Verts", "Lines", "Polys", "Strips"):
            cells = getattr(data, "Get" + kind)()
            lines.append(kind + " " + digest(cells.GetOffsetsArray()) + " " +
                digest(cells.GetConnectivityArray()))
    for attributes in (data.GetPointData(), data.GetCellData(), data.GetFieldData()):
        for i in range(attributes.GetNumberOfArrays()):
            array = attributes.GetAbstractArray(i)
            if attributes.GetArray(i):
                lines.append(digest(array))
            else: # strings
                values = "\x00".join(str(array.GetVariantValue(k).ToString())
                    for k in range(array.GetNumberOfValues()))
                lines.append(array.GetName() + " " + hashlib.sha256(values.encode()).hexdigest())
    with open(path, "w") as out:
        out.write("\n".join(lines) + "\n")
'
}

# PNG pictures compare by their pixels (the zlib level of the encoder may
# change): each is replaced by its size, components and a digest of its pixels.
normalise_png() {
  find "$1" -name '*.png' | /usr/bin/python3 -c '
import hashlib, sys
from vtkmodules.vtkIOImage import vtkPNGReader
from vtkmodules.util.numpy_support import vtk_to_numpy
for path in sys.stdin.read().split("\n"):
    if not path:
        continue
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    scalars = image.GetPointData().GetScalars()
    pixels = vtk_to_numpy(scalars).tobytes() if scalars is not None else b"unreadable"
    with open(path, "w") as out:
        out.write("png %s %d %s\n" % (image.GetDimensions(),
            scalars.GetNumberOfComponents() if scalars is not None else 0,
            hashlib.sha256(pixels).hexdigest()))
'
}

# run NAME PREFIX ARGS...: PREFIX is "" or an mpirun command line.
run() {
  local name=$1 prefix=$2; shift 2
  for side in old new; do
    local exe=$OLD; [ $side = new ] && exe=$NEW
    local dir=$WORK/$name/$side; mkdir -p "$dir"
    if [ "$1" = /bin/bash ]; then
      (cd "$dir" && S=$exe MPI="$MPI" timeout 900 "$@" >../$side.out 2>../$side.err; echo $? >../$side.rc)
    else
      (cd "$dir" && timeout 600 $prefix "$exe" "$@" >../$side.out 2>../$side.err; echo $? >../$side.rc)
    fi
    sed -E -e 's/[0-9]+(\.[0-9]+)?(e-?[0-9]+)? s\b/X s/g' -e 's/Process name: .*/Process name: (masked)/' -e 's/^\[[a-z0-9]+:[0-9]+\]/[host:pid]/' "$WORK/$name/$side.err" > "$WORK/$name/$side.err.n"
    normalise_json < "$WORK/$name/$side.out" > "$WORK/$name/$side.out.n"
    normalise_vtk_xml "$dir"
    normalise_png "$dir"
    # JSON files written (search's results.json) hold timings too.
    find "$dir" -name '*.json' | while read -r json; do
      normalise_json < "$json" > "$json.n" && mv "$json.n" "$json"
    done
  done
  local d=$WORK/$name verdict=same
  cmp -s $d/old.rc $d/new.rc || verdict="exit $(cat $d/old.rc) vs $(cat $d/new.rc)"
  cmp -s $d/old.out.n $d/new.out.n || verdict="$verdict; stdout differs"
  cmp -s $d/old.err.n $d/new.err.n || verdict="$verdict; stderr differs"
  diff -r -q $d/old $d/new >/dev/null || verdict="$verdict; files differ: $(diff -r -q $d/old $d/new | head -3 | tr '\n' ' ')"
  [ "$verdict" = same ] || { failures=$((failures + 1)); diff $d/old.out.n $d/new.out.n | head -10; diff $d/old.err.n $d/new.err.n | head -10; }
  printf '%-28s exit %s  %s\n' "$name" "$(cat $d/new.rc)" "$verdict"
}

# seq NAME SCRIPT: a shell sequence run in the case's folder with $S the
# binary and $MPI the mpirun prefix (index then search, a damaged index, ...).
seq() {
  local name=$1 script=$2
  run "$name" "" /bin/bash -c "$script" seq
}

JIA=$(echo $(ls $B/JIA_MRI/*.ply | head -8)) # one line: also inside seq scripts
TWO="$(ls $B/JIA_MRI/*.ply | head -6) $(ls $B/TLEM2_MRI/*.ply | head -6)" # with misses
IDX="$M/cube.OBJ $M/box.obj $M/cylinder.stl $M/capsule.obj $B/JIA_MRI/patella_l.ply $B/JIA_MRI/patella_r.ply"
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
  index)
    Q=$B/JIA_MRI/patella_l.ply
    CORRUPT_ROW="/usr/bin/python3 -c \"import sqlite3; c = sqlite3.connect('b.db'); c.execute(\\\"UPDATE shapes SET codes = x'00' WHERE id = 2\\\"); c.commit()\""
    CORRUPT_EMBEDDING="/usr/bin/python3 -c \"import sqlite3; c = sqlite3.connect('b.db'); c.execute(\\\"UPDATE embeddings SET vector = x'00' WHERE id = 3\\\"); c.commit()\""
    seq index-incremental "\$S index $IDX -o b.db --resolution 8 --json && \$S index $IDX $M/box.obj -o b.db --json && \$S search $Q --index b.db -k 3 --json && \$S search $Q --index b.db -k 4 --exhaustive --out res && \$S matrix --index b.db --json"
    seq index-bad-file "\$S index $M/cube.OBJ $M/plane.ply -o b.db --resolution 8; echo \$?; ls"
    seq index-skip-bad "\$S index $M/cube.OBJ $M/plane.ply $M/box.obj -o b.db --resolution 8 --skip-bad --json"
    seq index-missing-file "\$S index $M/nothere.stl -o b.db --resolution 8"
    seq index-other-lattice "\$S index $M/cube.OBJ -o b.db --resolution 8 -q && \$S index $M/box.obj -o b.db --resolution 12"
    seq index-shards "\$S index $IDX -o s.db --shards 3 --resolution 8 --json && \$S search $Q --index s.db --json -k 5 && \$S index $M/box.obj -o s.db --shards 2"
    seq index-one-file-shards "\$S index $M/cube.OBJ -o b.db --resolution 8 -q && \$S index $M/box.obj -o b.db --shards 2"
    seq search-missing-index "\$S search $Q --index nothere.db"
    seq search-junk-index "echo 'not an index at all, just text' > x.db && \$S search $Q --index x.db"
    seq search-junk-verbose "echo 'not an index at all, just text' > x.db && \$S search $Q --index x.db --verbose"
    seq search-directory-index "mkdir d.db && \$S search $Q --index d.db"
    seq search-corrupt-row "\$S index $IDX -o b.db --resolution 8 -q && $CORRUPT_ROW && \$S search $Q --index b.db --exhaustive; \$S search $Q --index b.db; \$S matrix --index b.db"
    seq search-corrupt-embedding "\$S index $IDX -o b.db --resolution 8 -q && $CORRUPT_EMBEDDING && \$S search $Q --index b.db --out res; ls"
    seq search-other-resolution "\$S index $IDX -o b.db --resolution 8 -q && \$S search $Q --index b.db --resolution 12"
    seq search-bad-query "\$S index $IDX -o b.db --resolution 8 -q && \$S search $M/plane.ply --index b.db"
    ;;
  index-mpi)
    Q=$B/JIA_MRI/patella_l.ply
    seq mpi-index-search "\$MPI \$S index $IDX -o s.db --shards 3 --resolution 8 --json && \$MPI \$S search $Q --index s.db -k 4 --json && \$MPI \$S index $IDX $M/box.obj -o s.db --json"
    seq mpi-index-bad-file "\$MPI \$S index $M/cube.OBJ $M/box.obj $M/plane.ply -o s.db --shards 2 --resolution 8; ls"
    seq mpi-search-corrupt-shard "\$S index $IDX -o s.db --shards 2 --resolution 8 -q && echo junk > s-2-of-2.db && \$MPI \$S search $Q --index s.db"
    seq mpi-search-missing-shard "\$S index $IDX -o s.db --shards 2 --resolution 8 -q && rm s-1-of-2.db && \$MPI \$S search $Q --index s.db"
    ;;
  esac
done
echo "$failures case(s) differ"
[ $failures = 0 ]
