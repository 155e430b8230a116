#!/bin/bash
# Render one picture on Slurm, split into tiles: a job array with one tile
# per task. merge.sbatch, run after it, puts the tiles together.
#
#   sbatch --export=ALL,TILES=16 --array=0-15 examples/farm/tiles.sbatch SCENE PARTS [STRAHL OPTIONS...]
#
#   sbatch examples/farm/tiles.sbatch scenes/seed.yaml parts/seed
#   sbatch examples/farm/tiles.sbatch scenes/bounce.yaml parts/bounce-f12 --frame 12
#
# Task I renders tile I of TILES (--tile I/TILES, I from 0) into
# PARTS/part.I.exr. The EXR keeps the whole picture as its display window,
# the tile as its data window and the scene's fingerprint, so `strahl merge`
# can check that the parts belong together. TILES must match --array
# (0 to TILES-1); it is not taken from the array, because a resubmission of
# a few failed tiles (--array=3,7) must still cut the picture the same way.
# examples/farm/submit-tiles.sh keeps the two in step.
#
# As for frames.sbatch: outputs are written atomically, --skip-existing
# skips tiles already done, and the exit status tells whether a retry can
# help (130 or a crash: yes; 1 or 2: no).
#
#SBATCH --job-name=strahl-tiles
#SBATCH --array=0-15
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=strahl-tiles.%A_%a.log
#SBATCH --requeue
#SBATCH --open-mode=append

set -euo pipefail

scene=${1:?usage: sbatch tiles.sbatch SCENE PARTS [STRAHL OPTIONS...]}
parts=${2:?usage: sbatch tiles.sbatch SCENE PARTS [STRAHL OPTIONS...]}
shift 2
tile=${SLURM_ARRAY_TASK_ID:?submit this script with sbatch --array}
tiles=${TILES:-16}

mkdir -p -- "$parts"

exec "${STRAHL:-strahl}" render "$scene" -o "$parts/part.$tile.exr" \
    --tile "$tile/$tiles" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --skip-existing --quiet \
    "$@"
