#!/bin/bash
# Submit a tiled render to Slurm: the tile array, then the merge job that
# waits for it.
#
#   examples/farm/submit-tiles.sh SCENE OUT [TILES] [STRAHL OPTIONS...]
#
#   examples/farm/submit-tiles.sh scenes/seed.yaml seed.png
#   examples/farm/submit-tiles.sh scenes/bounce.yaml f12.exr 32 --frame 12 --samples 64
#
# TILES defaults to 16. The parts go to $PARTS (default parts.NAME, NAME
# being OUT without its extension). Set SBATCH_OPTS for options that both
# jobs get (for example "--partition=render --account=vfx").
#
# It prints "ARRAY_ID MERGE_ID" on standard output (and a sentence on
# standard error), so that a caller can wait for the jobs:
#
#   read array merge < <(examples/farm/submit-tiles.sh scenes/seed.yaml seed.png)
#   squeue -j "$array,$merge"

set -euo pipefail

if [ $# -lt 2 ]; then
    echo "usage: $0 SCENE OUT [TILES] [STRAHL OPTIONS...]" >&2
    exit 2
fi
scene=$1
out=$2
shift 2
tiles=16
if [ $# -gt 0 ] && [[ $1 =~ ^[0-9]+$ ]]; then
    tiles=$1
    shift
fi
name=$(basename -- "$out")
parts=${PARTS:-parts.${name%.*}}
here=$(cd -- "$(dirname -- "$0")" && pwd)
# Word-split on purpose: SBATCH_OPTS holds several options.
# shellcheck disable=SC2206
opts=(${SBATCH_OPTS:-})

# --parsable prints "JOBID" or "JOBID;CLUSTER"; keep the id.
array=$(sbatch --parsable "${opts[@]}" \
    --array="0-$((tiles - 1))" --export="ALL,TILES=$tiles" \
    "$here/tiles.sbatch" "$scene" "$parts" "$@")
array=${array%%;*}

merge=$(sbatch --parsable "${opts[@]}" \
    --dependency="afterok:$array" --kill-on-invalid-dep=yes \
    "$here/merge.sbatch" "$out" "$parts")
merge=${merge%%;*}

echo "submitted: tiles job $array ($tiles tasks into $parts), merge job $merge (writes $out)" >&2
echo "$array $merge"
