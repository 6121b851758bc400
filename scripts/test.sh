#!/usr/bin/env bash
# Every test of the project: the Rust suites (unit, integration, doc tests) in release mode.
# Later sections add the Python suite and the firmware run; each section fails the script on
# its first failure.
set -euo pipefail
cd "$(dirname "$0")/.."

# tests/firmware_qemu.rs runs the Cortex-M4F firmware in QEMU and fails (never skips) without
# it: install Debian's qemu-system-arm when it is missing (as root, or through sudo).
if ! command -v qemu-system-arm >/dev/null 2>&1; then
  echo "== installing qemu-system-arm (for tests/firmware_qemu.rs)"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq qemu-system-arm >/dev/null
fi
# The firmware is built for thumbv7em-none-eabihf.
rustup target add thumbv7em-none-eabihf >/dev/null 2>&1 || true

echo "== Rust tests"
cargo test --workspace --release

# The Python suite: a fresh virtualenv (.venv, ignored by git), the package built by maturin in
# release mode into the same target/ as above (so the Rust crates are not compiled twice), then
# pytest (python/tests, warnings are errors) and mypy's stubtest on the typed stubs.
echo "== Python: venv, pip install .[test], pytest, stubtest"
PYTHON=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  "$PYTHON" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet ".[test]"
FLEXARM_CLI="$PWD/target/release/flexarm" .venv/bin/python -m pytest python/tests -q
.venv/bin/python -m mypy.stubtest flexarm
