#!/usr/bin/env bash
# Instructions per control-law update, with callgrind (valgrind):
#   scripts/law_instructions.sh [experiment ...]   (shipped scenario names; default: the laws of
#   the measured experiments of benches/common/mod.rs and deluca_lanari_ulivi_inversion)
# Prints one JSON line per law: instructions per update (mean over 1000 updates at the
# mid-motion reading of the law_update bench). With CG_KEEP=dir, keeps each profile as
# dir/<experiment>.cg for callgrind_annotate.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --example law_instructions >/dev/null 2>&1
bin=target/release/examples/law_instructions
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
