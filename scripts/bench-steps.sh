#!/usr/bin/env bash
# What bounds vdyn's Adams steps (docs/vdyn-performance.md, "Eighth round"): the steps of
# the paper run (4 and 20 modes) and of the 20 s class C ride at four tolerances, and the
# mean step before and after the bump against the highest natural frequency of the
# linearized vehicle (`vdyn --linear`). A step that barely lengthens when the tolerance
# is loosened 1000x is bound by the explicit formulas' stability, or at high orders by
# stability and accuracy at once; one that doubles is bound by accuracy. The second
# table ("Ninth round") tells them apart: it splits the paper run's steps by phase (runs
# ending at 0.5, 2.9, 3.1 and 4 s, the differences of their step counts), sets the
# mean steps per phase beside the stability limits `vdyn --linear` prints for the
# orders the run uses, and caps the order. On the flat road the step sits at the low
# orders' limits (stability); after the bump fewer orders cost more steps (accuracy
# binds too). Step counts and sizes do not depend on the machine's load; the script
# takes about two minutes. Prints two Markdown tables.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p fe-prep -p vdyn -p vpost
bin=target/release
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$bin/fe-prep" -q --out "$work/m4.modes"
"$bin/fe-prep" -q --modes 20 --out "$work/m20.modes"

vdyn_out() { # vdyn arguments... -> its stdout and stderr (stops the script if it fails)
  local out
  if ! out=$("$bin/vdyn" "$@" 2>&1); then
    echo "bench-steps: vdyn $* failed:" >&2
    echo "$out" >&2
    exit 1
  fi
  echo "$out"
}
steps() { # vdyn arguments... -> the step count of the run
  local out n
  out=$(vdyn_out "$@" -o "$work/x.mcap") || exit 1
  n=$(sed -n 's/.* \([0-9]*\) steps,.*/\1/p' <<< "$out")
  [ -n "$n" ] || { echo "bench-steps: no step count in vdyn's summary for: $*" >&2; exit 1; }
  echo "$n"
}
limits() { # vdyn arguments... -> the 12 step limits [ms] of orders 1..12 (`--linear`)
  local out
  out=$(vdyn_out "$@" --linear) || exit 1
  awk '$1 == "h" && $2 == "[ms]" {for (i = 3; i <= NF; i++) printf "%s ", $i}' <<< "$out"
}
fmax() { # vdyn arguments... -> the highest natural frequency [Hz] at static equilibrium
  local out
  out=$(vdyn_out "$@" --linear) || exit 1
  awk '$1 ~ /^[0-9.]+$/ && $2 ~ /^[0-9.]+$/ {if ($1 > m) m = $1} END {print m}' <<< "$out"
}

echo "machine-independent (step counts); $(date -u +%F)"
echo
echo "| case | f_max [Hz] | steps at rtol 1e-7 / 1e-6 / 1e-5 / 1e-4 (atol rtol/100) | 1e-7 over 1e-4 | mean step 0.5-2.9 s [ms] (h omega_max, order) | mean step 3.1-4 s [ms] (h omega_max, order) |"
echo "|---|---|---|---|---|---|"
for c in "paper, 4 modes|--modes-file $work/m4.modes" \
         "paper, 20 modes|--modes-file $work/m20.modes --modes 20" \
         "20 s class C ride, 4 modes|--modes-file $work/m4.modes --vehicle fixtures/dune-buggy-iso-c.toml"; do
  name=${c%%|*}
  read -r -a args <<< "${c#*|}"
  f=$(fmax "${args[@]}")
  counts=()
  for tol in 1e-7:1e-9 1e-6:1e-8 1e-5:1e-7 1e-4:1e-6; do
    n=$(steps "${args[@]}" --rtol "${tol%%:*}" --atol "${tol#*:}")
    counts+=("$n")
  done
  "$bin/vdyn" -q "${args[@]}" -o "$work/run.mcap"
  "$bin/vpost" -q --log "$work/run.mcap" --modes-file "${args[1]}" --csv -o "$work/csv" > /dev/null
  python3 - "$name" "$f" "${counts[*]}" "$work/csv/run.csv" <<'PY'
import csv, math, sys
name, f, counts, path = sys.argv[1], float(sys.argv[2]), sys.argv[3].split(), sys.argv[4]
rows = [(float(r["t_s"]), float(r["step_size_s"]), int(float(r["order"]))) for r in csv.DictReader(open(path))]
w = 2 * math.pi * f
def phase(a, b):
    hs = [(h, k) for t, h, k in rows if a <= t < b and h > 0]
    if not hs:
        return "-"
    h = sum(x for x, _ in hs) / len(hs)
    orders = sorted({k for _, k in hs}, key=lambda k: -sum(1 for _, o in hs if o == k))[:2]
    return f"{h * 1e3:.2f} ({h * w:.2f}, {'-'.join(map(str, sorted(orders)))})"
t_end = rows[-1][0]
# The ride has no bump: its two columns are its first and second halves.
a, b = ((0.5, 2.9), (3.1, 4.01)) if t_end <= 4.01 else ((0.5, t_end / 2), (t_end / 2, t_end + 1))
ratio = int(counts[0]) / int(counts[-1])
print(f"| {name} | {f:.1f} | {' / '.join(counts)} | {ratio:.2f} | {phase(*a)} | {phase(*b)} |")
PY
done

echo
echo "| paper run | steps 0-0.5 / 0.5-2.9 / 2.9-3.1 / 3.1-4 s | mean step 0.5-2.9 s [ms] (per step; weighted by time) against the order 1 / 2 / 3 limits | mean step 3.1-4 s [ms] (per step; by time) against the order 7 / 8 limits | steps at max order 12 / 8 / 6 / 4 |"
echo "|---|---|---|---|---|"
for c in "4 modes|--modes-file $work/m4.modes" \
         "20 modes|--modes-file $work/m20.modes --modes 20"; do
  name=${c%%|*}
  read -r -a args <<< "${c#*|}"
  lim=$(limits "${args[@]}")
  ends=()
  for t in 0.5 2.9 3.1; do
    ends+=("$(steps "${args[@]}" --t-end "$t")")
  done
  capped=()
  for k in 12 8 6 4; do
    capped+=("$(steps "${args[@]}" --max-order "$k")")
  done
  "$bin/vdyn" -q "${args[@]}" -o "$work/run.mcap"
  "$bin/vpost" -q --log "$work/run.mcap" --modes-file "${args[1]}" --csv -o "$work/csv" > /dev/null
  python3 - "$name" "$lim" "${ends[*]} ${capped[0]}" "${capped[*]}" "$work/csv/run.csv" <<'PY'
import csv, sys
name, lim = sys.argv[1], [float(x) for x in sys.argv[2].split()]
ends, capped, path = [int(x) for x in sys.argv[3].split()], sys.argv[4].split(), sys.argv[5]
rows = [(float(r["t_s"]), float(r["step_size_s"])) for r in csv.DictReader(open(path))]
n = [ends[0]] + [b - a for a, b in zip(ends, ends[1:])]
def by_time(a, b):
    hs = [h for t, h in rows if a <= t < b and h > 0]
    return 1e3 * sum(hs) / len(hs)
flat, after = 2.4 / n[1] * 1e3, 0.9 / n[3] * 1e3
print(f"| {name} | {' / '.join(map(str, n))} | {flat:.2f}; {by_time(0.5, 2.9):.2f} against {lim[0]:.2f} / {lim[1]:.2f} / {lim[2]:.2f} | "
      f"{after:.2f}; {by_time(3.1, 4.01):.2f} against {lim[6]:.2f} / {lim[7]:.2f} | {' / '.join(capped)} |")
PY
done
