#!/usr/bin/env bash
# Set up and run the main job: install the Python package (Rust extension built by maturin) into
# a virtualenv, then simulate a shipped De Luca–Siciliano scenario to a plot and a metrics file,
# and animate the eq. 8 regulation (the README's GIF).
#   bash scripts/demo.sh            -> demo.png, demo.json, docs/deluca_siciliano_eq8.gif
#   SCENARIO=scenarios/other.toml bash scripts/demo.sh
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v cargo >/dev/null 2>&1; then
  echo "cargo not found: install a Rust toolchain first (https://rustup.rs)" >&2
  exit 1
fi
PYTHON=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PYTHON" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
echo "== pip install .[plot] (builds the Rust extension in release mode; first time takes a few minutes)"
.venv/bin/python -m pip install --quiet ".[plot]"

SCENARIO=${SCENARIO:-$(ls scenarios/deluca_siciliano*.toml | head -n 1)}
echo "== python -m flexarm run $SCENARIO --plot demo.png --json demo.json"
.venv/bin/python -m flexarm run "$SCENARIO" --plot demo.png --json demo.json
echo "== wrote demo.png and demo.json"

# The arm itself, bending on its way from -90 deg to -45 deg (the deflection drawn 3 times
# larger, as the frame says): 180 frames, 480 x 480, about 330 kB.
GIF=docs/deluca_siciliano_eq8.gif
echo "== python -m flexarm run deluca_siciliano_eq8 --animate $GIF --magnify 3"
.venv/bin/python -m flexarm run deluca_siciliano_eq8 --animate "$GIF" --magnify 3 >/dev/null
echo "== wrote $GIF"
