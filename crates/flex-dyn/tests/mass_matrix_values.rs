//! An independent check of the *values* of the flexible-link arm's mass matrix (issue 15,
//! item 1).
//!
//! The model's own tests check the structure of M(q) (symmetry, definiteness, Christoffel
//! consistency, energy balance with the same M): a sign flip of a modal first moment or of a
//! constant coupling would pass all of them. Here every number the model produces is compared
//! with one computed a second way, from the kinematics and the mode-shape formula alone:
//!
//! 1. **Kinetic energy from the kinematics.** The velocity of every point of every link is
//!    written out analytically in this file (below, [`motion`]), from the documented kinematics
//!    (`docs/models.md`, "Coordinates and kinematics"), and T = ½ ∫ ρ |ṗ|² dx is integrated by
//!    this file's own Gauss–Legendre rule, plus the hubs and the payload. It is compared with
//!    ½ q̇ᵀ M(q) q̇ at random states, and M(q) itself entry by entry with the matrix of the same
//!    bilinear form (the index of a wrong entry is then named).
//! 2. **The modal integrals against closed forms.** v_j = ∫ρφ_j and w_j = ∫ρxφ_j from the
//!    antiderivatives of the mode shapes, Φ_jk = ∫ρφ_jφ_k by this file's quadrature, the tip
//!    values φ(ℓ), φ'(ℓ) from the shape formula, against what `LinkModes` stores; and the entries
//!    of M at the straight, undeformed arm from hand-derived formulas (one and two links), plus
//!    the couplings of the last link's modes, which are constant.
//! 3. **The comparisons can fail.** The same checks are run on deliberately wrong variants of
//!    the independent computation (a modal rate's sign flipped, links and modes transposed in
//!    the coordinate order, the payload or hub rotors turning with the wrong angle, a first
//!    moment's sign flipped) and must then report errors many orders above the tolerance.
//!
//! What is taken from the model: the parameters, and the mode shapes themselves — the
//! wavenumbers β_j and coefficients A_j, B_j of φ_j(x) = A_j (sin β_j x − sinh β_j x) +
//! B_j (cos β_j x − cosh β_j x) (the modal analysis, tested elsewhere against the paper's
//! frequencies). Everything the mass matrix is built from (φ(ℓ), φ'(ℓ), v, w, Φ, the Gram
//! matrices, the Jacobians) is recomputed here.
//!
//! Run with `cargo test -p flex-dyn --release --test mass_matrix_values -- --nocapture` to see
//! the largest errors measured.

// The no-panic lints of the workspace bind the no_std core; a test reports by panicking.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use flex_dyn::models::flexible_link::{
    FlexibleArmParams, FlexibleLinkArm, LinkParams, ModalDamping,
};
use flex_dyn::nalgebra::{SMatrix, SVector};
use flex_dyn::random::SplitMix64;
use flex_dyn::Plant;
use std::f64::consts::PI;

/// Relative tolerance of every comparison (f64).
const TOL: f64 = 1e-12;
/// Random states per arm.
const STATES: usize = 200;
/// The composite rule used for the link integrals: panels × Gauss–Legendre points per panel.
/// The integrands are entire functions with βℓ ≲ 11 (products up to 2βℓ ≈ 22 rad of
/// oscillation); 4 × 24 = 96 points integrate them to round-off (checked against 6 × 32 in
/// `the_quadrature_is_exact_for_polynomials_and_converged_on_the_mode_shapes`).
const PANELS: usize = 4;
const POINTS: usize = 24;

// ---------------------------------------------------------------------------------------------
// Quadrature: this file's own Gauss–Legendre rule (nodes by Newton's method on P_n), so that
// no integral here shares code with `modal.rs`'s 8 × 10-point tabulated rule.
// ---------------------------------------------------------------------------------------------

/// P_n(x) and P_n'(x) by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
        p0 = p1;
        p1 = p2;
    }
    (p1, n as f64 * (x * p1 - p0) / (x * x - 1.0))
}

/// The n-point Gauss–Legendre rule on [−1, 1]: (node, weight) pairs.
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            // Tricomi's initial guess, then Newton (quadratic convergence: a handful of steps).
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            for _ in 0..50 {
                let (p, dp) = legendre(n, x);
                let dx = p / dp;
                x -= dx;
                if dx.abs() <= 1e-16 {
                    break;
                }
            }
            let dp = legendre(n, x).1;
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// A composite rule on [0, 1] (weights summing to 1): scaled by ℓ for a link.
fn unit_rule(panels: usize, points: usize) -> Vec<(f64, f64)> {
    let gl = gauss_legendre(points);
    let h = 1.0 / panels as f64;
    let mut out = Vec::with_capacity(panels * points);
    for p in 0..panels {
        let mid = (p as f64 + 0.5) * h;
        for &(x, w) in &gl {
            out.push((mid + 0.5 * h * x, 0.5 * h * w));
        }
    }
    out
}

/// ∫₀ℓ f(x) dx by the rule.
fn integrate(rule: &[(f64, f64)], len: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
    rule.iter().map(|&(xi, wi)| wi * f(len * xi)).sum::<f64>() * len
}

// ---------------------------------------------------------------------------------------------
// The test's own copy of the arm: parameters, and the mode shapes as functions of x.
// ---------------------------------------------------------------------------------------------

/// One link as the kinematics sees it.
#[derive(Debug, Clone, Copy)]
struct Link<const M: usize> {
    len: f64,
    rho: f64,
    /// The rigid-body moments the model takes *as given* (docs/models.md: "The rigid-body
    /// entries m, d, J_o are taken as given"): m, m d, J_o. They may differ from ∫ρ, ∫ρx, ∫ρx²
    /// of the uniform density (De Luca–Siciliano's J_o = 0.0083 < ρℓ³/3 = 0.0417).
    mass: f64,
    first_moment: f64,
    inertia: f64,
    hub_mass: f64,
    hub_inertia: f64,
    beta: [f64; M],
    a: [f64; M],
    b: [f64; M],
}

impl<const M: usize> Link<M> {
    /// φ_j(x) and φ'_j(x), written out from the clamped-beam solution (not `shapes_at`).
    fn shapes(&self, x: f64) -> ([f64; M], [f64; M]) {
        let mut phi = [0.0; M];
        let mut slope = [0.0; M];
        for j in 0..M {
            let (beta, a, b) = (self.beta[j], self.a[j], self.b[j]);
            let bx = beta * x;
            let (s, c, sh, ch) = (bx.sin(), bx.cos(), bx.sinh(), bx.cosh());
            phi[j] = a * (s - sh) + b * (c - ch);
            // d/dx (sin − sinh) = β (cos − cosh), d/dx (cos − cosh) = −β (sin + sinh).
            slope[j] = beta * (a * (c - ch) - b * (s + sh));
        }
        (phi, slope)
    }
}

#[derive(Debug, Clone, Copy)]
struct Arm<const L: usize, const M: usize> {
    links: [Link<M>; L],
    payload_mass: f64,
    payload_inertia: f64,
}

/// Reads the parameters and the mode-shape coefficients (β, A, B) of the model; nothing else.
fn independent_copy<const L: usize, const M: usize, const N: usize>(
    model: &FlexibleLinkArm<f64, L, M, N>,
) -> Arm<L, M> {
    let p = model.params();
    let links = core::array::from_fn(|i| {
        let l = &p.links[i];
        let md = &model.modes()[i];
        Link {
            len: l.length_m,
            rho: l.density_kg_m,
            mass: l.mass_kg,
            first_moment: l.mass_kg * l.com_m,
            inertia: l.inertia_kg_m2,
            hub_mass: l.hub_mass_kg,
            hub_inertia: l.hub_inertia_kg_m2,
            beta: md.beta,
            a: md.coeff_sin,
            b: md.coeff_cos,
        }
    });
    Arm {
        links,
        payload_mass: p.payload_mass_kg,
        payload_inertia: p.payload_inertia_kg_m2,
    }
}

// ---------------------------------------------------------------------------------------------
// Kinematics and kinetic energy, written out from the documented model.
// ---------------------------------------------------------------------------------------------

/// Deliberate mistakes in the independent computation, to show the comparisons catch them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Tamper {
    /// The correct kinematics.
    None,
    /// ẇ → −ẇ in the point velocities: flips every modal first moment (v, w and the tip
    /// coupling φ(ℓ)) while keeping Φ and the rotors.
    FlipModalRate,
    /// δ_ij read at L + j L + i instead of L + i M + j: links and modes transposed.
    TransposeLinksAndModes,
    /// The payload's inertia turning with the last link's angle α_L, not with its tip tangent
    /// α_L + φ'_L(ℓ)ᵀ δ_L.
    PayloadTurnsWithLink,
    /// The hub rotors turning with the rigid angles Σ_{k≤i} θ_k, without the tip slopes of the
    /// links before.
    HubRotorsWithRigidAngle,
}

/// Everything the kinetic energy is a quadratic form of, at one (q, q̇): all of it linear in q̇.
struct Motion<const L: usize> {
    /// ṗ(x) at each quadrature node of each link.
    nodes: [Vec<[f64; 2]>; L],
    /// ȯ_i: velocity of link i's origin (the deflected tip of link i − 1; zero for link 1).
    origin: [[f64; 2]; L],
    /// n_i, link i's normal (depends on q only; the rigid-moment correction needs it).
    normal: [[f64; 2]; L],
    /// α̇_i, the rate of link i's angle (joint angles plus the tip slopes of the links before).
    rate: [f64; L],
    /// Σ_{k≤i} θ̇_k (for the `HubRotorsWithRigidAngle` variant only).
    rigid_rate: [f64; L],
    /// Velocity of the last link's deflected tip (the payload).
    tip: [f64; 2],
    /// Rate of the payload's angle.
    tip_rate: f64,
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// The point velocities of the arm at (q, q̇).
///
/// Link i (0-based here): angle α_i = Σ_{k≤i} θ_k + Σ_{k<i} Σ_j φ'_kj(ℓ_k) δ_kj (the clamped
/// condition: joint i turns the tangent at the root of link i from the tip tangent of link
/// i − 1), frame e_i = (cos α_i, sin α_i), n_i = (−sin α_i, cos α_i), point
/// p(x) = o_i + x e_i + w_i(x) n_i with w_i = Σ_j φ_ij(x) δ_ij. Since ė = α̇ n and ṅ = −α̇ e,
///
/// ```text
/// ṗ(x) = ȯ_i + (x α̇_i + ẇ_i(x)) n_i − w_i(x) α̇_i e_i,     ȯ_{i+1} = ṗ_i(ℓ_i),  ȯ_1 = 0.
/// ```
///
/// Coordinates: q = (θ_1 … θ_L, δ_11 … δ_1M, …, δ_L1 … δ_LM), δ_ij at L + i M + j — the order
/// the module documents (checked against `FlexibleLinkArm::delta_index` in the tests).
fn motion<const L: usize, const M: usize, const N: usize>(
    arm: &Arm<L, M>,
    rule: &[(f64, f64)],
    q: &[f64; N],
    qd: &[f64; N],
    tamper: Tamper,
) -> Motion<L> {
    let index = |i: usize, j: usize| {
        if tamper == Tamper::TransposeLinksAndModes {
            L + j * L + i
        } else {
            L + i * M + j
        }
    };
    let rate_sign = if tamper == Tamper::FlipModalRate {
        -1.0
    } else {
        1.0
    };
    let mut out = Motion {
        nodes: core::array::from_fn(|_| Vec::new()),
        origin: [[0.0; 2]; L],
        normal: [[0.0; 2]; L],
        rate: [0.0; L],
        rigid_rate: [0.0; L],
        tip: [0.0; 2],
        tip_rate: 0.0,
    };
    let (mut alpha, mut alpha_dot, mut rigid_rate) = (0.0, 0.0, 0.0);
    let mut origin_velocity = [0.0; 2];
    for i in 0..L {
        let link = &arm.links[i];
        alpha += q[i];
        alpha_dot += qd[i];
        rigid_rate += qd[i];
        let (s, c) = alpha.sin_cos();
        let (e, n) = ([c, s], [-s, c]);
        let od = origin_velocity;
        let velocity = |x: f64| {
            let (phi, _) = link.shapes(x);
            let (mut w, mut wd) = (0.0, 0.0);
            for j in 0..M {
                w += phi[j] * q[index(i, j)];
                wd += phi[j] * qd[index(i, j)];
            }
            let wd = rate_sign * wd;
            [
                od[0] + (x * alpha_dot + wd) * n[0] - w * alpha_dot * e[0],
                od[1] + (x * alpha_dot + wd) * n[1] - w * alpha_dot * e[1],
            ]
        };
        out.nodes[i] = rule
            .iter()
            .map(|&(xi, _)| velocity(link.len * xi))
            .collect();
        out.origin[i] = od;
        out.normal[i] = n;
        out.rate[i] = alpha_dot;
        out.rigid_rate[i] = rigid_rate;
        // The tip: origin of the next link (or the payload), whose frame is turned further by
        // this link's tip slope φ'_i(ℓ)ᵀ δ_i.
        origin_velocity = velocity(link.len);
        let (_, slope) = link.shapes(link.len);
        for j in 0..M {
            alpha += slope[j] * q[index(i, j)];
            alpha_dot += slope[j] * qd[index(i, j)];
        }
    }
    out.tip = origin_velocity;
    out.tip_rate = if tamper == Tamper::PayloadTurnsWithLink {
        out.rate[L - 1]
    } else {
        alpha_dot // α_L + φ'_L(ℓ)ᵀ δ_L: the tip tangent
    };
    out
}

/// The kinetic energy's bilinear form B(q̇₁, q̇₂) at one q (T(q̇) = ½ B(q̇, q̇), and
/// M_ab = B(e_a, e_b)), from the two motions.
///
/// Per link i:
/// * the distributed mass, ∫₀ℓ ρ ṗ₁·ṗ₂ dx by quadrature;
/// * the rigid-moment correction: the model takes m, m d, J_o as given rather than as ∫ρ,
///   ∫ρx, ∫ρx² of the uniform density. The rigid part of ṗ is ȯ + x α̇ n, so replacing the
///   uniform moments by the given ones adds (m − ρℓ) ȯ₁·ȯ₂ + (m d − ρℓ²/2)(α̇₁ ȯ₂·n + α̇₂ ȯ₁·n)
///   + (J_o − ρℓ³/3) α̇₁α̇₂ (zero, to round-off, for an arm whose data are consistent);
/// * hub i: its mass sits at the joint, o_i (on the fixed base for i = 1, where ȯ = 0), its
///   rotor turns with the link angle α_i (docs/models.md: "the hub rotors (J_h,i turning with
///   α_i)").
///
/// Then the payload: a point mass at the last link's deflected tip, its inertia turning with
/// the tip tangent.
fn energy_form<const L: usize, const M: usize>(
    arm: &Arm<L, M>,
    rule: &[(f64, f64)],
    m1: &Motion<L>,
    m2: &Motion<L>,
    tamper: Tamper,
) -> f64 {
    let mut t = 0.0;
    for i in 0..L {
        let k = &arm.links[i];
        let distributed: f64 = rule
            .iter()
            .zip(m1.nodes[i].iter().zip(&m2.nodes[i]))
            .map(|(&(_, w), (a, b))| w * dot(*a, *b))
            .sum();
        t += k.rho * k.len * distributed;

        let (l, n) = (k.len, m1.normal[i]);
        let d_mass = k.mass - k.rho * l;
        let d_first = k.first_moment - k.rho * l * l / 2.0;
        let d_inertia = k.inertia - k.rho * l * l * l / 3.0;
        t += d_mass * dot(m1.origin[i], m2.origin[i])
            + d_first * (m1.rate[i] * dot(m2.origin[i], n) + m2.rate[i] * dot(m1.origin[i], n))
            + d_inertia * m1.rate[i] * m2.rate[i];

        let (r1, r2) = if tamper == Tamper::HubRotorsWithRigidAngle {
            (m1.rigid_rate[i], m2.rigid_rate[i])
        } else {
            (m1.rate[i], m2.rate[i])
        };
        t += k.hub_mass * dot(m1.origin[i], m2.origin[i]) + k.hub_inertia * r1 * r2;
    }
    t + arm.payload_mass * dot(m1.tip, m2.tip) + arm.payload_inertia * m1.tip_rate * m2.tip_rate
}

/// T(q, q̇) = ½ B(q̇, q̇).
fn kinetic_energy<const L: usize, const M: usize, const N: usize>(
    arm: &Arm<L, M>,
    rule: &[(f64, f64)],
    q: &[f64; N],
    qd: &[f64; N],
    tamper: Tamper,
) -> f64 {
    let m = motion(arm, rule, q, qd, tamper);
    0.5 * energy_form(arm, rule, &m, &m, tamper)
}

/// The matrix of the form, M_ab = B(e_a, e_b) (from the Jacobian columns: no cancellation).
fn kinematic_mass_matrix<const L: usize, const M: usize, const N: usize>(
    arm: &Arm<L, M>,
    rule: &[(f64, f64)],
    q: &[f64; N],
    tamper: Tamper,
) -> SMatrix<f64, N, N> {
    let columns: Vec<Motion<L>> = (0..N)
        .map(|a| {
            let mut unit = [0.0; N];
            unit[a] = 1.0;
            motion(arm, rule, q, &unit, tamper)
        })
        .collect();
    SMatrix::from_fn(|a, b| energy_form(arm, rule, &columns[a], &columns[b], tamper))
}

/// A random state: joints over a full turn, each mode up to 5 % of its link's length of tip
/// deflection (decreasing with the mode number), rates to match.
fn random_state<const L: usize, const M: usize, const N: usize>(
    arm: &Arm<L, M>,
    rng: &mut SplitMix64,
) -> ([f64; N], [f64; N]) {
    let mut q = [0.0; N];
    let mut qd = [0.0; N];
    for i in 0..L {
        q[i] = rng.uniform(-PI, PI);
        qd[i] = rng.uniform(-2.0, 2.0);
    }
    for i in 0..L {
        let link = &arm.links[i];
        let (phi_tip, _) = link.shapes(link.len);
        for j in 0..M {
            let amplitude = 0.05 * link.len / phi_tip[j].abs() / (j + 1) as f64;
            q[L + i * M + j] = amplitude * rng.symmetric();
            qd[L + i * M + j] = 10.0 * amplitude * rng.symmetric();
        }
    }
    (q, qd)
}

/// Largest errors of one energy comparison over random states.
#[derive(Debug, Clone, Copy)]
struct Errors {
    /// max |½ q̇ᵀ M q̇ − T_kin| / T_kin.
    energy: f64,
    /// max |M_ab − M_kin,ab| / √(M_kin,aa M_kin,bb), and where.
    entry: f64,
    worst_entry: (usize, usize),
    worst_values: (f64, f64),
}

fn compare_with_kinematics<const L: usize, const M: usize, const N: usize>(
    model: &FlexibleLinkArm<f64, L, M, N>,
    seed: u64,
    tamper: Tamper,
) -> Errors {
    let arm = independent_copy(model);
    let rule = unit_rule(PANELS, POINTS);
    let mut rng = SplitMix64::new(seed);
    let mut errors = Errors {
        energy: 0.0,
        entry: 0.0,
        worst_entry: (0, 0),
        worst_values: (0.0, 0.0),
    };
    for _ in 0..STATES {
        let (q, qd) = random_state::<L, M, N>(&arm, &mut rng);
        let (qv, qdv) = (SVector::<f64, N>::from(q), SVector::<f64, N>::from(qd));
        let mass = model.mass_matrix(&qv);
        let t_model = 0.5 * qdv.dot(&(mass * qdv));
        let t_kin = kinetic_energy(&arm, &rule, &q, &qd, tamper);
        errors.energy = errors.energy.max((t_model - t_kin).abs() / t_kin.abs());

        // Entry by entry, each on the scale √(M_aa M_bb) that bounds |M_ab| for a positive
        // mass distribution (so a near-zero coupling is judged against its neighbours).
        let kin = kinematic_mass_matrix(&arm, &rule, &q, tamper);
        for a in 0..N {
            for b in 0..N {
                let scale = (kin[(a, a)] * kin[(b, b)]).abs().sqrt();
                let err = (mass[(a, b)] - kin[(a, b)]).abs() / scale;
                if err > errors.entry {
                    errors.entry = err;
                    errors.worst_entry = (a, b);
                    errors.worst_values = (mass[(a, b)], kin[(a, b)]);
                }
            }
        }
    }
    errors
}

fn assert_agrees_with_kinematics<const L: usize, const M: usize, const N: usize>(
    name: &str,
    model: &FlexibleLinkArm<f64, L, M, N>,
    seed: u64,
) {
    // The coordinate order the kinematics above assumes is the model's.
    for i in 0..L {
        for j in 0..M {
            assert_eq!(
                FlexibleLinkArm::<f64, L, M, N>::delta_index(i, j),
                L + i * M + j
            );
        }
    }
    let e = compare_with_kinematics(model, seed, Tamper::None);
    println!(
        "{name}: max energy error {:.2e}, max entry error {:.2e} at M{:?} ({:e} vs {:e})",
        e.energy, e.entry, e.worst_entry, e.worst_values.0, e.worst_values.1
    );
    assert!(
        e.energy <= TOL,
        "{name}: ½ q̇ᵀ M q̇ differs from the kinematic energy by {:e} relative",
        e.energy
    );
    assert!(
        e.entry <= TOL,
        "{name}: M{:?} = {:e}, the kinematics give {:e} ({:e} of √(M_aa M_bb))",
        e.worst_entry,
        e.worst_values.0,
        e.worst_values.1,
        e.entry
    );
}

// ---------------------------------------------------------------------------------------------
// The arms.
// ---------------------------------------------------------------------------------------------

fn de_luca_siciliano() -> FlexibleLinkArm<f64, 2, 2, 6> {
    FlexibleLinkArm::new(FlexibleArmParams::de_luca_siciliano()).expect("paper data are valid")
}

fn feliu<const M: usize, const N: usize>() -> FlexibleLinkArm<f64, 1, M, N> {
    FlexibleLinkArm::new(FlexibleArmParams::feliu_light_arm()).expect("Feliu data are valid")
}

/// Two links of three modes (N = 8) where every datum differs — lengths, densities, rigidities,
/// hubs, payload mass and inertia — so a transposition of links and modes, or of one link's
/// data for the other's, changes M. The rigid moments are those of the uniform density
/// (m = ρℓ, d = ℓ/2, J_o = ρℓ³/3): the kinematic energy is then the plain ∫ρ|ṗ|² with no
/// correction.
fn two_by_three() -> FlexibleLinkArm<f64, 2, 3, 8> {
    let link = |len: f64, rho: f64, ei: f64, hub_mass: f64, hub_inertia: f64| LinkParams {
        length_m: len,
        density_kg_m: rho,
        mass_kg: rho * len,
        com_m: len / 2.0,
        inertia_kg_m2: rho * len * len * len / 3.0,
        flexural_rigidity_nm2: ei,
        hub_mass_kg: hub_mass,
        hub_inertia_kg_m2: hub_inertia,
    };
    FlexibleLinkArm::new(FlexibleArmParams {
        links: [
            link(0.7, 1.3, 12.0, 0.8, 0.07),
            link(0.45, 0.6, 4.0, 0.35, 0.02),
        ],
        payload_mass_kg: 0.15,
        payload_inertia_kg_m2: 0.0012,
        gravity_m_s2: 9.81,
        damping: ModalDamping::None,
    })
    .expect("valid data")
}

// ---------------------------------------------------------------------------------------------
// 1. Kinetic energy from the kinematics against ½ q̇ᵀ M q̇ and M entry by entry.
// ---------------------------------------------------------------------------------------------

#[test]
fn the_quadrature_is_exact_for_polynomials_and_converged_on_the_mode_shapes() {
    // 24 points integrate x^k exactly for k ≤ 47: ∫₀¹ x^k = 1/(k+1).
    let one_panel = unit_rule(1, POINTS);
    for k in [0, 1, 2, 10, 30, 47] {
        let got = integrate(&one_panel, 1.0, |x| x.powi(k));
        let want = 1.0 / (k + 1) as f64;
        assert!((got - want).abs() <= 1e-15, "∫x^{k}: {got} vs {want}");
    }
    // On the stiffest mode products of the arms below, 4 × 24 points agree with 6 × 32.
    let coarse = unit_rule(PANELS, POINTS);
    let fine = unit_rule(6, 32);
    let arm = independent_copy(&two_by_three());
    let arm_f = independent_copy(&feliu::<3, 4>());
    for link in [arm.links[0], arm.links[1]] {
        for j in 0..3 {
            let f = |x: f64| link.rho * link.shapes(x).0[j] * link.shapes(x).0[j] * (1.0 + x);
            let (a, b) = (
                integrate(&coarse, link.len, f),
                integrate(&fine, link.len, f),
            );
            assert!((a - b).abs() <= 1e-14 * b.abs(), "{a} vs {b}");
        }
    }
    let link = arm_f.links[0];
    let f = |x: f64| link.rho * link.shapes(x).0[2].powi(2);
    let (a, b) = (
        integrate(&coarse, link.len, f),
        integrate(&fine, link.len, f),
    );
    assert!((a - b).abs() <= 1e-14 * b.abs(), "{a} vs {b}");
}

#[test]
fn de_luca_siciliano_mass_matrix_is_the_kinematic_energy() {
    assert_agrees_with_kinematics("De Luca–Siciliano 2×2", &de_luca_siciliano(), 15_001);
}

#[test]
fn feliu_two_mode_mass_matrix_is_the_kinematic_energy() {
    assert_agrees_with_kinematics("Feliu 1×2", &feliu::<2, 3>(), 15_002);
}

#[test]
fn feliu_three_mode_mass_matrix_is_the_kinematic_energy() {
    assert_agrees_with_kinematics("Feliu 1×3", &feliu::<3, 4>(), 15_003);
}

#[test]
fn two_link_three_mode_mass_matrix_is_the_kinematic_energy() {
    assert_agrees_with_kinematics("2×3 with payload", &two_by_three(), 15_004);
}

// ---------------------------------------------------------------------------------------------
// 2. Modal integrals against closed forms, and M at the straight arm from hand-derived entries.
// ---------------------------------------------------------------------------------------------

/// The integrals M is built from, for one link, computed here.
#[derive(Debug, Clone, Copy)]
struct Integrals<const M: usize> {
    /// φ_j(ℓ), φ'_j(ℓ).
    tip: [f64; M],
    tip_slope: [f64; M],
    /// v_j = ∫ρφ_j, w_j = ∫ρxφ_j: closed forms.
    v: [f64; M],
    w: [f64; M],
    /// Φ_jk = ∫ρφ_jφ_k: quadrature.
    gram: [[f64; M]; M],
}

/// The integrals of one link. With z = βℓ, S, C, Sh, Ch = sin z, cos z, sinh z, cosh z:
///
/// ```text
/// ∫₀ℓ (sin βx − sinh βx) dx   = (2 − C − Ch)/β
/// ∫₀ℓ (cos βx − cosh βx) dx   = (S − Sh)/β
/// ∫₀ℓ x (sin βx − sinh βx) dx = (S + Sh)/β² − ℓ (C + Ch)/β
/// ∫₀ℓ x (cos βx − cosh βx) dx = (C + Ch − 2)/β² + ℓ (S − Sh)/β
/// ```
///
/// (from ∫x sin = sin/β² − x cos/β, ∫x sinh = x cosh/β − sinh/β², ∫x cos = cos/β² + x sin/β,
/// ∫x cosh = x sinh/β − cosh/β²). `flip_w` flips the sign of one w_j (to show the checks see
/// it).
fn link_integrals<const M: usize>(
    link: &Link<M>,
    rule: &[(f64, f64)],
    flip_w: Option<usize>,
) -> Integrals<M> {
    let (tip, tip_slope) = link.shapes(link.len);
    let mut v = [0.0; M];
    let mut w = [0.0; M];
    let l = link.len;
    for j in 0..M {
        let (beta, a, b) = (link.beta[j], link.a[j], link.b[j]);
        let z = beta * l;
        let (s, c, sh, ch) = (z.sin(), z.cos(), z.sinh(), z.cosh());
        v[j] = link.rho * (a * (2.0 - c - ch) + b * (s - sh)) / beta;
        w[j] = link.rho
            * (a * ((s + sh) / (beta * beta) - l * (c + ch) / beta)
                + b * ((c + ch - 2.0) / (beta * beta) + l * (s - sh) / beta));
        if flip_w == Some(j) {
            w[j] = -w[j];
        }
    }
    let mut gram = [[0.0; M]; M];
    for j in 0..M {
        for k in 0..M {
            gram[j][k] = integrate(rule, l, |x| {
                let (phi, _) = link.shapes(x);
                link.rho * phi[j] * phi[k]
            });
        }
    }
    Integrals {
        tip,
        tip_slope,
        v,
        w,
        gram,
    }
}

/// Largest scaled difference between the stored modal quantities and the independent ones:
/// φ(ℓ), φ'(ℓ) relative; v_j, w_j, Φ_jk on the scales √(ρℓ Φ_jj), √(ρℓ³/3 Φ_jj), √(Φ_jj Φ_kk)
/// that bound them (Cauchy–Schwarz), so that a small first moment is not judged relative
/// to itself.
fn modal_integral_error<const L: usize, const M: usize, const N: usize>(
    model: &FlexibleLinkArm<f64, L, M, N>,
    flip_w: Option<(usize, usize)>,
) -> (f64, String) {
    let arm = independent_copy(model);
    let rule = unit_rule(PANELS, POINTS);
    let mut worst = (0.0, String::new());
    let mut note = |err: f64, what: String| {
        if err > worst.0 {
            worst = (err, what);
        }
    };
    for i in 0..L {
        let link = &arm.links[i];
        let flip = flip_w.and_then(|(li, j)| (li == i).then_some(j));
        let mine = link_integrals(link, &rule, flip);
        let stored = &model.modes()[i];
        let (mass, len) = (link.rho * link.len, link.len);
        for j in 0..M {
            let gjj = mine.gram[j][j];
            let rel = |a: f64, b: f64, scale: f64| (a - b).abs() / scale;
            note(
                rel(stored.phi_tip[j], mine.tip[j], mine.tip[j].abs()),
                format!("φ_{i}{j}(ℓ): {} vs {}", stored.phi_tip[j], mine.tip[j]),
            );
            note(
                rel(
                    stored.dphi_tip[j],
                    mine.tip_slope[j],
                    mine.tip_slope[j].abs(),
                ),
                format!(
                    "φ'_{i}{j}(ℓ): {} vs {}",
                    stored.dphi_tip[j], mine.tip_slope[j]
                ),
            );
            note(
                rel(stored.v[j], mine.v[j], (mass * gjj).sqrt()),
                format!("v_{i}{j}: {} vs {}", stored.v[j], mine.v[j]),
            );
            note(
                rel(
                    stored.w[j],
                    mine.w[j],
                    (mass * len * len / 3.0 * gjj).sqrt(),
                ),
                format!("w_{i}{j}: {} vs {}", stored.w[j], mine.w[j]),
            );
            // The closed forms against this file's quadrature too: the two ways agree.
            if flip.is_none() {
                let v_quad = integrate(&rule, len, |x| link.rho * link.shapes(x).0[j]);
                let w_quad = integrate(&rule, len, |x| link.rho * x * link.shapes(x).0[j]);
                note(
                    rel(v_quad, mine.v[j], (mass * gjj).sqrt()),
                    format!("v_{i}{j} quadrature {v_quad} vs closed form {}", mine.v[j]),
                );
                note(
                    rel(w_quad, mine.w[j], (mass * len * len / 3.0 * gjj).sqrt()),
                    format!("w_{i}{j} quadrature {w_quad} vs closed form {}", mine.w[j]),
                );
            }
            for k in 0..M {
                note(
                    rel(
                        stored.gram[(j, k)],
                        mine.gram[j][k],
                        (gjj * mine.gram[k][k]).sqrt(),
                    ),
                    format!(
                        "Φ_{i}[{j}{k}]: {} vs {}",
                        stored.gram[(j, k)],
                        mine.gram[j][k]
                    ),
                );
            }
        }
    }
    worst
}

/// M at q = 0 (every link straight along x, undeformed), entry by entry from hand-derived
/// formulas. At q = 0 every e_i = (1, 0), n_i = (0, 1) and w = 0, so every point velocity is
/// vertical and M_ab = Σ ∫ J_a J_b dm with the scalar lever arms J:
///
/// One link (θ, δ_j): J_θ(x) = x, J_δj(x) = φ_j(x); payload at x = ℓ, rotors: J_h turns with
/// θ, J_p with θ + φ'(ℓ)ᵀδ.
///
/// ```text
/// M_θθ = J_o + J_h + m_p ℓ² + J_p      M_θδj = w_j + m_p ℓ φ_j + J_p φ'_j
/// M_δjδk = Φ_jk + m_p φ_j φ_k + J_p φ'_j φ'_k                  (φ, φ' at ℓ)
/// ```
///
/// Two links: on link 1, J_θ1 = x, J_δ1j = φ_1j(x); the hub 2 mass at ℓ_1, its rotor turning
/// with α_2 = θ_1 + θ_2 + φ'_1ᵀδ_1; on link 2 (x from joint 2), J_θ1 = ℓ_1 + x, J_θ2 = x,
/// J_δ1j = φ_1j + φ'_1j x (link 2 carried by link 1's tip deflection and slope),
/// J_δ2k = φ_2k(x); the payload at x = ℓ_2, turning with α_2 + φ'_2ᵀδ_2. With link 2's given
/// moments m_2, s_2 = m_2 d_2, J_2 = J_o2 and Σ_r = J_h2 + J_p (the rotors beyond joint 2):
///
/// ```text
/// M_θ1θ1 = J_o1 + J_h1 + m_h2 ℓ1² + m_2 ℓ1² + 2 ℓ1 s_2 + J_2 + m_p (ℓ1+ℓ2)² + Σ_r
/// M_θ1θ2 = ℓ1 s_2 + J_2 + m_p (ℓ1+ℓ2) ℓ2 + Σ_r
/// M_θ2θ2 = J_2 + m_p ℓ2² + Σ_r
/// M_θ1δ1j = w_1j + φ_1j (m_h2 ℓ1 + m_2 ℓ1 + s_2 + m_p (ℓ1+ℓ2)) + φ'_1j (ℓ1 s_2 + J_2 + m_p (ℓ1+ℓ2) ℓ2 + Σ_r)
/// M_θ2δ1j = φ_1j (s_2 + m_p ℓ2) + φ'_1j (J_2 + m_p ℓ2² + Σ_r)
/// M_δ1jδ1k = Φ_1jk + φ_1jφ_1k (m_h2 + m_2 + m_p) + (φ_1jφ'_1k + φ'_1jφ_1k)(s_2 + m_p ℓ2)
///            + φ'_1jφ'_1k (J_2 + m_p ℓ2² + Σ_r)
/// M_θ1δ2k = ℓ1 v_2k + w_2k + m_p (ℓ1+ℓ2) φ_2k + J_p φ'_2k
/// M_θ2δ2k = w_2k + m_p ℓ2 φ_2k + J_p φ'_2k
/// M_δ1jδ2k = φ_1j (v_2k + m_p φ_2k) + φ'_1j (w_2k + m_p ℓ2 φ_2k + J_p φ'_2k)
/// M_δ2jδ2k = Φ_2jk + m_p φ_2jφ_2k + J_p φ'_2jφ'_2k
/// ```
///
/// (φ_1, φ'_1 at ℓ1 and φ_2, φ'_2 at ℓ2 unless written with x). Hub 1's mass is on the base.
fn straight_arm_mass<const L: usize, const M: usize, const N: usize>(
    arm: &Arm<L, M>,
    integrals: &[Integrals<M>],
) -> SMatrix<f64, N, N> {
    let links: &[Link<M>] = &arm.links;
    let (mp, jp) = (arm.payload_mass, arm.payload_inertia);
    let mut m = SMatrix::<f64, N, N>::zeros();
    let mut set = |a: usize, b: usize, value: f64| {
        m[(a, b)] = value;
        m[(b, a)] = value;
    };
    match L {
        1 => {
            let (k, g) = (&links[0], &integrals[0]);
            let l = k.len;
            set(0, 0, k.inertia + k.hub_inertia + mp * l * l + jp);
            for j in 0..M {
                set(0, 1 + j, g.w[j] + mp * l * g.tip[j] + jp * g.tip_slope[j]);
                for c in 0..M {
                    let value = g.gram[j][c]
                        + mp * g.tip[j] * g.tip[c]
                        + jp * g.tip_slope[j] * g.tip_slope[c];
                    set(1 + j, 1 + c, value);
                }
            }
        }
        2 => {
            let (k1, k2) = (&links[0], &links[1]);
            let (g1, g2) = (&integrals[0], &integrals[1]);
            let (l1, l2) = (k1.len, k2.len);
            let (m2, s2, j2) = (k2.mass, k2.first_moment, k2.inertia);
            let mh2 = k2.hub_mass;
            let rotors = k2.hub_inertia + jp;
            let reach = l1 + l2;
            let d1 = |j: usize| 2 + j;
            let d2 = |j: usize| 2 + M + j;
            set(
                0,
                0,
                k1.inertia
                    + k1.hub_inertia
                    + mh2 * l1 * l1
                    + m2 * l1 * l1
                    + 2.0 * l1 * s2
                    + j2
                    + mp * reach * reach
                    + rotors,
            );
            set(0, 1, l1 * s2 + j2 + mp * reach * l2 + rotors);
            set(1, 1, j2 + mp * l2 * l2 + rotors);
            for j in 0..M {
                let (p, dp) = (g1.tip[j], g1.tip_slope[j]);
                set(
                    0,
                    d1(j),
                    g1.w[j]
                        + p * (mh2 * l1 + m2 * l1 + s2 + mp * reach)
                        + dp * (l1 * s2 + j2 + mp * reach * l2 + rotors),
                );
                set(
                    1,
                    d1(j),
                    p * (s2 + mp * l2) + dp * (j2 + mp * l2 * l2 + rotors),
                );
                for c in 0..M {
                    let (pc, dpc) = (g1.tip[c], g1.tip_slope[c]);
                    set(
                        d1(j),
                        d1(c),
                        g1.gram[j][c]
                            + p * pc * (mh2 + m2 + mp)
                            + (p * dpc + dp * pc) * (s2 + mp * l2)
                            + dp * dpc * (j2 + mp * l2 * l2 + rotors),
                    );
                }
            }
            for k in 0..M {
                let (p2, dp2) = (g2.tip[k], g2.tip_slope[k]);
                set(
                    0,
                    d2(k),
                    l1 * g2.v[k] + g2.w[k] + mp * reach * p2 + jp * dp2,
                );
                set(1, d2(k), g2.w[k] + mp * l2 * p2 + jp * dp2);
                for j in 0..M {
                    let (p1, dp1) = (g1.tip[j], g1.tip_slope[j]);
                    set(
                        d1(j),
                        d2(k),
                        p1 * (g2.v[k] + mp * p2) + dp1 * (g2.w[k] + mp * l2 * p2 + jp * dp2),
                    );
                    let (pj, dpj) = (g2.tip[j], g2.tip_slope[j]);
                    set(d2(j), d2(k), g2.gram[j][k] + mp * pj * p2 + jp * dpj * dp2);
                }
            }
        }
        _ => panic!("hand-derived entries are written for one and two links"),
    }
    m
}

/// Largest entry error of M(0) against the hand-derived entries, on the scale √(M_aa M_bb).
fn straight_arm_error<const L: usize, const M: usize, const N: usize>(
    model: &FlexibleLinkArm<f64, L, M, N>,
    flip_w: Option<(usize, usize)>,
) -> (f64, (usize, usize), f64, f64) {
    let arm = independent_copy(model);
    let rule = unit_rule(PANELS, POINTS);
    let integrals: Vec<Integrals<M>> = (0..L)
        .map(|i| {
            let flip = flip_w.and_then(|(li, j)| (li == i).then_some(j));
            link_integrals(&arm.links[i], &rule, flip)
        })
        .collect();
    let want = straight_arm_mass::<L, M, N>(&arm, &integrals);
    let got = model.mass_matrix(&SVector::zeros());
    let mut worst = (0.0, (0, 0), 0.0, 0.0);
    for a in 0..N {
        for b in 0..N {
            let scale = (want[(a, a)] * want[(b, b)]).abs().sqrt();
            let err = (got[(a, b)] - want[(a, b)]).abs() / scale;
            if err > worst.0 {
                worst = (err, (a, b), got[(a, b)], want[(a, b)]);
            }
        }
    }
    worst
}

/// The couplings of the last link's modes do not depend on q: its δ columns move only its own
/// points (J_δLj = φ_Lj(x) n_L) and the payload, and n_L · (x n_L − w e_L) = x, so
///
/// ```text
/// M_θLδLj = w_Lj + m_p ℓ φ_Lj + J_p φ'_Lj,     M_δLjδLk = Φ_Ljk + m_p φ_Ljφ_Lk + J_p φ'_Ljφ'_Lk.
/// ```
///
/// Returns the largest error over random states (scale √(M_aa M_bb)).
fn last_link_coupling_error<const L: usize, const M: usize, const N: usize>(
    model: &FlexibleLinkArm<f64, L, M, N>,
    seed: u64,
    flip_w: Option<usize>,
) -> f64 {
    let arm = independent_copy(model);
    let rule = unit_rule(PANELS, POINTS);
    let last = &arm.links[L - 1];
    let g = link_integrals(last, &rule, flip_w);
    let (mp, jp, l) = (arm.payload_mass, arm.payload_inertia, last.len);
    let theta = L - 1;
    let delta = |j: usize| L + (L - 1) * M + j;
    let mut rng = SplitMix64::new(seed);
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let (q, _) = random_state::<L, M, N>(&arm, &mut rng);
        let m = model.mass_matrix(&SVector::from(q));
        let scale = |a: usize, b: usize| (m[(a, a)] * m[(b, b)]).sqrt();
        for j in 0..M {
            let coupling = g.w[j] + mp * l * g.tip[j] + jp * g.tip_slope[j];
            worst = worst.max((m[(theta, delta(j))] - coupling).abs() / scale(theta, delta(j)));
            for k in 0..M {
                let block =
                    g.gram[j][k] + mp * g.tip[j] * g.tip[k] + jp * g.tip_slope[j] * g.tip_slope[k];
                worst =
                    worst.max((m[(delta(j), delta(k))] - block).abs() / scale(delta(j), delta(k)));
            }
        }
    }
    worst
}

fn assert_closed_forms<const L: usize, const M: usize, const N: usize>(
    name: &str,
    model: &FlexibleLinkArm<f64, L, M, N>,
    seed: u64,
) {
    let (modal, what) = modal_integral_error(model, None);
    let (straight, at, got, want) = straight_arm_error(model, None);
    let coupling = last_link_coupling_error(model, seed, None);
    println!(
        "{name}: modal integrals {modal:.2e} ({what}); M(0) entries {straight:.2e} at M{at:?}; \
         last-link couplings {coupling:.2e}"
    );
    assert!(modal <= TOL, "{name}: {what} ({modal:e} of its scale)");
    assert!(
        straight <= TOL,
        "{name}: M(0){at:?} = {got:e}, hand-derived {want:e} ({straight:e})"
    );
    assert!(
        coupling <= TOL,
        "{name}: last-link couplings off by {coupling:e}"
    );
}

#[test]
fn de_luca_siciliano_modal_integrals_and_couplings_match_closed_forms() {
    assert_closed_forms("De Luca–Siciliano 2×2", &de_luca_siciliano(), 25_001);
}

#[test]
fn feliu_modal_integrals_and_couplings_match_closed_forms() {
    assert_closed_forms("Feliu 1×2", &feliu::<2, 3>(), 25_002);
    assert_closed_forms("Feliu 1×3", &feliu::<3, 4>(), 25_003);
}

#[test]
fn two_link_three_mode_modal_integrals_and_couplings_match_closed_forms() {
    assert_closed_forms("2×3 with payload", &two_by_three(), 25_004);
}

// ---------------------------------------------------------------------------------------------
// 3. The comparisons can fail: each wrong variant of the independent side is detected.
// ---------------------------------------------------------------------------------------------

/// A tampered comparison must miss by far more than the tolerance: at least 1e6 × TOL.
const DETECTED: f64 = 1e6 * TOL;

#[test]
fn wrong_kinematics_are_detected_by_the_energy_comparison() {
    let arm = two_by_three();
    for tamper in [
        Tamper::FlipModalRate,
        Tamper::TransposeLinksAndModes,
        Tamper::PayloadTurnsWithLink,
        Tamper::HubRotorsWithRigidAngle,
    ] {
        let e = compare_with_kinematics(&arm, 15_004, tamper);
        println!(
            "2×3 with {tamper:?}: energy error {:.2e}, entry error {:.2e} at M{:?}",
            e.energy, e.entry, e.worst_entry
        );
        assert!(
            e.energy >= DETECTED && e.entry >= DETECTED,
            "{tamper:?} not detected: energy {:e}, entries {:e}",
            e.energy,
            e.entry
        );
    }
    // The same on the paper's arm, where L = M = 2: the transposition still shows, because the
    // two links' modes differ (link 1 carries link 2 and the payload at its tip).
    let e = compare_with_kinematics(&de_luca_siciliano(), 15_001, Tamper::TransposeLinksAndModes);
    assert!(e.energy >= DETECTED && e.entry >= DETECTED, "{e:?}");
    // And the one-link arm, with a flipped modal rate (the sign of v, w and φ(ℓ)'s coupling).
    let e = compare_with_kinematics(&feliu::<3, 4>(), 15_003, Tamper::FlipModalRate);
    assert!(e.energy >= DETECTED && e.entry >= DETECTED, "{e:?}");
}

#[test]
fn a_flipped_first_moment_is_detected_by_the_closed_form_checks() {
    // The sign of one w_ij = ∫ρxφ_ij flipped on the independent side, for every link and mode
    // of the 2×3 arm: the stored-integral check, the M(0) entries and (for the last link) the
    // constant couplings each report it.
    let arm = two_by_three();
    for i in 0..2 {
        for j in 0..3 {
            let (modal, what) = modal_integral_error(&arm, Some((i, j)));
            let (straight, at, _, _) = straight_arm_error(&arm, Some((i, j)));
            println!(
                "w_{i}{j} flipped: modal {modal:.2e} ({what}), M(0) {straight:.2e} at M{at:?}"
            );
            assert!(
                modal >= DETECTED,
                "flipped w_{i}{j} not seen by the modal check"
            );
            assert!(straight >= DETECTED, "flipped w_{i}{j} not seen in M(0)");
            if i == 1 {
                let coupling = last_link_coupling_error(&arm, 25_004, Some(j));
                assert!(
                    coupling >= DETECTED,
                    "flipped w_1{j} not seen in the couplings"
                );
            }
        }
    }
    let (straight, _, _, _) = straight_arm_error(&feliu::<2, 3>(), Some((0, 1)));
    assert!(straight >= DETECTED);
}
