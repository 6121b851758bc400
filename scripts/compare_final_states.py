#!/usr/bin/env python3
"""Largest relative difference per experiment between two `examples/final_states` outputs.

Relative to max(|a|, |b|, floor) per entry, floor = 1e-12 · (largest |entry| of that state),
so that entries that are round-off residuals near 0 do not dominate.
"""
import json
import sys

a = {r["experiment"]: r for r in map(json.loads, open(sys.argv[1]))}
b = {r["experiment"]: r for r in map(json.loads, open(sys.argv[2]))}
worst_all = 0.0
width = max((len(n) for n in a), default=0)
for name in a:
    if name not in b:
        print(f"{name}: missing in {sys.argv[2]}")
        continue
    x, y = a[name]["state"], b[name]["state"]
    scale = max(max(abs(v) for v in x), 1e-300)
    worst = max(abs(p - q) / max(abs(p), abs(q), 1e-12 * scale) for p, q in zip(x, y))
    worst_all = max(worst_all, worst)
    print(f"{name:{width}s} max relative difference {worst:.2e}")
print(f"all: {worst_all:.2e}")
