#!/usr/bin/env bash
# Regenerate the recorded fixture used by analysis/tests/recorded.rs (rerun after a schema
# change): a `tiny` run of hexagons, mu = 0.5, seed 1, frames every 0.5 % strain.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p quadron-sim --bin sim
"${CARGO_TARGET_DIR:-target}/release/sim" record --preset tiny --sides 6 --mu 0.5 --seed 1 \
  --config tests/data/tiny_fixture.toml --out tests/data/tiny_n6.mcap --force
