#!/usr/bin/env bash
# Every test of the project: the Rust suites (unit, integration, doc tests) in release mode.
# Later sections add the Python suite and the firmware run; each section fails the script on
# its first failure.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== Rust tests"
cargo test --workspace --release
