#!/bin/bash
# Render an animation on Slurm: a job array with one frame per task.
#
#   sbatch examples/farm/frames.sbatch SCENE OUT [STRAHL OPTIONS...]
#
#   sbatch examples/farm/frames.sbatch scenes/bounce.yaml frames/bounce.####.png
#   sbatch --array=0-99 examples/farm/frames.sbatch shot.yaml out/shot.####.exr --samples 64
#
# Task N renders frame N. The `#` run in OUT becomes the zero-padded frame
# number (frames/bounce.0007.png), so the tasks never write the same file.
# Make --array cover the scene's `animation.frames` (0-47 for 48 frames);
# an option given to sbatch on the command line overrides the line below.
#
# Every picture is written to a temporary file and renamed when it is
# complete, so a task that is killed leaves no half-written frame.
# --skip-existing makes a task whose frame is already there exit at once with
# status 0. To redo the frames that failed or were cancelled, submit the same
# array again: only the missing frames are rendered.
#
# strahl exits with 0 (done), 1 (scene or input error: do not retry), 2 (bad
# command line: do not retry), 3 (the output could not be written: check the
# disk, then retry) or 130 (stopped by SIGINT/SIGTERM, for example by scancel,
# preemption or the time limit: retry). Slurm records the status as the
# task's ExitCode (`scontrol show job`, `sacct`).
#
# Set STRAHL to the program's path if `strahl` is not on the PATH of the
# compute nodes. SCENE and OUT are read relative to the directory sbatch was
# run in (or --chdir); all nodes must see it (a shared file system).
#
#SBATCH --job-name=strahl-frames
#SBATCH --array=0-47
#   Cores for each frame. strahl gets the same number of threads below.
#SBATCH --cpus-per-task=4
#   A limit for one frame; the scheduler backfills better with a realistic one.
#SBATCH --time=01:00:00
#   %A is the array's job id, %a the task (frame) number. Slurm does not make
#   folders for logs, so the log goes to the submit directory.
#SBATCH --output=strahl-frames.%A_%a.log
#   Let Slurm requeue a task whose node fails or that is preempted, and keep
#   the log of the earlier try.
#SBATCH --requeue
#SBATCH --open-mode=append

set -euo pipefail

scene=${1:?usage: sbatch frames.sbatch SCENE OUT [STRAHL OPTIONS...]}
out=${2:?usage: sbatch frames.sbatch SCENE OUT [STRAHL OPTIONS...]}
shift 2
frame=${SLURM_ARRAY_TASK_ID:?submit this script with sbatch --array}

mkdir -p -- "$(dirname -- "$out")"

# exec: strahl replaces the shell, so it receives Slurm's SIGTERM itself and
# its exit status becomes the task's.
exec "${STRAHL:-strahl}" render "$scene" -o "$out" \
    --frame "$frame" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --skip-existing --quiet \
    "$@"
