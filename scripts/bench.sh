#!/usr/bin/env bash
# Benchmarks of every stage, printed as one Markdown table (BENCHMARKS.md explains it).
#   scripts/bench.sh            full study (fe-prep to ~1e5 DOF, SciPy anchor, vdyn, vpost)
#   BENCH_QUICK=1 scripts/bench.sh   small sizes only (a minute or two)
# Wall times are medians of repeated runs of the release binaries on this machine; the
# SciPy anchor solves the very matrices fe-prep exports, in a virtual environment the
# script creates under target/bench-venv.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p fe-prep -p vdyn
[ -d crates/vpost ] && cargo build --release -q -p vpost || true
bin=target/release
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

venv=target/bench-venv
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check numpy scipy
fi

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(free -g | awk '/Mem:/ {print $2}') GiB; $(date -u +%F)"
echo
echo "| stage | case | DOF | modes | wall [ms] | parts [ms] | peak RSS [MB] | note |"
echo "|---|---|---|---|---|---|---|---|"

if [ -n "${BENCH_QUICK:-}" ]; then refines="1 4 20"; else refines="1 4 20 60 183"; fi
for r in $refines; do
  for nm in 4 20 50; do
    reps=5; [ "$r" -ge 60 ] && reps=1
    for i in $(seq $reps); do
      /usr/bin/time -f "%M" -o "$work/rss" "$bin/fe-prep" --refine "$r" --modes "$nm" --out "$work/b.modes" --force --summary-json -q > "$work/j$i.json"
      cat "$work/rss" >> "$work/rss.all"
    done
    tot=$(for i in $(seq $reps); do python3 -c "import json;print(json.load(open('$work/j$i.json'))['timings_ms']['total'])"; done | median)
    rss=$(sort -g "$work/rss.all" | tail -1); rm -f "$work/rss.all"
    python3 - "$work/j1.json" "$tot" "$rss" "$r" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); t = j["timings_ms"]
parts = f"asm {t['assembly']:.0f}, eig {t['eigen']:.0f} (factor {t.get('eigen:factorization',0):.0f}, solves {t.get('eigen:solves',0):.0f}, {t.get('eigen:iterations',0):.0f} it), inv {t['invariants']:.0f}"
print(f"| fe-prep | refine {sys.argv[4]} ({j['solver']}) | {j['dof']} | {len(j['frequencies_hz'])} | {float(sys.argv[2]):.1f} | {parts} | {int(sys.argv[3])/1024:.0f} | max backward error {max(j['eigen_backward_errors']):.0e} |")
PY
  done
done

# SciPy eigsh anchor on the same matrices (20 modes).
if [ -n "${BENCH_QUICK:-}" ]; then anchors="20"; else anchors="20 183"; fi
for r in $anchors; do
  "$bin/fe-prep" --refine "$r" --modes 20 --out "$work/a.modes" --force --export "$work/ex" -q
  ours=$(for i in 1 2 3; do "$bin/fe-prep" --refine "$r" --modes 20 --out "$work/a.modes" --force --summary-json -q | python3 -c "import json,sys;print(json.load(sys.stdin)['timings_ms']['eigen'])"; done | median)
  "$bin/fe-prep" --refine "$r" --modes 20 --out "$work/a.modes" --summary-json -q > "$work/ours.json"
  "$venv/bin/python" scripts/eigsh_anchor.py "$work/ex" 20 > "$work/scipy.json"
  python3 - "$work/ours.json" "$work/scipy.json" "$ours" <<'PY'
import json, sys
o = json.load(open(sys.argv[1])); s = json.load(open(sys.argv[2])); ours = float(sys.argv[3])
df = max(abs(a / b - 1) for a, b in zip(o["frequencies_hz"], s["frequencies_hz"]))
print(f"| eigen anchor | fe-prep sparse vs SciPy {s['scipy']} eigsh shift-invert | {s['dof']} | 20 | {ours:.0f} vs {s['eigsh_ms']:.0f} | ratio ours/SciPy = {ours / s['eigsh_ms']:.2f} | SciPy {s['peak_rss_mb']:.0f} | frequencies agree to {df:.1e} |")
PY
  rm -rf "$work/ex"
done

# vdyn: the paper run (damped, 4 s) with 4, 10, 20, 50 modes.
"$bin/fe-prep" --modes 50 --out "$work/m50.modes" -q
for nm in 4 10 20 50; do
  for i in 1 2 3; do
    "$bin/vdyn" --modes-file "$work/m50.modes" --modes "$nm" -o "$work/v.mcap" 2> "$work/v$i.txt" > /dev/null || true
  done
  python3 - "$nm" "$work"/v1.txt "$work"/v2.txt "$work"/v3.txt <<'PY'
import re, sys, statistics
walls, line = [], ""
for f in sys.argv[2:]:
    t = open(f).read()
    m = re.search(r"simulated ([\d.]+) s in ([\d.]+) s wall: ([\d.]+)x real time; (\d+) steps, (\d+) rejected, (\d+) f-evals", t)
    if m:
        walls.append(float(m.group(2))); line = m
if line:
    w = statistics.median(walls) * 1e3; steps, fe = int(line.group(4)), int(line.group(6))
    print(f"| vdyn | paper run, 4 s, with MCAP log | - | {sys.argv[1]} | {w:.1f} | {steps} steps, {fe} f-evals, {fe/steps:.2f} f-evals/step, {w*1e3/fe:.1f} us/f-eval | - | {float(line.group(1))/(w/1e3):.0f}x real time |")
else:
    print(f"| vdyn | paper run | - | {sys.argv[1]} | failed | - | - | see vdyn output |")
PY
done

if [ -x "$bin/vpost" ]; then
  echo "| vpost | see \`cargo bench -p flexvd-post\` (frames per second at 1280x720) | | | | | | |"
fi
