//! Linear analysis of any scenario's arm: static equilibria at a pose, the continuous plant
//! linearized there (A, B and named outputs C, D), the discrete closed loop with the law's own
//! linearization at its fixed point, the coupled arm's modes with the joints clamped or free,
//! poles and frequency responses.
//!
//! Every derivative is exact: the scenario's plant and law are built in forward-mode dual
//! numbers ([`dual`]) and their own code is differentiated, one direction per column; the
//! tests cross-check against central differences. The method, in `docs/linear-analysis.md`:
//! - **equilibrium** at a pose (the joint angles; the link angles of elastic joints): the other
//!   coordinates q_f and the torques u solve `bias(q, 0) = B(q) u` by Newton — for the
//!   flexible arm that is `δ* = −K⁻¹ g_δ(θ)`, `u* = g_θ(θ, δ*)`;
//! - **plant**: `ẋ = f(x, u)` with `x = (q, q̇)`, `f = (q̇, M⁻¹(B u − c − d − k − g))`, so
//!   `A = ∂f/∂x`, `B = ∂f/∂u` at `(q*, 0, u*)`;
//! - **closed loop**: the fixed point `z* = (x*, s*)` of one control period of the scenario's
//!   loop (Newton on the simulated period's exact Jacobian), the plant there discretized by an
//!   exact zero-order hold (`Φ, Γ`) and closed with the law's Jacobians
//!   `u = u* + K_x δx + K_s δs`, `s⁺ = s* + S_x δx + S_s δs`:
//!   `[[Φ + Γ K_x, Γ K_s], [S_x, S_s]]`, input a torque added to the command;
//! - **modes**: `M q̈ + D q̇ + K q = 0` about the equilibrium (`K = ∂(bias − B u*)/∂q`), the
//!   actuated coordinates removed when the joints are clamped, held torque when free.

mod analysis;
pub mod design;
pub mod dual;
pub mod model;
pub mod observer;
pub mod outputs;
pub mod placement;

pub use model::{zoh, LinearModel, ModelKind, OperatingPoint, Pole};

use crate::families::build;
use crate::setup::{err, Setup};
use crate::{Scenario, ScenarioError};
use analysis::{Pieces, Request, TakeApart};
use flex_dyn::nalgebra::{Cholesky, DMatrix, SymmetricEigen};

/// Where to linearize.
#[derive(Debug, Clone, PartialEq)]
pub enum At {
    /// The static equilibrium at the scenario's start pose (plant), or the closed loop's
    /// equilibrium nearest its start state at t = 0.
    Initial,
    /// The static equilibrium at the pose the scenario's run ends in (plant), or the closed
    /// loop's fixed point at the end time, from the run's final state (from the start state when
    /// the run diverged: the equilibrium the loop was meant to hold).
    Final,
    /// The pose coordinates (joint angles; link angles of elastic joints), one per input: the
    /// static equilibrium there. All N coordinates: that configuration as given.
    Pose(Vec<f64>),
}

impl At {
    /// From JSON text (see [`At::from_json`]).
    pub fn from_json_str(text: &str) -> Result<At, ScenarioError> {
        let value: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| err("linearize.at", format!("not JSON: {e}")))?;
        At::from_json(&value)
    }

    /// From JSON: `"initial"`, `"final"` or `{"q": [numbers]}`; errors name `linearize.at`.
    pub fn from_json(value: &serde_json::Value) -> Result<At, ScenarioError> {
        use serde_json::Value;
        match value {
            Value::String(s) if s == "initial" => Ok(At::Initial),
            Value::String(s) if s == "final" => Ok(At::Final),
            Value::Object(m) if m.len() == 1 && m.contains_key("q") => match &m["q"] {
                Value::Array(v) => v
                    .iter()
                    .enumerate()
                    .map(|(i, x)| {
                        x.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                            err(
                                format!("linearize.at.q[{i}]"),
                                format!("must be a finite number, got {x}"),
                            )
                        })
                    })
                    .collect::<Result<Vec<f64>, _>>()
                    .map(At::Pose),
                other => Err(err(
                    "linearize.at.q",
                    format!("must be a list of numbers, got {other}"),
                )),
            },
            other => Err(err(
                "linearize.at",
                format!("must be \"initial\", \"final\" or {{\"q\": [...]}}, got {other}"),
            )),
        }
    }
}

impl Joints {
    /// From `"clamped"` or `"free"`; errors name `modes.joints`.
    pub fn from_name(name: &str) -> Result<Joints, ScenarioError> {
        match name {
            "clamped" => Ok(Joints::Clamped),
            "free" => Ok(Joints::Free),
            other => Err(err(
                "modes.joints",
                format!("must be \"clamped\" or \"free\", got {other:?}"),
            )),
        }
    }
}

/// What [`modes`] holds fixed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Joints {
    /// The actuated coordinates held (joint angles; motor angles of elastic joints).
    Clamped,
    /// Nothing held; the torques stay at their equilibrium values.
    Free,
}

/// The modes of the arm at a pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    /// Natural frequency of each mode (Hz), ascending: `√(ω²)/2π` of the undamped problem
    /// `K φ = ω² M φ`; an unstable static mode (ω² < 0: the pose is not a stable equilibrium)
    /// has a negative value, `−√|ω²|/2π`. Rigid-body modes (|ω| < 1e-6 rad/s) are left out.
    pub frequency_hz: Vec<f64>,
    /// Damping ratio of each mode, from the damped eigenvalue nearest `jω` (NaN for an
    /// unstable static mode).
    pub damping_ratio: Vec<f64>,
    /// Mode shapes over all coordinates (N × modes; clamped coordinates are zero), each column
    /// scaled so its largest |entry| is 1 and positive.
    pub shapes: DMatrix<f64>,
    /// Tip (x, y) displacement of each mass-normalised mode (2 × modes, m per √(kg m²)).
    pub tip: DMatrix<f64>,
    /// Rigid-body modes left out.
    pub rigid_body_modes: usize,
    /// The coordinates' names.
    pub coordinate_names: Vec<String>,
    /// Where.
    pub operating_point: OperatingPoint,
}

/// The coordinates a pose fixes, by name: the joint angles (`theta…`) of the flexible and
/// two-segment arms, the link angles (`link…`) of elastic joints.
pub fn pose_coordinates(names: &[String]) -> Vec<usize> {
    names
        .iter()
        .enumerate()
        .filter(|(_, n)| n.starts_with("theta") || n.starts_with("link"))
        .map(|(i, _)| i)
        .collect()
}

fn take_apart(
    s: &Scenario,
    at: &At,
    outputs: Option<&[String]>,
    closed_loop: bool,
) -> Result<Pieces, ScenarioError> {
    let setup = Setup::new(s)?;
    let req = Request {
        at,
        outputs,
        closed_loop,
        periods: setup.periods,
        divergence_bound: setup.divergence_bound,
    };
    build::<dual::D, _>(s, &setup, TakeApart(req))?
}

fn operating_point(p: &Pieces) -> OperatingPoint {
    OperatingPoint {
        q: p.q.clone(),
        qd: p.qd.clone(),
        u: p.u.clone(),
        law_state: p.law_state.clone(),
        time_s: p.time_s,
        residual: p.residual,
    }
}

/// The scenario's arm linearized `at` an operating point, with `outputs` (names as in
/// [`outputs`]; `None`: every coordinate and the tip position): the continuous plant, or with
/// `closed_loop` the discrete closed loop at the control period (module docs).
///
/// # Errors
/// The scenario's own errors; `linearize.at` when no equilibrium is found there;
/// `linearize.outputs[k]` for an unknown output.
pub fn linearize(
    s: &Scenario,
    at: &At,
    outputs: Option<&[String]>,
    closed_loop: bool,
) -> Result<LinearModel, ScenarioError> {
    let p = take_apart(s, at, outputs, closed_loop)?;
    let n = p.coordinate_names.len();
    let u = p.b.ncols();
    let mut state_names: Vec<String> = p.coordinate_names.clone();
    state_names.extend(p.coordinate_names.iter().map(|c| format!("{c}_rate")));
    let input_names: Vec<String> = (1..=u).map(|i| format!("torque{i}")).collect();
    let ny = p.c.nrows();
    let op = operating_point(&p);
    let Some(law) = &p.law else {
        return Ok(LinearModel {
            kind: ModelKind::Plant,
            a: p.a,
            b: p.b,
            c: p.c,
            d: DMatrix::zeros(ny, u),
            dt: None,
            state_names,
            input_names,
            output_names: p.output_names,
            coordinate_names: p.coordinate_names,
            operating_point: op,
        });
    };
    let (phi, gamma) = zoh(&p.a, &p.b, p.period_s);
    // Law states that feed nothing back — no column in K_s, none in the other states' rows of
    // S_s (an integrator a law keeps but does not use) — are left out: each would be a pole at
    // z = 1 that neither the plant nor the command ever sees.
    let mut kept: Vec<usize> = (0..law.ss.nrows()).collect();
    loop {
        let unused = kept.iter().position(|&i| {
            law.ks.column(i).iter().all(|v| *v == 0.0)
                && kept.iter().all(|&j| j == i || law.ss[(j, i)] == 0.0)
        });
        match unused {
            Some(k) => {
                kept.remove(k);
            }
            None => break,
        }
    }
    let ns = kept.len();
    let ks = DMatrix::from_fn(u, ns, |r, c| law.ks[(r, kept[c])]);
    let sx = DMatrix::from_fn(ns, 2 * n, |r, c| law.sx[(kept[r], c)]);
    let ss = DMatrix::from_fn(ns, ns, |r, c| law.ss[(kept[r], kept[c])]);
    let dim = 2 * n + ns;
    let mut a = DMatrix::zeros(dim, dim);
    a.view_mut((0, 0), (2 * n, 2 * n))
        .copy_from(&(&phi + &gamma * &law.kx));
    a.view_mut((0, 2 * n), (2 * n, ns))
        .copy_from(&(&gamma * &ks));
    a.view_mut((2 * n, 0), (ns, 2 * n)).copy_from(&sx);
    a.view_mut((2 * n, 2 * n), (ns, ns)).copy_from(&ss);
    let mut b = DMatrix::zeros(dim, u);
    b.view_mut((0, 0), (2 * n, u)).copy_from(&gamma);
    let mut c = DMatrix::zeros(ny, dim);
    c.view_mut((0, 0), (ny, 2 * n)).copy_from(&p.c);
    state_names.extend(kept.iter().map(|&i| p.law_state_names[i].clone()));
    Ok(LinearModel {
        kind: ModelKind::ClosedLoop,
        a,
        b,
        c,
        d: DMatrix::zeros(ny, u),
        dt: Some(p.period_s),
        state_names,
        input_names,
        output_names: p.output_names,
        coordinate_names: p.coordinate_names,
        operating_point: OperatingPoint {
            law_state: kept.iter().map(|&i| p.law_state[i]).collect(),
            ..op
        },
    })
}

/// The Jacobian of one simulated control period of the scenario's closed loop at its fixed
/// point (the scenario's integrator and sub-steps, not the exact hold): what
/// [`linearize`]'s closed loop must match up to the integrator's error.
pub fn simulated_period_jacobian(s: &Scenario, at: &At) -> Result<DMatrix<f64>, ScenarioError> {
    let p = take_apart(s, at, Some(&[]), true)?;
    p.law
        .map(|l| l.simulated)
        .ok_or_else(|| err("linearize", "no closed loop"))
}

/// An error of the analysis behind [`modes`], placed under `modes.` (`modes.at`, …).
pub fn for_modes(e: ScenarioError) -> ScenarioError {
    match e.path.strip_prefix("linearize.") {
        Some(rest) => err(format!("modes.{rest}"), e.message),
        None => e,
    }
}

/// The modes of the scenario's arm at the static equilibrium `at` (a pose, the start pose or
/// the pose the run ends in), with the joints clamped or free.
///
/// # Errors
/// As [`linearize`], under `modes.` (`modes.at`); `modes.at` when the mass matrix is not
/// positive definite there.
pub fn modes(s: &Scenario, at: &At, joints: Joints) -> Result<Modes, ScenarioError> {
    let p = take_apart(s, at, Some(&[]), false).map_err(for_modes)?;
    let n = p.coordinate_names.len();
    let kept: Vec<usize> = match joints {
        Joints::Free => (0..n).collect(),
        Joints::Clamped => (0..n).filter(|i| !p.actuated.contains(i)).collect(),
    };
    let r = kept.len();
    let pick = |m: &DMatrix<f64>| DMatrix::from_fn(r, r, |i, j| m[(kept[i], kept[j])]);
    let (mass, stiffness, damping) = (pick(&p.mass), pick(&p.stiffness), pick(&p.damping));
    let chol = Cholesky::new(mass.clone()).ok_or_else(|| {
        err(
            "linearize.at",
            "the mass matrix is not positive definite there",
        )
    })?;
    let l = chol.l();
    let l_inv = l
        .clone()
        .try_inverse()
        .ok_or_else(|| err("modes.at", "the mass matrix is singular there"))?;
    let sym = &l_inv * &stiffness * l_inv.transpose();
    let sym = (&sym + sym.transpose()) * 0.5;
    let eig = SymmetricEigen::new(sym);
    let mut order: Vec<usize> = (0..r).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    // The damped eigenvalues of the second-order system, for the damping ratios.
    let m_inv = chol.inverse();
    let mut state = DMatrix::zeros(2 * r, 2 * r);
    state
        .view_mut((0, r), (r, r))
        .copy_from(&DMatrix::identity(r, r));
    state
        .view_mut((r, 0), (r, r))
        .copy_from(&(-&m_inv * &stiffness));
    state
        .view_mut((r, r), (r, r))
        .copy_from(&(-&m_inv * &damping));
    let mut damped: Vec<_> = state
        .complex_eigenvalues()
        .iter()
        .copied()
        .filter(|z| z.im > 0.0)
        .collect();
    let tau = 2.0 * std::f64::consts::PI;
    let mut freq = Vec::new();
    let mut zeta = Vec::new();
    let mut shapes = Vec::new();
    let mut tips = Vec::new();
    let mut rigid = 0;
    for &k in &order {
        let w2 = eig.eigenvalues[k];
        if w2.abs().sqrt() < 1e-6 {
            rigid += 1;
            continue;
        }
        // φ = L⁻ᵀ y: mass-normalised (φᵀ M φ = 1), over all coordinates.
        let y = eig.eigenvectors.column(k);
        let phi_r = l_inv.transpose() * y;
        let mut phi = flex_dyn::nalgebra::DVector::zeros(n);
        for (i, &c) in kept.iter().enumerate() {
            phi[c] = phi_r[i];
        }
        let tip = &p.tip_jacobian * &phi;
        let (imax, _) = phi
            .iter()
            .enumerate()
            .fold((0, 0.0f64), |(bi, bv), (i, v)| {
                if v.abs() > bv {
                    (i, v.abs())
                } else {
                    (bi, bv)
                }
            });
        let scale = phi[imax];
        shapes.push(&phi / scale);
        tips.push(tip * scale.signum());
        if w2 > 0.0 {
            let w = w2.sqrt();
            let best = damped
                .iter()
                .enumerate()
                .min_by(|(_, a), (_, b)| (a.norm() - w).abs().total_cmp(&(b.norm() - w).abs()))
                .map(|(i, z)| (i, *z));
            match best {
                Some((i, z)) => {
                    damped.remove(i);
                    zeta.push(-z.re / z.norm());
                }
                None => zeta.push(f64::NAN),
            }
            freq.push(w / tau);
        } else {
            freq.push(-(-w2).sqrt() / tau);
            zeta.push(f64::NAN);
        }
    }
    let m = freq.len();
    let mut shape_m = DMatrix::zeros(n, m);
    let mut tip_m = DMatrix::zeros(2, m);
    for k in 0..m {
        shape_m.set_column(k, &shapes[k]);
        tip_m.set_column(k, &tips[k]);
    }
    Ok(Modes {
        frequency_hz: freq,
        damping_ratio: zeta,
        shapes: shape_m,
        tip: tip_m,
        rigid_body_modes: rigid,
        coordinate_names: p.coordinate_names.clone(),
        operating_point: operating_point(&p),
    })
}
