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
    "$bin" sweep "${2:-campaigns/$1.toml}" --out "$out/$1" --jobs 2 || status=$?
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
# The finish hold in planar runs (README, 3D section, *Robustness*): robustness_planar with
# controller.push.finish_hold_s = 0.2 s, hybrid runs up to 6 ms of delay.
hold=$out/robustness_planar_hold.toml
sed -e "s#^scenario = \"\.\./#scenario = \"$PWD/#" campaigns/robustness_planar.toml > "$hold"
echo '"controller.push.finish_hold_s" = { grid = [0.2] }' >> "$hold"
sweep robustness_planar_hold "$hold"
echo; echo "planar hybrid runs up to 6 ms of delay, without and with a 0.2 s finish hold:"
python3 - "$r" "$out/robustness_planar_hold/results.csv" <<'PY'
import csv, sys
for name, path in zip(["no hold", "0.2 s hold"], sys.argv[1:]):
    rows = [r for r in csv.DictReader(open(path))
            if r["controller.kind"] == "hybrid" and float(r["uncertainty.delay_s"]) <= 0.006]
    over = sum(r["outcome"] == "finished" and float(r["spin_ratio"]) > 0.01 for r in rows)
    aborted = sum(r["outcome"] == "aborted" for r in rows)
    print(f"{name}: {len(rows)} runs, finished above 1 %: {over}, aborted: {aborted}")
PY
