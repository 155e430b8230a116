#!/bin/bash
# Put the tiles made by tiles.sbatch together into one picture.
# Submit it so that it runs only when every tile task succeeded:
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID --kill-on-invalid-dep=yes \
#       examples/farm/merge.sbatch OUT PARTS
#
#   sbatch --dependency=afterok:1234 --kill-on-invalid-dep=yes \
#       examples/farm/merge.sbatch seed.png parts/seed
#
# afterok on an array's job id waits for all of its tasks and requires each
# to exit with 0. If one fails, the dependency can never be met;
# --kill-on-invalid-dep=yes then cancels this job instead of leaving it
# pending for ever.
#
# `strahl merge` reads PARTS/part.*.exr (in any order) and writes OUT (.png
# or .exr), the same bytes a render on one machine writes. It refuses parts
# of different scenes or settings, overlapping parts and missing ones, and
# exits with 1 then. OUT is written atomically.
#
#SBATCH --job-name=strahl-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
#SBATCH --output=strahl-merge.%j.log

set -euo pipefail

out=${1:?usage: sbatch merge.sbatch OUT PARTS}
parts=${2:?usage: sbatch merge.sbatch OUT PARTS}

shopt -s nullglob
files=("$parts"/part.*.exr)
if [ ${#files[@]} -eq 0 ]; then
    echo "merge.sbatch: no parts in $parts" >&2
    exit 1
fi

mkdir -p -- "$(dirname -- "$out")"
exec "${STRAHL:-strahl}" merge "$out" "${files[@]}"
