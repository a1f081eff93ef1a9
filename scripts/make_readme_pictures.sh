#!/usr/bin/env bash
# Remakes the README's pictures from scratch: the demo (hybrid controller) and the comparison of
# the four controllers on scenarios/planar_detumble.toml, and the spatial demo
# (scenarios/spatial_tumble.toml: the face in focus, the target's angular momentum arrow, and
# its momentum plot with the pushes), then copies the pictures the README shows into docs/ (the
# GIFs re-rendered small: 480 px, 150 frames).
#   bash scripts/make_readme_pictures.sh
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/readme-pictures
rm -rf "$out"
cargo build --release -p detumble-cli
bin=target/release/detumble
"$bin" demo --out "$out/demo" --quiet
"$bin" compare scenarios/planar_detumble.toml --out "$out/compare" --quiet
"$bin" render scenarios/planar_detumble.toml "$out/demo" --gif-width 480 --gif-frames 150 >/dev/null
mkdir -p docs
cp "$out/demo/animation.gif" docs/demo.gif
cp "$out/compare/plots/compare_spin.png" docs/compare_spin.png
"$bin" demo spatial --out "$out/spatial" --quiet
"$bin" render scenarios/spatial_tumble.toml "$out/spatial" --gif-width 480 --gif-frames 150 >/dev/null
cp "$out/spatial/animation.gif" docs/spatial.gif
cp "$out/spatial/plots/angular_momentum.png" docs/spatial_momentum.png
ls -l docs/demo.gif docs/compare_spin.png docs/spatial.gif docs/spatial_momentum.png
