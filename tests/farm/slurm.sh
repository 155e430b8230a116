#!/bin/bash
# Render on a real Slurm cluster of one node (this machine) and check that the
# farm's pictures are the bytes a one-machine render writes.
#
# Run it as root from the repository root, on Debian or Ubuntu:
#
#   tests/farm/slurm.sh
#   STRAHL=target/release/strahl tests/farm/slurm.sh      # skip the build
#   FARM_TESTS="smoke tiles" tests/farm/slurm.sh           # some checks only
#
# It installs slurm-wlm and munge from the distribution if they are missing,
# builds strahl (unless $STRAHL names a binary), starts a private munged,
# slurmctld and slurmd whose configuration, keys, state, spool and logs all
# live in one temporary folder, and submits the jobs of examples/farm/:
#
#   smoke     a 2-task array of plain renders equals the same renders run here
#             (needs no farm flags: it checks Slurm and the job environment)
#   tiles     a TILES-task array renders the tiles of $SCENE, a merge job run
#             with --dependency=afterok merges them; the merged PNG and EXR
#             equal (cmp) a one-machine render to the same format
#   frames    an array over frames of $ANIM_SCENE (--frame, -o f.####.png)
#             writes exactly the files that --frame F renders run here write
#   requeue   the same frame array submitted again with --skip-existing
#             leaves every frame untouched (same inode)
#   failure   a tile array whose scene is missing fails with exit code 1 and
#             its merge job is cancelled, writing nothing
#
# Everything talks to localhost only (ports $FARM_PORT and $FARM_PORT+1).
# On exit, however it exits, it cancels its jobs, stops the daemons it
# started and removes the temporary folder (FARM_KEEP=1 keeps the folder).
# It prints PASS/FAIL lines and a summary and exits with 1 if a check failed.
#
# Settings (environment):
#   SCENE=scenes/seed.yaml        the still scene for smoke, tiles and failure
#   ANIM_SCENE=scenes/bounce.yaml the animated scene for frames and requeue
#   ANIM_FRAMES=                  the frames to render (Slurm --array syntax);
#                                 default: about 7 spread over the scene's
#                                 animation.frames (0-47:8,47 for 48; 0 for
#                                 a scene without animation)
#   TILES=4                       tiles for the tiled render
#   SIZE="--width 160 --height 120"  picture size (any strahl render options)
#   STRAHL=                       a strahl binary; default: cargo build --release
#   FARM_PORT=16817               slurmctld's port (slurmd uses the next one)
#   JOB_TIMEOUT=300               seconds to wait for a job
#   FARM_TESTS="smoke tiles frames requeue failure"
#
# What a container without systemd or cgroups needs (found by trying, with
# Slurm 22.05.8 and munge 0.5.15 from Debian 12, in a gVisor sandbox):
#   - munged checks that every folder above its socket lets everybody search
#     it ("Socket is inaccessible: execute permissions for all required"):
#     mktemp -d makes a 0700 folder, so it is chmod 755.
#   - ProctrackType=proctrack/linuxproc and TaskPlugin=task/none: the cgroup
#     plugins (the defaults) need a mounted cgroup hierarchy and, for
#     cgroup/v2, systemd's D-Bus. With these two Slurm 22.05 reads no
#     cgroup.conf at all. Slurm 24.05 and later load the cgroup plugin anyway
#     and accept CgroupPlugin=disabled, which is written for them.
#   - JobAcctGatherType=jobacct_gather/none, AccountingStorageType=none: no
#     slurmdbd, so sacct does not work; job states are read with scontrol
#     (MinJobAge keeps finished jobs visible to it for an hour).
#   - slurmd -N localhost: the node is called localhost whatever the machine's
#     host name, and NodeAddr=127.0.0.1 keeps all traffic on the loopback.
#   - slurmd logs "mpi/pmix: can not load PMIx library": harmless, the jobs
#     use no MPI (MpiDefault=none).
#   - Installing the Debian packages may start the distribution's munge
#     service on its default socket; this script does not use or stop it.

set -euo pipefail

SCENE=${SCENE:-scenes/seed.yaml}
ANIM_SCENE=${ANIM_SCENE:-scenes/bounce.yaml}
ANIM_FRAMES=${ANIM_FRAMES:-}
TILES=${TILES:-4}
SIZE=${SIZE:---width 160 --height 120}
FARM_PORT=${FARM_PORT:-16817}
JOB_TIMEOUT=${JOB_TIMEOUT:-300}
FARM_TESTS=${FARM_TESTS:-smoke tiles frames requeue failure}
FARM_KEEP=${FARM_KEEP:-0}

passes=0
failures=0
failed_names=()

pass() { echo "PASS: $*"; passes=$((passes + 1)); }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); failed_names+=("${1%%:*}"); }
note() { echo "---- $*"; }
die() { echo "FAIL: $*"; failures=$((failures + 1)); exit 1; }

if [ "$(id -u)" -ne 0 ]; then
    echo "tests/farm/slurm.sh: run it as root (it installs packages and starts daemons)" >&2
    exit 2
fi
if [ ! -f Cargo.toml ] || [ ! -d examples/farm ]; then
    echo "tests/farm/slurm.sh: run it from the repository root" >&2
    exit 2
fi
root=$(pwd)
examples=$root/examples/farm

# ---------------------------------------------------------------- packages

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null ||
    ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    note "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y --no-install-recommends slurm-wlm munge ||
        { apt-get update && apt-get install -y --no-install-recommends slurm-wlm munge; }
fi
slurm_version=$(slurmctld -V | awk '{print $2}')
note "Slurm $slurm_version, $(munged -V 2>&1 | head -n1)"

# ------------------------------------------------------------------ strahl

if [ -z "${STRAHL:-}" ]; then
    note "cargo build --release"
    cargo build --release
    STRAHL=$root/target/release/strahl
fi
STRAHL=$(realpath -- "$STRAHL")
[ -x "$STRAHL" ] || die "no strahl binary at $STRAHL"
export STRAHL
note "strahl: $STRAHL ($("$STRAHL" --version))"

scene=$(realpath -- "$SCENE")
anim_scene=$(realpath -m -- "$ANIM_SCENE")
# shellcheck disable=SC2206  # SIZE holds several options
size=($SIZE)

# The animation's frame count from a YAML scene's top-level `animation:`
# (flow or block style); 1 without one.
anim_frame_count() {
    local n
    n=$(awk '/^animation:/ { a = 1 }
        a && match($0, /frames:[ ]*[0-9]+/) {
            s = substr($0, RSTART, RLENGTH); gsub(/[^0-9]/, "", s); print s; exit }
        a && !/^animation:/ && /^[^ #]/ { exit }' "$1" 2>/dev/null || true)
    echo "${n:-1}"
}
if [ -z "$ANIM_FRAMES" ]; then
    n=$(anim_frame_count "$anim_scene")
    if [ "$n" -le 7 ]; then
        ANIM_FRAMES=0-$((n - 1))
    else
        ANIM_FRAMES=0-$((n - 1)):$((n / 6)),$((n - 1))
    fi
fi

# ------------------------------------------------------------- the cluster

T=$(mktemp -d /tmp/strahl-slurm.XXXXXX)
# munged refuses a socket below a folder that not everybody can search.
chmod 755 "$T"
mkdir -p "$T/munge" "$T/state" "$T/spool" "$T/log" "$T/work"
export SLURM_CONF=$T/slurm.conf
started_munged=0
started_slurmctld=0
started_slurmd=0

stop_pidfile() { # NAME PIDFILE: stop the daemon whose pid is in PIDFILE
    local pid
    [ -s "$2" ] || return 0
    pid=$(cat "$2")
    kill "$pid" 2>/dev/null || return 0
    for _ in $(seq 50); do
        kill -0 "$pid" 2>/dev/null || return 0
        sleep 0.2
    done
    echo "cleanup: $1 (pid $pid) did not stop; killing it" >&2
    kill -9 "$pid" 2>/dev/null || true
}

show_logs() {
    local f
    for f in "$T"/log/*.log "$T"/munge/munged.log; do
        [ -f "$f" ] || continue
        echo "==== last lines of $f"
        tail -n 25 "$f"
    done
}

cleanup() {
    local status=$?
    set +e
    trap - EXIT INT TERM
    if [ "$started_slurmctld" = 1 ]; then
        scancel --user=root >/dev/null 2>&1
        for _ in $(seq 50); do
            [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
            sleep 0.2
        done
    fi
    [ "$started_slurmd" = 1 ] && stop_pidfile slurmd "$T/slurmd.pid"
    [ "$started_slurmctld" = 1 ] && stop_pidfile slurmctld "$T/slurmctld.pid"
    [ "$started_munged" = 1 ] && stop_pidfile munged "$T/munge/munged.pid"
    if [ "$status" -ne 0 ] && [ "$failures" -gt 0 ]; then
        show_logs
    fi
    if [ "$FARM_KEEP" = 1 ]; then
        echo "kept $T"
    else
        rm -rf -- "$T"
    fi
    echo
    local names
    names=$(printf '%s\n' "${failed_names[@]}" | awk 'NF && !seen[$0]++' | paste -sd' ' -)
    echo "SUMMARY: $passes passed, $failures failed${names:+ ($names)}"
    if [ "$failures" -gt 0 ] && [ "$status" -eq 0 ]; then
        status=1
    fi
    exit "$status"
}
trap cleanup EXIT
trap 'echo "interrupted" >&2; exit 130' INT TERM

note "cluster in $T"

# munge: a key made here, a socket of its own.
if command -v mungekey >/dev/null; then
    mungekey --create --keyfile="$T/munge/munge.key" --bits=1024
else
    dd if=/dev/urandom of="$T/munge/munge.key" bs=128 count=1 status=none
fi
chmod 400 "$T/munge/munge.key"
munged --key-file="$T/munge/munge.key" --socket="$T/munge/munge.sock" \
    --pid-file="$T/munge/munged.pid" --log-file="$T/munge/munged.log" \
    --seed-file="$T/munge/munged.seed" ||
    die "munged did not start: $(tail -n 3 "$T/munge/munged.log" 2>/dev/null)"
started_munged=1
munge -S "$T/munge/munge.sock" -n | unmunge -S "$T/munge/munge.sock" >/dev/null ||
    die "munge cannot encode and decode a credential"

cat >"$SLURM_CONF" <<EOF
# A one-node Slurm cluster on localhost, written by tests/farm/slurm.sh.
ClusterName=strahlfarm
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$FARM_PORT
SlurmdPort=$((FARM_PORT + 1))
SlurmUser=root
SlurmdUser=root
# The munged started above; cred/munge reads the socket from AuthInfo too.
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$T/munge/munge.sock
MpiDefault=none
# No cgroups: track a job's processes through /proc, bind no CPUs.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
# No slurmdbd.
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
# Finished jobs stay visible to scontrol for an hour (there is no sacct).
MinJobAge=3600
ReturnToService=2
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=farm Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF

# Slurm 24.05 and later initialise the cgroup plugin even with
# proctrack/linuxproc; "disabled" exists from 24.05 on.
major=${slurm_version%%.*}
minor=${slurm_version#*.}
minor=${minor%%.*}
if [ "$major" -gt 24 ] || { [ "$major" -eq 24 ] && [ "$minor" -ge 5 ]; }; then
    echo "CgroupPlugin=disabled" >"$T/cgroup.conf"
fi

slurmctld -f "$SLURM_CONF" || die "slurmctld did not start"
started_slurmctld=1
slurmd -f "$SLURM_CONF" -N localhost || die "slurmd did not start"
started_slurmd=1

state=
for _ in $(seq 120); do
    state=$(sinfo -h -n localhost -o %t 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.5
done
if [ "$state" = idle ]; then
    pass "cluster: node localhost is idle (Slurm $slurm_version, $(nproc) CPUs)"
else
    show_logs
    die "cluster: node localhost is not idle after 60 s (state '${state}')"
fi

cd "$T/work"

# ------------------------------------------------------------- job helpers

# Wait until the job (or array) has left the queue.
wait_job() {
    local id=$1 waited=0
    while [ -n "$(squeue -h -j "$id" -o %i 2>/dev/null)" ]; do
        if [ "$waited" -ge $((JOB_TIMEOUT * 2)) ]; then
            echo "job $id still queued after $JOB_TIMEOUT s:" >&2
            squeue -j "$id" >&2 || true
            return 1
        fi
        sleep 0.5
        waited=$((waited + 1))
    done
}

# "STATE EXITCODE" for every task of the job, one a line.
job_states() {
    scontrol -o show job "$1" 2>/dev/null |
        sed -n 's/.* JobState=\([A-Z_]*\) .* ExitCode=\([0-9:]*\) .*/\1 \2/p' || true
}

# Wait for the job and check that all its COUNT tasks completed.
expect_completed() { # NAME ID COUNT
    local states
    if ! wait_job "$2"; then
        fail "$1: job $2 did not finish"
        return 1
    fi
    states=$(job_states "$2")
    if [ "$(grep -c '^COMPLETED 0:0$' <<<"$states")" -ne "$3" ]; then
        fail "$1: job $2 should have $3 completed tasks, has: $(tr '\n' ',' <<<"$states")"
        for log in *.log; do
            [ -f "$log" ] && { echo "==== $log"; tail -n 5 "$log"; }
        done
        return 1
    fi
}

submit() { # sbatch ARGS..., prints the job id
    local id
    id=$(sbatch --parsable --cpus-per-task=1 "$@") || return 1
    echo "${id%%;*}"
}

# Expand a Slurm --array list (0-47:8,47) into numbers.
expand_array() {
    local item range step
    local -a items
    IFS=, read -ra items <<<"$1"
    for item in "${items[@]}"; do
        step=1
        range=$item
        if [[ $item == *:* ]]; then
            step=${item#*:}
            range=${item%%:*}
        fi
        if [[ $range == *-* ]]; then
            seq "${range%-*}" "$step" "${range#*-}"
        else
            echo "$range"
        fi
    done | sort -n | uniq
}

# ------------------------------------------------------------------ checks

check_smoke() {
    note "smoke: a 2-task array of plain renders of $SCENE"
    local id i ok=1
    id=$(submit --array=0-1 -o 'smoke.%A_%a.log' --wrap \
        "echo on \$(hostname) task \$SLURM_ARRAY_TASK_ID of \$SLURM_ARRAY_TASK_COUNT; \
         exec \"\$STRAHL\" render '$scene' -o smoke.\$SLURM_ARRAY_TASK_ID.png ${size[*]} \
             --samples \$((SLURM_ARRAY_TASK_ID + 1)) --threads \$SLURM_CPUS_PER_TASK --quiet") ||
        { fail "smoke: sbatch failed"; return; }
    expect_completed smoke "$id" 2 || return 0
    for i in 0 1; do
        "$STRAHL" render "$scene" -o "direct-smoke.$i.png" "${size[@]}" \
            --samples $((i + 1)) --quiet ||
            { fail "smoke: the render run here failed"; return; }
        cmp "smoke.$i.png" "direct-smoke.$i.png" || ok=0
    done
    if [ "$ok" = 1 ]; then
        pass "smoke: array job $id wrote the same 2 pictures as renders run here"
    else
        fail "smoke: the array's pictures differ from renders run here"
    fi
}

check_tiles() {
    note "tiles: $TILES tiles of $SCENE, merged by a dependent job"
    local ids array merge merge_exr ext
    ids=$(SBATCH_OPTS=--cpus-per-task=1 PARTS=parts \
        "$examples/submit-tiles.sh" "$scene" merged.png "$TILES" "${size[@]}") ||
        { fail "tiles: submit-tiles.sh failed"; return; }
    read -r array merge <<<"$ids"
    # A second merge of the same parts, to EXR.
    merge_exr=$(submit --dependency="afterok:$array" --kill-on-invalid-dep=yes \
        "$examples/merge.sbatch" merged.exr parts) ||
        { fail "tiles: sbatch of the EXR merge failed"; return; }
    expect_completed "tiles: tile array" "$array" "$TILES" || return 0
    pass "tiles: array job $array rendered $TILES tiles"
    expect_completed "tiles: merge" "$merge" 1 || return 0
    expect_completed "tiles: EXR merge" "$merge_exr" 1 || return 0
    pass "tiles: merge jobs $merge and $merge_exr ran after the array (afterok)"
    for ext in png exr; do
        "$STRAHL" render "$scene" -o "direct.$ext" "${size[@]}" --quiet ||
            { fail "tiles: the one-machine render to .$ext failed"; continue; }
        if cmp "merged.$ext" "direct.$ext"; then
            pass "tiles: merged .$ext equals a one-machine render, byte for byte"
        else
            fail "tiles: merged .$ext differs from a one-machine render"
        fi
    done
}

frame_list=()
check_frames() {
    note "frames: $ANIM_SCENE, frames $ANIM_FRAMES, one per task"
    local id f name ok=1 count
    mapfile -t frame_list < <(expand_array "$ANIM_FRAMES")
    count=${#frame_list[@]}
    id=$(submit --array="$ANIM_FRAMES" "$examples/frames.sbatch" \
        "$anim_scene" frames/f.####.png "${size[@]}") ||
        { fail "frames: sbatch failed"; return; }
    expect_completed frames "$id" "$count" || return 0
    pass "frames: array job $id completed $count tasks"
    mkdir -p direct-frames
    for f in "${frame_list[@]}"; do
        name=$(printf 'f.%04d.png' "$f")
        "$STRAHL" render "$anim_scene" -o direct-frames/f.####.png --frame "$f" \
            "${size[@]}" --quiet ||
            { fail "frames: the --frame $f render run here failed"; return; }
        if [ ! -f "frames/$name" ]; then
            echo "frames/$name is missing"
            ok=0
        elif ! cmp "frames/$name" "direct-frames/$name"; then
            ok=0
        fi
    done
    if [ "$(find frames -type f | wc -l)" -ne "$count" ]; then
        echo "frames/ holds other files than the frames:"
        ls -la frames
        ok=0
    fi
    if [ "$ok" = 1 ]; then
        pass "frames: frames/f.NNNN.png equal --frame F renders run here ($count frames, no stray files)"
    else
        fail "frames: the array's frames differ from --frame F renders"
    fi
}

check_requeue() {
    note "requeue: the frame array again, with --skip-existing"
    local id before after count
    if [ ${#frame_list[@]} -eq 0 ] || [ ! -d frames ]; then
        fail "requeue: needs the frames check to have run"
        return
    fi
    count=${#frame_list[@]}
    before=$(stat -c '%n %i %Y' frames/* | sort)
    id=$(submit --array="$ANIM_FRAMES" "$examples/frames.sbatch" \
        "$anim_scene" frames/f.####.png "${size[@]}") ||
        { fail "requeue: sbatch failed"; return; }
    expect_completed requeue "$id" "$count" || return 0
    after=$(stat -c '%n %i %Y' frames/* | sort)
    if [ "$before" = "$after" ]; then
        pass "requeue: array job $id completed and left all $count frames untouched"
    else
        fail "requeue: frames were rewritten: $(diff <(echo "$before") <(echo "$after") | tr '\n' ' ')"
    fi
}

check_failure() {
    note "failure: tiles of a missing scene; the merge must be cancelled"
    local ids array merge states
    ids=$(SBATCH_OPTS=--cpus-per-task=1 PARTS=bad-parts \
        "$examples/submit-tiles.sh" "$T/work/no-such-scene.yaml" bad.png 2 "${size[@]}") ||
        { fail "failure: submit-tiles.sh failed"; return; }
    read -r array merge <<<"$ids"
    if ! wait_job "$array" || ! wait_job "$merge"; then
        fail "failure: jobs $array/$merge did not leave the queue"
        return
    fi
    states=$(job_states "$array")
    if [ "$(grep -c '^FAILED 1:0$' <<<"$states")" -eq 2 ]; then
        pass "failure: both tasks of job $array failed with exit code 1"
    else
        fail "failure: job $array should have 2 tasks FAILED 1:0, has: $(tr '\n' ',' <<<"$states")"
    fi
    states=$(job_states "$merge")
    if [[ $states == CANCELLED* ]] && [ ! -e bad.png ]; then
        pass "failure: merge job $merge was cancelled (afterok never met) and wrote nothing"
    else
        fail "failure: merge job $merge should be CANCELLED with no bad.png, is: $states"
    fi
}

for t in $FARM_TESTS; do
    case $t in
    smoke | tiles | frames | requeue | failure) "check_$t" || true ;;
    *) fail "unknown check '$t' in FARM_TESTS" ;;
    esac
done

[ "$failures" -eq 0 ]
