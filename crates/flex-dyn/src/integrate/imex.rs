//! Implicit–explicit Runge–Kutta step for plants with stiff joint friction.
//!
//! The tanh-regularized Coulomb friction `F_c tanh(q̇ᵢ / v_s)` acts near stick as a damper of
//! slope `F_c / v_s`: with `v_s` small enough to "hold" a joint it is by far the fastest term
//! of the model, and an explicit method needs sub-steps for it alone (RK4 is stable while
//! `h (M⁻¹)ᵢᵢ F_c / v_s ≲ 2.78`). This step treats that one force implicitly and everything
//! else explicitly, with the additive Runge–Kutta pair ARK4(3)6L\[2\]SA of Kennedy & Carpenter
//! (Appl. Numer. Math. 44, 2003, 139–181; the tables as in SUNDIALS' ARKODE,
//! `ARK436L2SA_ERK_6_3_4` / `ARK436L2SA_DIRK_6_3_4`): six stages, fourth order for the sum
//! of the two parts, the implicit part L-stable and stiffly accurate, so the step stays
//! stable and damps the stick mode whatever `F_c / v_s` is, and keeps steady creep exact.
//!
//! Split of `ẋ = Fᴱ(x) + Fᴵ(x)` for `x = (q, q̇)`:
//! - explicit `Fᴱ = (q̇, M⁻¹(B u − c − d − k − g))` without the friction of coordinate `i`
//!   ([`Plant::explicit_forward_dynamics`]);
//! - implicit `Fᴵ = (0, −M(q)⁻¹ eᵢ f(q̇ᵢ))` with `f` the friction of coordinate `i`
//!   ([`Plant::implicit_friction`]).
//!
//! Because `Fᴵ` has no position part, every stage position `Qₛ` is explicit. The stage
//! velocity solves `Vₛ = Rₛ − γ h w f(Vₛ,ᵢ)` with `w = M(Qₛ)⁻¹ eᵢ` known, which reduces to
//! the scalar equation `v + γ h wᵢ f(v) = Rₛ,ᵢ`; `v + a f(v)` is strictly increasing
//! (`f` monotone, `a > 0`), so the root is unique and lies between 0 and `Rₛ,ᵢ`. It is found
//! by [`NEWTON_ITERATIONS`] Newton steps from the better of the stick and slide estimates,
//! kept inside that bracket: a fixed count, the same work every step. The count converges to
//! round-off while the stage stiffness `κ = γ h wᵢ F_c / v_s ≤ 30`
//! ([`STAGE_STIFFNESS_RATING`], tested over a sweep);
//! [`stage_stiffness`] reports `κ` so a configuration can be checked once, at setup.
//!
//! Cost per step: six explicit dynamics evaluations, six inverse-mass columns and five scalar
//! solves, against four evaluations per RK4 sub-step.

use crate::friction::JointFriction;
use crate::{DynamicsError, Plant, State};
use nalgebra::{RealField, SVector};

const STAGES: usize = 6;

/// Explicit table `aᴱ` (strictly lower triangular).
#[allow(clippy::excessive_precision)]
const EXPLICIT: [[f64; STAGES]; STAGES] = [
    [0.0; STAGES],
    [0.5, 0.0, 0.0, 0.0, 0.0, 0.0],
    [13861.0 / 62500.0, 6889.0 / 62500.0, 0.0, 0.0, 0.0, 0.0],
    [
        -116923316275.0 / 2393684061468.0,
        -2731218467317.0 / 15368042101831.0,
        9408046702089.0 / 11113171139209.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        -451086348788.0 / 2902428689909.0,
        -2682348792572.0 / 7519795681897.0,
        12662868775082.0 / 11960479115383.0,
        3355817975965.0 / 11060851509271.0,
        0.0,
        0.0,
    ],
    [
        647845179188.0 / 3216320057751.0,
        73281519250.0 / 8382639484533.0,
        552539513391.0 / 3454668386233.0,
        3354512671639.0 / 8306763924573.0,
        4040.0 / 17871.0,
        0.0,
    ],
];

/// Diagonal of the implicit table (ESDIRK: the first stage is explicit).
pub const GAMMA: f64 = 0.25;

/// Implicit table `aᴵ` (lower triangular, diagonal [`GAMMA`] after the first stage).
const IMPLICIT: [[f64; STAGES]; STAGES] = [
    [0.0; STAGES],
    [0.25, GAMMA, 0.0, 0.0, 0.0, 0.0],
    [8611.0 / 62500.0, -1743.0 / 31250.0, GAMMA, 0.0, 0.0, 0.0],
    [
        5012029.0 / 34652500.0,
        -654441.0 / 2922500.0,
        174375.0 / 388108.0,
        GAMMA,
        0.0,
        0.0,
    ],
    [
        15267082809.0 / 155376265600.0,
        -71443401.0 / 120774400.0,
        730878875.0 / 902184768.0,
        2285395.0 / 8070912.0,
        GAMMA,
        0.0,
    ],
    WEIGHTS,
];

/// Weights `b`, shared by both tables (and the implicit table's last row: stiffly accurate).
const WEIGHTS: [f64; STAGES] = [
    82889.0 / 524892.0,
    0.0,
    15625.0 / 83664.0,
    69875.0 / 102672.0,
    -2260.0 / 8211.0,
    GAMMA,
];

/// Newton steps per implicit stage: converged to round-off for stage stiffness
/// `κ ≤` [`STAGE_STIFFNESS_RATING`].
pub const NEWTON_ITERATIONS: usize = 6;

/// The largest stage stiffness `κ` ([`stage_stiffness`]) for which [`NEWTON_ITERATIONS`]
/// converge to round-off (tested over a sweep of speeds and friction laws).
pub const STAGE_STIFFNESS_RATING: f64 = 30.0;

/// The stage stiffness `κ = γ h (M⁻¹)ᵢᵢ (b + F_c / v_s)` of the implicit friction at
/// configuration `q`, for a step `h`: the number the fixed Newton count is rated for
/// (`κ ≤` [`STAGE_STIFFNESS_RATING`]). `None` when the plant has no implicit friction.
///
/// # Errors
/// As [`Plant::inverse_mass_column`].
pub fn stage_stiffness<T, P, const N: usize, const U: usize>(
    plant: &P,
    q: &SVector<T, N>,
    h: T,
) -> Result<Option<T>, DynamicsError>
where
    T: RealField + Copy,
    P: Plant<T, N, U> + ?Sized,
{
    let Some((i, joint)) = plant.implicit_friction() else {
        return Ok(None);
    };
    let w = plant.inverse_mass_column(q, i)?;
    let m = w.get(i).copied().unwrap_or_else(T::zero);
    Ok(Some(
        nalgebra::convert::<f64, T>(GAMMA) * h * m * joint.peak_slope(),
    ))
}

/// Solves `v + a f(v) = r` for `a > 0` and the monotone friction `f` of `joint`, in
/// [`NEWTON_ITERATIONS`] Newton steps kept inside the bracket `[min(0, r), max(0, r)]`.
///
/// The start is the better of two estimates: sticking (`f` linearised at 0, slope
/// `b + F_c / v_s`) and sliding (`f = b v ± F_c`). From either, on a function that is concave
/// where the root is (for `r > 0`; convex for `r < 0`), Newton approaches the root from one
/// side without overshooting into the other branch of the `tanh`.
#[inline]
pub fn solve_friction_stage<T: RealField + Copy>(joint: &JointFriction<T>, a: T, r: T) -> T {
    let one = T::one();
    let (b, fc, vs) = (
        joint.viscous_nms_per_rad,
        joint.coulomb_nm,
        joint.velocity_scale_rad_s,
    );
    let stick = r / (one + a * (b + fc / vs));
    let push = a * fc;
    let slide = (if r > T::zero() { r - push } else { r + push }) / (one + a * b);
    let mut v = if r.abs() > push && slide.abs() > stick.abs() {
        slide
    } else {
        stick
    };
    let (lo, hi) = (r.min(T::zero()), r.max(T::zero()));
    for _ in 0..NEWTON_ITERATIONS {
        let (f, df) = joint.force_and_slope(v);
        let g = v + a * f - r;
        v = (v - g / (one + a * df)).max(lo).min(hi);
    }
    v
}

/// The node c_i = Σ_j a_ij of stage `stage` (the stage time is t + c_i h; both tableaus share
/// their nodes).
pub(super) fn node<T: RealField + Copy>(stage: usize) -> T {
    let row = EXPLICIT.get(stage).copied().unwrap_or([0.0; STAGES]);
    nalgebra::convert::<f64, T>(row.iter().sum())
}

/// One ARK4(3)6L\[2\]SA step of length `h`, with `u(stage)` the input at each stage (the held
/// input for every stage, or a time signal at the stage nodes).
#[inline(always)]
pub(super) fn imex_substep<T, P, const N: usize, const U: usize>(
    plant: &P,
    s: &State<T, N>,
    u: impl Fn(usize) -> SVector<T, U>,
    h: T,
) -> Result<State<T, N>, DynamicsError>
where
    T: RealField + Copy,
    P: Plant<T, N, U> + ?Sized,
{
    let c = |x: f64| nalgebra::convert::<f64, T>(x);
    let implicit = plant.implicit_friction();
    let zero = SVector::<T, N>::zeros();
    let mut velocity = [zero; STAGES];
    let mut explicit_acc = [zero; STAGES];
    let mut implicit_acc = [zero; STAGES];
    for stage in 0..STAGES {
        let (mut q, mut v) = (s.q, s.qd);
        for j in 0..stage {
            let (ae, ai) = (c(EXPLICIT[stage][j]) * h, c(IMPLICIT[stage][j]) * h);
            q += velocity[j] * ae;
            v += explicit_acc[j] * ae + implicit_acc[j] * ai;
        }
        if let Some((i, joint)) = implicit {
            let w = plant.inverse_mass_column(&q, i)?;
            let wi = w.get(i).copied().unwrap_or_else(T::zero);
            let vi = v.get(i).copied().unwrap_or_else(T::zero);
            let force = if stage == 0 {
                joint.force(vi)
            } else {
                let a = c(GAMMA) * h;
                let root = solve_friction_stage(&joint, a * wi, vi);
                let force = joint.force(root);
                v -= w * (a * force);
                // The solved component exactly (the update above gives it up to round-off).
                if let Some(slot) = v.get_mut(i) {
                    *slot = root;
                }
                force
            };
            implicit_acc[stage] = w * (-force);
        }
        velocity[stage] = v;
        explicit_acc[stage] = plant.explicit_forward_dynamics(&q, &v, &u(stage))?;
    }
    let (mut q, mut qd) = (s.q, s.qd);
    for j in 0..STAGES {
        let bh = c(WEIGHTS[j]) * h;
        q += velocity[j] * bh;
        qd += (explicit_acc[j] + implicit_acc[j]) * bh;
    }
    Ok(State { q, qd })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nodes(a: &[[f64; STAGES]; STAGES]) -> [f64; STAGES] {
        let mut c = [0.0; STAGES];
        for (ci, row) in c.iter_mut().zip(a) {
            *ci = row.iter().sum();
        }
        c
    }

    fn times(a: &[[f64; STAGES]; STAGES], x: &[f64; STAGES]) -> [f64; STAGES] {
        let mut y = [0.0; STAGES];
        for (yi, row) in y.iter_mut().zip(a) {
            *yi = row.iter().zip(x).map(|(p, q)| p * q).sum();
        }
        y
    }

    fn dot(x: &[f64; STAGES], y: &[f64; STAGES]) -> f64 {
        x.iter().zip(y).map(|(p, q)| p * q).sum()
    }

    fn mul(x: &[f64; STAGES], y: &[f64; STAGES]) -> [f64; STAGES] {
        let mut z = [0.0; STAGES];
        for ((zi, p), q) in z.iter_mut().zip(x).zip(y) {
            *zi = p * q;
        }
        z
    }

    /// The order conditions up to four for the explicit table, the implicit table and all
    /// their couplings (with shared nodes, Kennedy & Carpenter's conditions reduce to the
    /// classical ones with each `A` free to be either table).
    #[test]
    fn tables_satisfy_the_fourth_order_conditions() {
        let (ce, ci) = (nodes(&EXPLICIT), nodes(&IMPLICIT));
        for (x, y) in ce.iter().zip(&ci) {
            assert!((x - y).abs() < 1e-12, "nodes differ: {ce:?} vs {ci:?}");
        }
        let c = ce;
        let b = WEIGHTS;
        let ones = [1.0; STAGES];
        let close = |x: f64, want: f64, what: (&str, usize, usize)| {
            assert!((x - want).abs() < 1e-11, "{what:?}: {x} vs {want}");
        };
        close(dot(&b, &ones), 1.0, ("Σb", 0, 0));
        close(dot(&b, &c), 0.5, ("Σbc", 0, 0));
        close(dot(&b, &mul(&c, &c)), 1.0 / 3.0, ("Σbc²", 0, 0));
        close(dot(&b, &mul(&mul(&c, &c), &c)), 0.25, ("Σbc³", 0, 0));
        let tables = [&EXPLICIT, &IMPLICIT];
        for (k, a) in tables.iter().enumerate() {
            close(dot(&b, &times(a, &c)), 1.0 / 6.0, ("ΣbAc", k, 0));
            close(dot(&b, &mul(&c, &times(a, &c))), 1.0 / 8.0, ("ΣbcAc", k, 0));
            close(
                dot(&b, &times(a, &mul(&c, &c))),
                1.0 / 12.0,
                ("ΣbAc²", k, 0),
            );
            for (l, a2) in tables.iter().enumerate() {
                close(
                    dot(&b, &times(a, &times(a2, &c))),
                    1.0 / 24.0,
                    ("ΣbAAc", k, l),
                );
            }
        }
    }

    #[test]
    fn friction_stage_solve_converges_to_round_off_up_to_kappa_30() {
        let s = 1e-3;
        let mut worst = 0.0f64;
        for &kappa in &[0.01, 0.1, 1.0, 3.0, 10.0, 30.0] {
            for &viscous in &[0.0, 0.5] {
                let joint = JointFriction {
                    viscous_nms_per_rad: viscous,
                    coulomb_nm: 0.4,
                    velocity_scale_rad_s: s,
                };
                let a = kappa * s / 0.4;
                for k in -2000..=2000 {
                    let r = f64::from(k) / 200.0 * a * 0.4;
                    let v = solve_friction_stage(&joint, a, r);
                    let residual = v + a * joint.force(v) - r;
                    // relative to the terms' size: |r| + a F_c
                    worst = worst.max(residual.abs() / (r.abs() + a * 0.4 + s));
                }
            }
        }
        assert!(worst < 1e-13, "worst relative residual {worst:e}");
    }

    #[test]
    fn friction_stage_solve_is_not_converged_far_beyond_its_rating() {
        // κ = 1e4: six Newton steps are not enough near the break-away knee (the rating above
        // is a real limit, not a formality).
        let s = 1e-3;
        let joint = JointFriction {
            viscous_nms_per_rad: 0.0,
            coulomb_nm: 0.4,
            velocity_scale_rad_s: s,
        };
        let a = 1e4 * s / 0.4;
        let worst = (-2000..=2000)
            .map(|k| {
                let r = f64::from(k) / 200.0 * a * 0.4;
                let v = solve_friction_stage(&joint, a, r);
                (v + a * joint.force(v) - r).abs() / (r.abs() + a * 0.4 + s)
            })
            .fold(0.0f64, f64::max);
        assert!(worst > 1e-6, "{worst:e}");
    }
}
