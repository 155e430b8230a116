#!/usr/bin/env bash
# Lays out fuzz/corpus/TARGET for each fuzz target from the repository's own
# files: the seeds kept in fuzz/seeds (inputs that found bugs, and a few that
# reach features the others do not), the example scenes, the hostile corpus
# and the model files of tests/data. The corpora that fuzzing grows stay out
# of the repository; run this once before `cargo fuzz run`.
set -euo pipefail
cd "$(dirname "$0")"
root=..
mkdir -p corpus/{load,render,nff,meshes,cli,checkpoint}
for target in load render; do
    cp "$root"/scenes/*.yaml "$root"/tests/hostile/*.yaml corpus/$target/ 2>/dev/null || true
done
cp seeds/render/* corpus/render/
cp "$root"/tests/data/*.nff corpus/nff/
# The meshes target reads its first byte as the format: obj, ply, stl, gltf, glb.
kinds=(obj ply stl gltf glb)
for i in "${!kinds[@]}"; do
    for f in "$root"/tests/data/*."${kinds[$i]}"; do
        [ -e "$f" ] || continue
        { printf "\\x$(printf %02x "$i")"; cat "$f"; } > "corpus/meshes/$(basename "$f")"
    done
done
cp seeds/meshes/* corpus/meshes/
cp seeds/cli/* corpus/cli/
cp seeds/checkpoint/* corpus/checkpoint/
echo "corpora laid out in fuzz/corpus: $(find corpus -type f | wc -l) files"
