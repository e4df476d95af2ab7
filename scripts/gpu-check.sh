#!/usr/bin/env bash
# The renderer and validation checks on a real GPU, in a few minutes:
# prints the adapter, runs the GPU tests (renderer, validation incl. the
# shared meshes, the engine example), and `validate` on the default scene
# and on a few shared meshes, on Vulkan and then on GL. Exits non-zero on
# the first failure. Run it from the repository root wherever a GPU is
# available; nothing else depends on it.
#
#   bash scripts/gpu-check.sh            # both backends
#   BACKENDS=vulkan bash scripts/gpu-check.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR=never
out="${OUT:-gpu-check-out}"
mkdir -p "$out"
cargo build --release --tests --examples --bins -q
bin=target/release/shadow-volume
shared=../shared/data
meshes=()
for m in \
    GeometryCollective__fieldgen/data/bunny.obj \
    alecjacobson__common-3d-test-models/data/beetle.obj \
    alecjacobson__common-3d-test-models/data/cow.obj; do
    [ -f "$shared/$m" ] && meshes+=("$shared/$m")
done
for backend in ${BACKENDS:-vulkan gl}; do
    export SHADOW_VOLUME_BACKEND=$backend
    echo "=== backend $backend"
    "$bin" validate --size 64x48 --quiet --out "$out/$backend-probe" | head -1
    cargo test --release -q --test render_gpu --test validate --test engine_example --test gpu_paths -- --include-ignored
    "$bin" validate --quiet --out "$out/$backend-default"
    for path in gpu compute; do
        "$bin" validate --quiet --precision fast --path "$path" --out "$out/$backend-$path"
    done
    "$bin" validate --quiet --scheme robust --out "$out/$backend-robust"
    for m in "${meshes[@]}"; do
        name=$(basename "$m" .obj)
        echo "--- $name"
        "$bin" validate "$m" --quiet --out "$out/$backend-$name" | sed -n '1,6p'
    done
done
echo "gpu-check: all passed; images in $out/"
