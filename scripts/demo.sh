#!/usr/bin/env bash
# The main job on a small built-in default: a 2 x 3 campaign (N = 5, 64; mu = 0.01, 0.5, 10;
# one replicate each: the (N, mu) pairs of the paper's Fig. 3), `quick` preset unless
# QUADRON_DEMO_PRESET says otherwise, from nothing to every figure of the paper.
# Usage: bash scripts/demo.sh [OUT_DIR]   (default: out/demo)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out/demo}"
preset="${QUADRON_DEMO_PRESET:-quick}"
mkdir -p "$out"
# --tests: build with the dev-dependency feature set of `cargo test`, so the tests and the
# binaries share one build (polars is compiled once).
cargo build --release --workspace --bins --tests
bin="${CARGO_TARGET_DIR:-target}/release"
start=$(date +%s)
"$bin/sim" campaign --preset "$preset" --sides 5,64 --mu 0.01,0.5,10 --replicates 1 --jobs 2 --out "$out/runs"
"$bin/cells" analyze "$out"/runs/*.mcap --out "$out/analysis"
"$bin/cells" stats "$out/analysis"
"$bin/cells" plot --all --input "$out/analysis" --out "$out/figs"
echo "demo: $(( $(date +%s) - start )) s; recordings in $out/runs, tables in $out/analysis, figures in $out/figs"
