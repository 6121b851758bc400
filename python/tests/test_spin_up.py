"""The shipped spin-up beam (issue 15 items 4-5) through Python: ``flexarm.simulate`` of a
``spin_up_*`` name runs the prescribed hub motion; the stiffened run stays below the
quasi-static deflection bound and does not grow, the unstiffened run above the first cantilever
frequency comes back flagged ``diverged`` with what it computed, and the recorded input is the
hub torque."""

from __future__ import annotations

import math

import numpy as np

import flexarm

RHO_A, LENGTH, EI, RAMP = 1.2, 10.0, 1.4e4, 15.0
OMEGA_1 = 1.875104068711961 ** 2 * math.sqrt(EI / (RHO_A * LENGTH ** 4))


def _quasi_static(rate):
    """Tip deflection of the non-rotating cantilever under the peak inertial load
    ρA x θ̈_max, θ̈_max = 2 Ωs / T: 11 q₀ ℓ⁴ / (120 EI), q₀ = ρA ℓ θ̈_max."""
    return 11.0 * RHO_A * LENGTH ** 5 * (2.0 * rate / RAMP) / (120.0 * EI)


def _peak(r, t0, t1):
    keep = (r.t >= t0 - 1e-9) & (r.t <= t1 + 1e-9)
    return float(np.abs(r.tip[keep]).max())


def test_the_stiffened_spin_up_is_bounded():
    r = flexarm.simulate("spin_up_stiffened_6")
    assert not r.diverged
    assert r.coordinate_names[0] == "theta1" and len(r.coordinate_names) == 6
    peak = _peak(r, 0.0, 30.0)
    assert peak < _quasi_static(6.0)
    assert 0.5 * _quasi_static(6.0) < peak
    assert _peak(r, 25.0, 30.0) <= 1.01 * _peak(r, 15.0, 20.0)
    assert r.metrics.max_error == peak
    # The hub follows θ = Ωs (t − T/2) after the ramp; u is the torque that holds it there.
    assert abs(r.q[-1, 0] - 6.0 * (30.0 - RAMP / 2.0)) < 1e-9
    assert np.all(np.isfinite(r.u)) and np.abs(r.u).max() > 0.0


def test_the_unstiffened_spin_up_above_the_first_frequency_diverges():
    r = flexarm.simulate("spin_up_unstiffened_4")
    assert r.diverged
    assert r.diverged_at == r.t[-1]
    assert r.diverged_at > RAMP + 2.0, "stopped after the ramp, at the constant spin"
    assert "divergence_bound" in r.diverged_reason
    assert np.all(np.isfinite(r.tip))
    # What it computed: growing as e^{λt}, λ = √(Ωs² − ω₁²), over the last recorded second.
    at = r.diverged_at
    growth = math.log(_peak(r, at - 1.0, at) / _peak(r, at - 2.0, at - 1.0))
    lam = math.sqrt(16.0 - OMEGA_1 ** 2)
    assert abs(growth - lam) < 1e-6 * lam
    # The stiffened run at the same Ωs stays bounded.
    assert not flexarm.simulate("spin_up_stiffened_4").diverged


def test_below_the_first_frequency_the_unstiffened_run_is_bounded():
    r = flexarm.simulate("spin_up_unstiffened_2")
    assert not r.diverged
    # The static bound divided by the lowest modal stiffness ratio reached, 1 − Ωs²/ω₁².
    assert _peak(r, 0.0, 30.0) < _quasi_static(2.0) / (1.0 - 4.0 / OMEGA_1 ** 2)
    assert _peak(r, 25.0, 30.0) <= 1.01 * _peak(r, 15.0, 20.0)
