#!/usr/bin/env bash
# Instructions per control-law update, with callgrind (valgrind):
#   scripts/law_instructions.sh [experiment ...]   (shipped scenario names; default: the laws of
#   the measured experiments of benches/common/mod.rs and deluca_lanari_ulivi_inversion)
# Prints one JSON line per law: instructions per update (mean over 1000 updates at the
# mid-motion reading of the law_update bench). With CG_KEEP=dir, keeps each profile as
# dir/<experiment>.cg for callgrind_annotate.
#
#   scripts/law_instructions.sh --spread [experiment ...]   (default: issue 13's moves of the
#   three arms, unshaped, ZV, ZVD, EI, two-mode EI and LQR, and `delay_line`,
#   flex_ctrl::shaping's DiscreteShaper alone)
# Prints one JSON line per law: min/max/mean instructions per update over 100 states of its
# own run, 37 periods apart (10 updates each; the delay line: 100 groups of 10 random samples),
# and the spread (max − min) / mean: 0 when the count does not depend on the state.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --example law_instructions >/dev/null 2>&1
bin=target/release/examples/law_instructions
if [ "${1:-}" = "--spread" ]; then
  shift
  if [ $# -eq 0 ]; then
    # Each arm unshaped, ZV, ZVD, EI (and the two-link arm's two-mode EI, the two-segment arm's
    # EI at V_tol = 4 %), each arm's LQR.
    for arm in feliu two_segment deluca_siciliano; do
      for shaper in unshaped zv zvd ei; do
        set -- "$@" "shaping_${arm}_${shaper}"
      done
    done
    set -- "$@" shaping_deluca_siciliano_ei_two_mode shaping_two_segment_ei_tight \
      shaping_feliu_lqr shaping_two_segment_lqr \
      shaping_deluca_siciliano_lqr delay_line
  fi
  groups=100
  per=10
  for exp in "$@"; do
    dir=$(mktemp -d)
    if [ "$exp" = delay_line ]; then
      args=(--delay-line "$groups" "$per")
      region=measured_shaper_samples
    else
      args=(--spread "$exp" "$groups" "$per")
      region=measured_updates
    fi
    valgrind --tool=callgrind --callgrind-out-file="$dir/cg.out" \
      --toggle-collect="*${region}*" --dump-after="law_instructions::${region}" \
      "$bin" "${args[@]}" 2>"$dir/log" >/dev/null
    python3 - "$dir" "$exp" "$per" <<'PY'
import glob, json, sys
d, exp, per_region = sys.argv[1], sys.argv[2], int(sys.argv[3])
per = []
for f in glob.glob(d + "/cg.out.*"):
    part, total = None, None
    for line in open(f):
        if line.startswith("part:"):
            part = int(line.split()[1])
        if line.startswith("totals:") or line.startswith("summary:"):
            total = int(line.split()[1])
    if total:
        per.append((part, total / per_region))
per = [t for _, t in sorted(per)]
lo, hi = min(per), max(per)
mean = sum(per) / len(per)
print(json.dumps({"law": exp, "states": len(per), "per_state": per_region,
                  "instr_per_update_min": round(lo), "instr_per_update_max": round(hi),
                  "instr_per_update_mean": round(mean), "spread": round((hi - lo) / mean, 5)}))
PY
    rm -rf "$dir"
  done
  exit 0
fi
if [ $# -eq 0 ]; then
  mapfile -t names < <("$bin" --list)
  set -- "${names[@]}"
fi
updates=1000
for exp in "$@"; do
  dir=$(mktemp -d)
  valgrind --tool=callgrind --callgrind-out-file="$dir/cg.out" \
    --toggle-collect='*measured_updates*' "$bin" "$exp" "$updates" 2>"$dir/log" >/dev/null
  total=$(grep -E '^(summary|totals):' "$dir/cg.out" | head -1 | awk '{print $2}')
  python3 -c "import json,sys; print(json.dumps({'law': sys.argv[1], 'instr_per_update': round(int(sys.argv[2]) / int(sys.argv[3]))}))" \
    "$exp" "$total" "$updates"
  if [ -n "${CG_KEEP:-}" ]; then
    mkdir -p "$CG_KEEP"
    cp "$dir/cg.out" "$CG_KEEP/$exp.cg"
  fi
  rm -rf "$dir"
done
