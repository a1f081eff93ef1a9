#!/usr/bin/env bash
# Remakes the README's robustness results: runs campaigns/robustness_planar.toml,
# campaigns/noise_planar.toml and campaigns/robustness_spatial.toml on 2 threads, copies their
# success maps and summaries into
# campaigns/results/ and prints the README's tables (scripts/campaign_table.py).
#   bash scripts/make_robustness_results.sh
# A sweep exits 3 when some runs are invalid (their rows are written like any other): that is
# a result here, not a failure of the script.
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/robustness
rm -rf "$out"
cargo build --release -p detumble-cli
bin=target/release/detumble
sweep() {
    local status=0
    "$bin" sweep "campaigns/$1.toml" --out "$out/$1" --jobs 2 || status=$?
    if [ "$status" != 0 ] && [ "$status" != 3 ]; then exit "$status"; fi
}
sweep robustness_planar
sweep noise_planar
sweep robustness_spatial
mkdir -p campaigns/results
for c in robustness_planar noise_planar robustness_spatial; do
    cp "$out/$c/plots/success_map.png" "campaigns/results/${c}_success_map.png"
    cp "$out/$c/summary.txt" "campaigns/results/${c}_summary.txt"
done
table=scripts/campaign_table.py
r=$out/robustness_planar/results.csv
echo; echo "success by controller and delay (all stiffness, mass and inertia errors):"
python3 "$table" "$r" controller.kind uncertainty.delay_s
echo; echo "hybrid, by stiffness error and delay:"
python3 "$table" "$r" uncertainty.contact_stiffness_error uncertainty.delay_s controller.kind=hybrid
n=$out/noise_planar/results.csv
echo; echo "noise: pose noise x force noise, encoders exact:"
python3 "$table" "$n" uncertainty.state_noise.position_m uncertainty.force_noise_n uncertainty.joint_noise.angle_rad=0.0
echo; echo "noise: encoder noise x force noise (all pose noise levels):"
python3 "$table" "$n" uncertainty.joint_noise.angle_rad uncertainty.force_noise_n
