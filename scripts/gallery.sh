#!/usr/bin/env bash
# Regenerates the README gallery (docs/gallery/) from the default run on the built-in paper scenario,
# and the recommended configuration's joint figures. Usage: scripts/gallery.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p hrc-cli
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
./target/release/hrc run --quiet --out "$tmp/paper"
./target/release/hrc run --quiet scenarios/paper_recommended.toml --out "$tmp/rec"
mkdir -p docs/gallery
for f in fig1_xy fig2_positions fig3_force fig4_joint1 fig5_joint2 fig6_ec; do
  cp "$tmp/paper/$f.png" "docs/gallery/$f.png"
done
cp "$tmp/paper/arm.gif" docs/gallery/arm.gif
for f in fig4_joint1 fig5_joint2 fig6_ec; do
  cp "$tmp/rec/$f.png" "docs/gallery/recommended_$f.png"
done
echo "gallery updated in docs/gallery/"
