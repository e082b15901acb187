#!/bin/bash
# Whole `shapesim compare` processes of two programs, alternated run by run
# (the machine's load then falls on both alike): the femurs of compare.md,
# `--version` x10, the score alone x5 and with `--out` x5. Prints one line
# per run, "old|new version|score|out WALL USER SYS", then the --version
# spread and each side's NVE; keeps the JSON reports in a temporary folder.
#   Testing/Benchmarks/Compare/alternate_old_new.sh OLD_SHAPESIM NEW_SHAPESIM [BONES]
set -u
OLD=$(readlink -f "$1"); NEW=$(readlink -f "$2")
cd "$(dirname "$0")/../../.."
B=$(readlink -f "${3:-../shared/data/bones}")
A=$B/MC22/femur_r.ply; C=$B/TLEM2_MRI/femur_r.ply
T=$(mktemp -d)
for i in $(seq 10); do for l in old new; do bin=$OLD; [ $l = new ] && bin=$NEW
  /usr/bin/time -f "$l version %e %U %S" "$bin" --version >/dev/null 2>>"$T/v"; done; done
for i in $(seq 5); do for l in old new; do bin=$OLD; [ $l = new ] && bin=$NEW
  /usr/bin/time -o "$T/t" -f "$l score %e %U %S" "$bin" compare "$A" "$C" --json -q > "$T/$l-score-$i.json"; cat "$T/t"
  rm -rf "$T/o"; /usr/bin/time -o "$T/t" -f "$l out %e %U %S" "$bin" compare "$A" "$C" --json --out "$T/o" -q > "$T/$l-out-$i.json"; cat "$T/t"
done; done
cat "$T/v"
sort "$T/v" | awk '{k=$1" "$2; n[k]++; if(!(k in mn)||$3<mn[k])mn[k]=$3; if($3>mx[k])mx[k]=$3} END{for(k in n) printf "%s wall %.3f-%.3f s\n",k,mn[k],mx[k]}'
for l in old new; do echo "$l $(grep -ho '"nve": *[^,]*' "$T/$l-score-1.json" | head -1)"; done
echo "reports in $T"
