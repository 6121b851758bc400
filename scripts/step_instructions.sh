#!/usr/bin/env bash
# Instructions per closed-loop step across random states, with callgrind (valgrind):
#   scripts/step_instructions.sh [experiment ...]   (shipped scenario names; default: the
#   measured experiments of benches/common/mod.rs, `--list`; every shipped one: `--list-all`)
# Prints one JSON line per experiment: min/max/mean instructions per step over 100 states
# (10 steps each) and the spread (max − min) / mean.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --example step_instructions >/dev/null 2>&1
bin=target/release/examples/step_instructions
if [ $# -eq 0 ]; then
  # The measured experiments (benches/common/mod.rs).
  mapfile -t names < <("$bin" --list)
  set -- "${names[@]}"
fi
states=100
steps=10
for exp in "$@"; do
  dir=$(mktemp -d)
  valgrind --tool=callgrind --callgrind-out-file="$dir/cg.out" \
    --toggle-collect='*measured_steps*' --dump-after='step_instructions::measured_steps' \
    "$bin" "$exp" "$states" "$steps" 2>"$dir/log" >/dev/null
  python3 - "$dir" "$exp" "$steps" <<'PY'
import glob, json, sys
d, exp, steps = sys.argv[1], sys.argv[2], int(sys.argv[3])
per = []
for f in glob.glob(d + "/cg.out.*"):
    part = None
    total = None
    for line in open(f):
        if line.startswith("part:"):
            part = int(line.split()[1])
        if line.startswith("totals:") or line.startswith("summary:"):
            total = int(line.split()[1])
    if total:
        per.append((part, total / steps))
per = [t for _, t in sorted(per)]
lo, hi = min(per), max(per)
mean = sum(per) / len(per)
print(json.dumps({"experiment": exp, "states": len(per), "steps_per_state": steps,
                  "instr_per_step_min": round(lo), "instr_per_step_max": round(hi),
                  "instr_per_step_mean": round(mean), "spread": round((hi - lo) / mean, 5)}))
PY
  rm -rf "$dir"
done
