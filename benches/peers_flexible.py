#!/usr/bin/env python3
"""The flexible-link peer side by side (issue 15, item 6): the Feliu light arm (one
Euler-Bernoulli link, l = 1 m, rho = 0.1 kg/m, EI = 6.5 N m^2, a 0.1 kg point payload) on a
hub of inertia J_h = 0.1 kg m^2 turning freely on a hinge (u = 0), no damping, no gravity.

Simulated by
  (a) MuJoCo 4.x: a 1-D `flexcomp` of 10, 20 and 40 edges with `<elasticity young=...>`
      (MuJoCo's 1-D bending stiffness is E pi r^4 / 4, checked below by a static
      cantilever), edge equality constraints (solref = 2 timesteps, so the rod does not
      stretch), the clamp: vertex 0 at x = -l/N (inside the hub) and vertex 1 at x = 0 both
      pinned to a hub body on a hinge (the hinge's armature is the hub inertia, so the hub
      carries the inertial load), N free vertices at x = l/N ... l with the lumped masses of
      a uniform beam (rho l/N each, half at the tip, plus the payload). Semi-implicit
      Euler at dt = 1/omega_max, omega_max = 4 (N/l)^2 sqrt(EI/rho) the highest frequency of
      the lumped beam (half the method's stability limit). Frequencies from a free-vibration
      run (a tip impulse, 10 s): the tip deflection in the hub frame, Blackman-Harris FFT peaks
      refined by a least-squares fit of damped sinusoids (scipy).
  (b) flexarm: `plant.modes_per_link` = 1 ... 6 (open loop, zero torque): frequencies from
      `flexarm.modes(..., joints="free")`; time per simulated second from `flexarm.simulate`
      of the same 10 s free vibration (RK4 at h <= 1/omega_M, omega_M the highest
      clamped-mass mode: 1 kHz control rate, ceil(1e-3 omega_M) sub-steps).
Against: the roots of the hub-beam continuum frequency equation (docs/models.md, "Modes per
link"), solved here by brentq. Every figure is from this one run: the relative error of the
first two bending frequencies, and time per simulated second (best of --repeats, the run
alone: no model compilation), with ratios to MuJoCo at each edge count: the cheapest flexarm
mode count at least as accurate on both frequencies.

Second, the spin-up beam of Kane, Ryan and Banerjee (1987): l = 10 m, rho A = 1.2 kg/m,
EI = 1.4e4 N m^2, no gravity, the hub angle prescribed by theta' = (Omega_s/T)(t - (T/2 pi)
sin(2 pi t/T)) for t < T = 15 s, then Omega_s, for Omega_s = 4, 6, 10 rad/s; the tip
deflection w(l) in the rotating (hub) frame over 0-30 s, sampled every 10 ms.
  (a) MuJoCo: the same flexcomp construction at 10, 20, 40 edges, the hub a hinge of armature
      1e9 kg m^2 driven kinematically: before every step the hub force is the armature times
      the acceleration that puts the hinge on the profile at the step's end, so the beam is
      coupled to the hub's acceleration through the mass matrix (checked: the beam's reaction
      torque at T/2 against the rigid beam's rho A l^3/3 theta''). Its first two cantilever
      frequencies (the hub undriven on that armature, a tip impulse) against Euler-Bernoulli.
      dt <= 1/omega_max with a whole number of steps per sample.
  (b) flexarm: `stiffening = "centrifugal"` at 1 ... 6 modes, the hub prescribed
      (`flex_dyn::prescribed::PrescribedJoints`), RK4 at 1 ms (6 modes also at 0.5 ms), from
      `examples/spin_up_beam.rs --csv` (the Rust API; time per simulated second measured there,
      best of --repeats).
Reference: flexarm at 6 modes (converged: the 5-vs-6-mode and the dt-halving differences are
printed; MuJoCo's rod is stiffness-deficient like 1/N, its extrapolation 2 w_40 - w_20 is
printed against the reference). Errors: peak |w(l)| and the RMS difference over 0-30 s, both
relative to the reference's; MuJoCo's time per simulated second is the engine alone (mj_step
with nstep, 5 s more at Omega_s), the loop with the per-step drive set from Python beside it.

    pip install numpy scipy mujoco   (and flexarm: pip install ".[test]")
    cargo build --release --example spin_up_beam
    python3 benches/peers_flexible.py [--repeats N] [--json out.json] [--only feliu|spin-up]
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import time

import numpy as np
from scipy.optimize import brentq, least_squares
from scipy.signal import find_peaks
from scipy.signal.windows import blackmanharris

import flexarm

# The Feliu light arm (FlexibleArmParams::feliu_light_arm), undamped.
LENGTH, RHO, EI, HUB, PAYLOAD = 1.0, 0.1, 6.5, 0.1, 0.1
SECONDS = 10.0
EDGES = (10, 20, 40)
RADIUS = 0.005  # m: the flex's capsule radius; young = EI / (pi r^4 / 4)


# ------------------------------------------------------------------ the continuum

def continuum_determinant(z, jh, mu, jp):
    """The hub-beam frequency equation at z = beta l (docs/models.md), / cosh^2 z."""
    s, co, sh, ch = math.sin(z), math.cos(z), math.sinh(z), math.cosh(z)
    z3 = z ** 3
    m = np.array([
        [z3 * jh, z3 * jh, 2.0],
        [-s - z3 * jp * co, sh - z3 * jp * ch, ch + co - z3 * jp * (sh + s)],
        [-co + z * mu * s, ch + z * mu * sh, sh - s + z * mu * (ch - co)],
    ])
    return np.linalg.det(m) / (ch * ch)


def continuum_frequencies_hz(count):
    jh, mu, jp = HUB / (RHO * LENGTH ** 3), PAYLOAD / (RHO * LENGTH), 0.0
    grid = np.arange(1e-3, 40.0, math.pi / 2000)
    vals = [continuum_determinant(z, jh, mu, jp) for z in grid]
    roots = []
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]):
        if fa * fb < 0:
            roots.append(brentq(continuum_determinant, a, b, args=(jh, mu, jp), xtol=1e-15))
        if len(roots) == count:
            break
    return [(z / LENGTH) ** 2 * math.sqrt(EI / RHO) / (2 * math.pi) for z in roots]


# ------------------------------------------------------------------ MuJoCo

def flex_beam(length, rho, ei, radius, edges, dt, hub_armature):
    """A 1-D flexcomp beam of `edges` free edges clamped to a hub body on a z hinge: vertex 0
    at x = -l/N (inside the hub) and vertex 1 at x = 0 pinned to the hub, N free vertices at
    x = l/N ... l carrying the lumped masses of a uniform beam (rho l/N each, half at the tip;
    flexcomp spreads its mass evenly over the vertices). Returns (model, tip body id)."""
    import mujoco

    h = length / edges
    young = ei / (math.pi * radius ** 4 / 4)
    xml = f"""
<mujoco>
  <option timestep="{dt:.12e}" gravity="0 0 0" integrator="Euler">
    <flag contact="disable"/>
  </option>
  <worldbody>
    <body name="hub">
      <joint name="hub" type="hinge" axis="0 0 1" armature="{hub_armature:.9e}"/>
      <geom type="sphere" size="{radius * 2}" mass="1e-9" contype="0" conaffinity="0"/>
      <flexcomp name="beam" type="grid" count="{edges + 2} 1 1" spacing="{h} 1 1"
                pos="{(length - h) / 2} 0 0" dim="1" radius="{radius}" mass="{rho * length}">
        <edge equality="true" solref="{2 * dt:.9e} 1"/>
        <elasticity young="{young:.9e}"/>
        <contact contype="0" conaffinity="0"/>
        <pin id="0 1"/>
      </flexcomp>
    </body>
  </worldbody>
</mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    bodies = list(m.flex_vertbodyid)
    for b in bodies[2:-1]:
        m.body_mass[b] = rho * h
    m.body_mass[bodies[-1]] = rho * h / 2
    return m, bodies[-1]


def mujoco_model(edges):
    omega_max = 4.0 * (edges / LENGTH) ** 2 * math.sqrt(EI / RHO)
    dt = 1.0 / omega_max
    m, tip = flex_beam(LENGTH, RHO, EI, RADIUS, edges, dt, HUB)
    m.body_mass[tip] += PAYLOAD
    return m, tip, dt


def tip_in_hub_frame(d, tip):
    """The tip's position in the hub frame (m); [1] is the deflection normal to the beam. The
    hub's frame and the tip's position come from the same kinematics pass (after mj_step both
    are those of the step's start, so the pair is consistent)."""
    hub = 1
    return d.xmat[hub].reshape(3, 3).T @ (d.xpos[tip] - d.xpos[hub])


def tip_deflection(m, d, tip):
    """The tip's displacement normal to the beam in the hub frame (m)."""
    return tip_in_hub_frame(d, tip)[1]


def fit_frequencies(t, w, count):
    """The `count` lowest spectral peaks of w(t) (Hz), refined by least squares on a sum of
    damped sinusoids at the strongest peaks."""
    w = w - w.mean()
    n = len(w)
    pad = 16 * n
    # Blackman-Harris: sidelobes below 1e-4 of a peak, so every peak above that is a mode.
    spec = np.abs(np.fft.rfft(w * blackmanharris(n), pad))
    freqs = np.fft.rfftfreq(pad, t[1] - t[0])
    peaks, _ = find_peaks(spec, height=1e-4 * spec.max(), distance=4 * 16)
    guess = [freqs[i] for i in peaks[: count + 2]]

    def model(p):
        out = np.zeros_like(t)
        for k in range(len(guess)):
            f, a, b, s = p[4 * k: 4 * k + 4]
            out += np.exp(-s * t) * (a * np.cos(2 * np.pi * f * t) + b * np.sin(2 * np.pi * f * t))
        return out

    p0 = []
    for f in guess:
        c, s_ = np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t)
        p0 += [f, 2 * np.mean(w * c), 2 * np.mean(w * s_), 0.0]
    fit = least_squares(lambda p: model(p) - w, p0, x_scale="jac")
    return sorted(fit.x[0::4])[:count]


def run_mujoco(edges, repeats):
    import mujoco

    m, tip, dt = mujoco_model(edges)
    record_every = max(1, int(round(1e-3 / dt)))
    steps = int(round(SECONDS / dt)) // record_every * record_every

    def go():
        d = mujoco.MjData(m)
        d.qvel[m.body_dofadr[tip] + 1] = 1e-3  # a tip impulse: 0.1 mm/s normal to the beam
        mujoco.mj_forward(m, d)
        w = [tip_deflection(m, d, tip)]
        for _ in range(steps // record_every):
            mujoco.mj_step(m, d, nstep=record_every)  # the steps between samples in C
            w.append(tip_deflection(m, d, tip))
        return np.array(w)

    best, w = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        w = go()
        best = min(best, time.perf_counter() - t0)
    t = np.arange(len(w)) * dt * record_every
    return dict(peer="mujoco", resolution=f"{edges} edges", dt_s=dt, steps=steps,
                frequencies_hz=fit_frequencies(t, w, 2), time_per_simulated_s=best / SECONDS,
                finite=bool(np.all(np.isfinite(w))), amplitude_m=float(np.abs(w).max()))


def mujoco_static_bending_stiffness(edges):
    """EI of the MuJoCo rod from a static cantilever (hub fixed): the tip compliance c of the
    linearized constrained statics, EI = l^3 / (3 c)."""
    import mujoco

    m, tip, _ = mujoco_model(edges)
    m.opt.jacobian = mujoco.mjtJacobian.mjJAC_DENSE  # efc_J as a dense matrix
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    nv = m.nv
    q0 = d.qpos.copy()

    def passive(q):
        d.qpos[:] = q
        d.qvel[:] = 0
        mujoco.mj_forward(m, d)
        return d.qfrc_passive.copy()

    f0 = passive(q0)
    k = np.zeros((nv, nv))
    for i in range(1, nv):  # the hub's dof (0) held
        dq = np.zeros(nv)
        dq[i] = 1e-7
        q = q0.copy()
        mujoco.mj_integratePos(m, q, dq, 1.0)
        k[:, i] = -(passive(q) - f0) / 1e-7
    k[0, 0] = 1e12
    d.qpos[:] = q0
    mujoco.mj_forward(m, d)
    jac = d.efc_J.reshape(d.nefc, nv)
    jp = np.zeros((3, nv))
    mujoco.mj_jacBody(m, d, jp, None, tip)
    kkt = np.block([[k, jac.T], [jac, np.zeros((d.nefc, d.nefc))]])
    rhs = np.concatenate([jp[1], np.zeros(d.nefc)])
    x = np.linalg.lstsq(kkt, rhs, rcond=None)[0][:nv]
    return LENGTH ** 3 / (3 * (jp[1] @ x))


# ------------------------------------------------------------------ flexarm

def scenario(modes, substeps):
    return {
        "plant": {"kind": "flexible_arm", "preset": "feliu_light_arm", "damping": "none",
                  "modes_per_link": modes},
        "controller": {"kind": "open_loop", "signals": [{"kind": "constant", "value": 0.0}]},
        "control_rate_hz": 1000.0,
        "substeps": substeps,
        "duration_s": SECONDS,
    }


def run_flexarm(modes, repeats):
    clamped = flexarm.modes(scenario(modes, 1), joints="clamped").frequency_hz
    omega_max = 2 * math.pi * float(np.max(clamped))
    substeps = max(1, math.ceil(1e-3 * omega_max))
    s = scenario(modes, substeps)
    free = flexarm.modes(s, joints="free").frequency_hz
    n = 1 + modes
    s["initial_state"] = {"q": [0.0] * n, "qd": [0.0] + [1e-3] + [0.0] * (modes - 1)}
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = flexarm.simulate(s)
        best = min(best, time.perf_counter() - t0)
    return dict(peer="flexarm", resolution=f"{modes} mode{'s' if modes > 1 else ''}",
                dt_s=1e-3 / substeps,
                steps=int(SECONDS * 1000 * substeps), frequencies_hz=[float(f) for f in free[:2]],
                time_per_simulated_s=best / SECONDS, finite=not r.diverged)


# ------------------------------------------------------------------ the spin-up beam

# Kane, Ryan and Banerjee (1987): one 10 m link on a hub whose angle is prescribed, no gravity.
SPIN_LENGTH, SPIN_RHO, SPIN_EI, SPIN_RAMP_S = 10.0, 1.2, 1.4e4, 15.0
SPIN_RATES = (4.0, 6.0, 10.0)
SPIN_END_S, SPIN_SAMPLE_S = 30.0, 0.01
SPIN_RADIUS = 0.05  # m (the Feliu rod's radius/length ratio)
# The hub's armature (kg m^2): the drive force is this times the wanted hub acceleration, so the
# beam's reaction (~1e3 N m) moves the hub by ~1e-6 rad/s^2 per step, corrected at the next one.
DRIVE_ARMATURE = 1e9
SPIN_FREE_S = 20.0  # the cantilever free-vibration run


def spin_angle(t, rate):
    """The hub angle of the spin-up: the integral of (rate/T)(t - (T/2 pi) sin(2 pi t/T))."""
    T = SPIN_RAMP_S
    if t < T:
        return rate / T * (t * t / 2 + (T / (2 * math.pi)) ** 2 * (math.cos(2 * math.pi * t / T) - 1))
    return rate * (t - T / 2)


def spin_acceleration(t, rate):
    T = SPIN_RAMP_S
    return rate / T * (1 - math.cos(2 * math.pi * t / T)) if t < T else 0.0


def spin_model(edges):
    """The spin-up beam's flexcomp; dt <= 1/omega_max of the lumped beam with a whole number k of
    steps per 10 ms sample (flexarm's samples)."""
    omega_max = 4.0 * (edges / SPIN_LENGTH) ** 2 * math.sqrt(SPIN_EI / SPIN_RHO)
    k = math.ceil(SPIN_SAMPLE_S * omega_max)
    dt = SPIN_SAMPLE_S / k
    m, tip = flex_beam(SPIN_LENGTH, SPIN_RHO, SPIN_EI, SPIN_RADIUS, edges, dt, DRIVE_ARMATURE)
    return m, tip, dt, k


def cantilever_closed_form_rad_s():
    """The first two Euler-Bernoulli cantilever frequencies (beta l = 1.8751, 4.6941)."""
    c = math.sqrt(SPIN_EI / SPIN_RHO) / SPIN_LENGTH ** 2
    return [brentq(lambda z: math.cos(z) * math.cosh(z) + 1, a, b) ** 2 * c
            for a, b in ((1.0, 3.0), (4.0, 6.0))]


def mujoco_cantilever_rad_s(edges):
    """The MuJoCo spin-up beam's first two cantilever frequencies: the hub undriven on its 1e9
    kg m^2 armature (a clamp to ~J_beam/J = 4e-7), an initial velocity 1e-3 (x/l)^2 m/s normal
    to the beam (smooth, so the lumped beam's top modes, far above the sampling's Nyquist
    frequency, get next to nothing), 20 s sampled every ~1 ms, fitted as in the Feliu run."""
    import mujoco

    m, tip, dt, _ = spin_model(edges)
    d = mujoco.MjData(m)
    for b in m.flex_vertbodyid[2:]:
        x = m.body_pos[b][0]
        d.qvel[m.body_dofadr[b] + 1] = 1e-3 * (x / SPIN_LENGTH) ** 2
    mujoco.mj_forward(m, d)
    every = max(1, int(round(1e-3 / dt)))
    w = [tip_deflection(m, d, tip)]
    for _ in range(int(round(SPIN_FREE_S / (every * dt)))):
        mujoco.mj_step(m, d, nstep=every)
        w.append(tip_deflection(m, d, tip))
    t = np.arange(len(w)) * every * dt
    return [2 * math.pi * f for f in fit_frequencies(t, np.array(w), 2)]


def run_mujoco_spin(edges, rate):
    """The spin-up in MuJoCo: before every step the hub force is DRIVE_ARMATURE times the
    acceleration that brings the hinge (semi-implicit Euler) onto the profile at the step's
    end, so the hub follows the profile and the beam, coupled through the mass matrix, carries
    the hub's acceleration. Samples every 10 ms: w(l) in the hub frame, the hub error, the
    rod's stretch, and at t = T/2 the beam's reaction torque on the hub."""
    import mujoco

    m, tip, dt, k = spin_model(edges)
    d = mujoco.MjData(m)
    n = int(round(SPIN_END_S / SPIN_SAMPLE_S))
    half = int(round(SPIN_RAMP_S / 2 / SPIN_SAMPLE_S))
    verts = slice(1, edges + 2)  # the clamp vertex at x = 0 and the free ones
    w, hub_error, stretch, reaction = [0.0], 0.0, 0.0, float("nan")
    step = 0
    t0 = time.perf_counter()
    for j in range(1, n + 1):
        for _ in range(k):
            step += 1
            target = spin_angle(step * dt, rate)
            d.qfrc_applied[0] = DRIVE_ARMATURE * ((target - d.qpos[0]) / dt - d.qvel[0]) / dt
            mujoco.mj_step(m, d)
        if j == half:
            reaction = d.qfrc_applied[0] - DRIVE_ARMATURE * d.qacc[0]
        mujoco.mj_kinematics(m, d)  # positions at the step's end, as flexarm samples them
        w.append(tip_in_hub_frame(d, tip)[1])
        hub_error = max(hub_error, abs(d.qpos[0] - spin_angle(step * dt, rate)))
        v = d.flexvert_xpos[verts]
        stretch = max(stretch, abs(np.linalg.norm(np.diff(v, axis=0), axis=1).sum() / SPIN_LENGTH - 1))
    loop = (time.perf_counter() - t0) / SPIN_END_S
    # The engine alone: 5 s more at Omega_s with the drive held at zero (the hub coasts on its
    # armature), the steps in C.
    d.qfrc_applied[0] = 0.0
    extra = int(round(5.0 / dt))
    t0 = time.perf_counter()
    mujoco.mj_step(m, d, nstep=extra)
    engine = (time.perf_counter() - t0) / (extra * dt)
    rigid = SPIN_RHO * SPIN_LENGTH ** 3 / 3 * spin_acceleration(SPIN_RAMP_S / 2, rate)
    return dict(peer="mujoco", resolution=f"{edges} edges", dt_s=dt, rate=rate, w=np.array(w),
                hub_error_rad=hub_error, stretch=stretch, reaction_over_rigid=reaction / rigid,
                loop_per_simulated_s=loop, time_per_simulated_s=engine)


def run_flexarm_spin(binary, repeats):
    """flexarm's stiffened spin-up at 1 ... 6 modes (and 6 at dt/2) from the example's --csv
    mode: {(rate, modes, dt): (w samples, time per simulated s)}."""
    import csv
    import os
    import subprocess
    import tempfile

    if not os.path.exists(binary):
        raise SystemExit(f"{binary} is missing: cargo build --release --example spin_up_beam")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "spin_up.csv")
        out = subprocess.run([binary, "--csv", path, "--repeats", str(repeats)], check=True,
                             capture_output=True, text=True).stdout
        with open(path) as fh:
            rows = list(csv.reader(fh))
    times = {}
    for line in out.strip().splitlines()[1:]:
        rate, modes, dt, per = line.split(",")
        times[(float(rate), int(modes), float(dt))] = float(per)
    series = np.array(rows[1:], dtype=float)
    runs = {}
    for col, name in enumerate(rows[0][1:], start=1):
        _, rate, modes, dt = name.split("_")
        key = (float(rate), int(modes), float(dt))
        runs[key] = (series[:, col], times[key])
    return runs


def rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def spin_up_figures(binary, repeats):
    import mujoco  # noqa: F401  (fail early without it)

    closed = cantilever_closed_form_rad_s()
    print(f"spin-up beam: Euler-Bernoulli cantilever omega_1 = {closed[0]:.4f} rad/s, "
          f"omega_2 = {closed[1]:.4f} rad/s")
    print("| MuJoCo | omega_1 (rad/s) | error | omega_2 (rad/s) | error |")
    print("| --- | --- | --- | --- | --- |")
    cantilever = {}
    for e in EDGES:
        om = mujoco_cantilever_rad_s(e)
        cantilever[e] = om
        print(f"| {e} edges | {om[0]:.4f} | {om[0] / closed[0] - 1:+.2e} | {om[1]:.4f} | "
              f"{om[1] / closed[1] - 1:+.2e} |")
    flex = run_flexarm_spin(binary, repeats)
    dt = min(k[2] for k in flex)
    dt_ref = max(k[2] for k in flex)
    out = dict(cantilever_closed_rad_s=closed, cantilever_mujoco_rad_s=cantilever, rates={})
    for rate in SPIN_RATES:
        ref, _ = flex[(rate, 6, dt_ref)]
        peak_ref, rms_ref = float(np.abs(ref).max()), rms(ref)
        mj = [run_mujoco_spin(e, rate) for e in EDGES]
        print(f"\nOmega_s = {rate} rad/s: reference flexarm 6 modes, peak |w(l)| = {peak_ref:.4f} m, "
              f"RMS {rms_ref:.4f} m over 0-30 s (3001 samples, 10 ms)")
        print(f"  flexarm 6 modes, dt {dt_ref} vs {dt}: RMS difference / RMS = "
              f"{rms(ref - flex[(rate, 6, dt)][0]) / rms_ref:.1e}; 5 vs 6 modes: "
              f"{rms(ref - flex[(rate, 5, dt_ref)][0]) / rms_ref:.1e}")
        richardson = 2 * mj[2]["w"] - mj[1]["w"]
        print(f"  MuJoCo extrapolated (2 w_40 - w_20, errors ~ 1/N) vs the reference: RMS difference"
              f" / RMS = {rms(richardson - ref) / rms_ref:.1e}, peak {np.abs(richardson).max():.4f} m")
        for r in mj:
            print(f"  MuJoCo {r['resolution']}: hub error {r['hub_error_rad']:.1e} rad, max stretch "
                  f"{r['stretch']:.1e}, beam reaction at T/2 / (rho l^3/3) theta'' = "
                  f"{r['reaction_over_rigid']:.3f}")
        rows = list(mj)
        for modes in range(1, 7):
            w, per = flex[(rate, modes, dt_ref)]
            rows.append(dict(peer="flexarm", resolution=f"{modes} mode{'s' if modes > 1 else ''}",
                             dt_s=dt_ref, w=w, time_per_simulated_s=per))
        print("| peer | resolution | dt (s) | peak abs w(l) (m) | peak error | RMS difference / RMS "
              "| time per simulated s |")
        print("| --- | --- | --- | --- | --- | --- | --- |")
        for r in rows:
            peak = float(np.abs(r["w"]).max())
            r["peak_m"], r["peak_error"] = peak, abs(peak - peak_ref) / peak_ref
            r["rms_error"] = rms(r["w"] - ref) / rms_ref
            loop = (f" (loop {r['loop_per_simulated_s'] * 1e3:.0f} ms)" if r["peer"] == "mujoco"
                    else "")
            print(f"| {r['peer']} | {r['resolution']} | {r['dt_s']:.3g} | {peak:.4f} | "
                  f"{r['peak_error']:.1e} | {r['rms_error']:.1e} | "
                  f"{r['time_per_simulated_s'] * 1e3:.3f} ms{loop} |")
        print("| MuJoCo | its RMS error | cheapest flexarm at least as accurate | time ratio MuJoCo / "
              "flexarm |")
        print("| --- | --- | --- | --- |")
        for r in mj:
            ok = [f for f in rows[len(mj):-1] if f["rms_error"] <= r["rms_error"]
                  and f["peak_error"] <= r["peak_error"]]
            best = min(ok, key=lambda f: f["time_per_simulated_s"]) if ok else None
            if best:
                print(f"| {r['resolution']} | {r['rms_error']:.1e} | {best['resolution']} | "
                      f"{r['time_per_simulated_s'] / best['time_per_simulated_s']:.0f} |")
        out["rates"][rate] = [{k: (v.tolist() if isinstance(v, np.ndarray) else v)
                               for k, v in r.items() if k != "w"} for r in rows]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json")
    ap.add_argument("--only", choices=("all", "feliu", "spin-up"), default="all")
    ap.add_argument("--flexarm-example", default="target/release/examples/spin_up_beam",
                    help="the built spin_up_beam example (the spin-up's flexarm side)")
    args = ap.parse_args()
    import mujoco

    start = time.perf_counter()
    report = {}
    if args.only in ("all", "feliu"):
        report["feliu"] = feliu_figures(args.repeats)
    if args.only in ("all", "spin-up"):
        print()
        report["spin_up"] = spin_up_figures(args.flexarm_example, args.repeats)
    print(f"\nran {time.perf_counter() - start:.0f} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(report, fh, indent=1)


def feliu_figures(repeats):
    import mujoco

    exact = continuum_frequencies_hz(2)
    rows = [run_mujoco(e, repeats) for e in EDGES]
    rows += [run_flexarm(k, repeats) for k in range(1, 7)]
    for r in rows:
        f = r["frequencies_hz"] + [float("nan")] * (2 - len(r["frequencies_hz"]))
        r["error"] = [abs(fi - ei) / ei for fi, ei in zip(f, exact)]
    print(f"machine: {platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"mujoco {mujoco.__version__}")
    print(f"continuum (hub-beam frequency equation): f1 = {exact[0]:.6f} Hz, f2 = {exact[1]:.6f} Hz")
    for e in EDGES:
        print(f"MuJoCo static EI at {e} edges: {mujoco_static_bending_stiffness(e):.4f} N m^2 "
              f"(given {EI})")
    print("| peer | resolution | dt (s) | f1 error | f2 error | time per simulated s |")
    print("| --- | --- | --- | --- | --- | --- |")
    for r in rows:
        print(f"| {r['peer']} | {r['resolution']} | {r['dt_s']:.3g} | {r['error'][0]:.2e} | "
              f"{r['error'][1]:.2e} | {r['time_per_simulated_s'] * 1e3:.3f} ms |")
    flex = [r for r in rows if r["peer"] == "flexarm"]
    print("| MuJoCo | its errors | cheapest flexarm at least as accurate | time ratio MuJoCo / flexarm |")
    print("| --- | --- | --- | --- |")
    for r in rows[: len(EDGES)]:
        ok = [f for f in flex if all(a <= b for a, b in zip(f["error"], r["error"]))]
        best = min(ok, key=lambda f: f["time_per_simulated_s"]) if ok else None
        if best:
            print(f"| {r['resolution']} | {r['error'][0]:.1e}, {r['error'][1]:.1e} | "
                  f"{best['resolution']} | {r['time_per_simulated_s'] / best['time_per_simulated_s']:.1f} |")
    return dict(continuum_hz=exact, rows=rows)


if __name__ == "__main__":
    main()
