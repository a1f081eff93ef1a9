#!/usr/bin/env bash
# Scaling of `detumble sweep` on this machine: the same campaign at --jobs 1 and --jobs 2,
# alternated PAIRS times in one invocation (so both see the same load), reporting the runs
# phase and the whole command (validation, runs, tables and plots) of each, their medians and
# the speed-ups, the CPU time, and the load average before and after.
#   bash scripts/bench_sweep.sh [CAMPAIGN.toml] [PAIRS]     # defaults: campaigns/noise_planar.toml 5
# On a machine shared with other sessions, Linux's autogroups give each session an equal share
# of the CPUs whatever its thread count, so --jobs 2 cannot scale there; PRIORITY=1 (root) runs
# the benchmark in a session of its own at autogroup nice -20 (BENCHMARKS.md).
set -euo pipefail
if [ "${PRIORITY:-0}" = 1 ] && [ -z "${BENCH_SWEEP_SESSION:-}" ]; then
    export BENCH_SWEEP_SESSION=1
    exec setsid bash -c 'echo -20 > /proc/self/autogroup && exec bash "$0" "$@"' "$0" "$@"
fi
cd "$(dirname "$0")/.."
campaign=${1:-campaigns/noise_planar.toml}
pairs=${2:-5}
cargo build --release -p detumble-cli >/dev/null 2>&1
bin=target/release/detumble
out=target/bench-sweep
echo "campaign $campaign, $pairs pairs, $(nproc) cores, $(cat /proc/self/autogroup 2>/dev/null || echo 'no autogroup'); load before: $(cut -d' ' -f1-3 /proc/loadavg)"
one() {
    # One sweep; prints "runs_s total_s cpu_s". Exit 3 (invalid runs are rows) is a result.
    local j=$1 dir="$out/j$1" log status=0
    rm -rf "$dir"
    log=$( { /usr/bin/time -f "cpu %U %S" "$bin" sweep "$campaign" --out "$dir" --jobs "$j"; } 2>&1 ) || status=$?
    if [ "$status" != 0 ] && [ "$status" != 3 ]; then echo "$log" >&2; exit "$status"; fi
    local runs total cpu
    runs=$(sed -n 's/.* runs in \([0-9.]*\) s on .*/\1/p' <<<"$log")
    total=$(sed -n 's/.*, total \([0-9.]*\) s$/\1/p' <<<"$log")
    cpu=$(awk '/^cpu /{print $2 + $3}' <<<"$log")
    echo "$runs $total $cpu"
}
results=()
for p in $(seq 1 "$pairs"); do
    a=$(one 1); b=$(one 2)
    echo "pair $p: jobs 1: runs $(cut -d' ' -f1 <<<"$a") s, total $(cut -d' ' -f2 <<<"$a") s, cpu $(cut -d' ' -f3 <<<"$a") s | jobs 2: runs $(cut -d' ' -f1 <<<"$b") s, total $(cut -d' ' -f2 <<<"$b") s, cpu $(cut -d' ' -f3 <<<"$b") s"
    results+=("$a $b")
done
printf '%s\n' "${results[@]}" | python3 -c '
import statistics, sys
rows = [list(map(float, l.split())) for l in sys.stdin if l.strip()]
med = lambda i: statistics.median(r[i] for r in rows)
r1, t1, c1, r2, t2, c2 = (med(i) for i in range(6))
runs_x = [r[0] / r[3] for r in rows]
tot_x = [r[1] / r[4] for r in rows]
print(f"median jobs 1: runs {r1:.2f} s, total {t1:.2f} s, cpu {c1:.2f} s")
print(f"median jobs 2: runs {r2:.2f} s, total {t2:.2f} s, cpu {c2:.2f} s")
print(f"speed-up of the medians: runs phase {r1 / r2:.2f}x, whole command {t1 / t2:.2f}x")
print("speed-up per pair: runs " + ", ".join(f"{x:.2f}" for x in runs_x)
      + "; total " + ", ".join(f"{x:.2f}" for x in tot_x))
'
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
