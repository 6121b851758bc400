//! Single-mode shaper designs (the table in the module docs).

use super::{c, capacity_error, Mode, Shaper};
use crate::validate::error;
use flex_dyn::ParamError;
use nalgebra::RealField;

impl<T: RealField + Copy, const N: usize> Shaper<T, N> {
    /// The undamped design `a` (impulses at `0, T_d/2, T_d, …`) weighted for the mode's
    /// damping: `Aᵢ = aᵢ Kⁱ / Σ aⱼ Kʲ`. At the design frequency each impulse's contribution to
    /// the residual vector then equals the undamped one up to the common factor, so the
    /// undamped design's zeros (and, for the binomial designs, the zeros of its derivatives)
    /// hold exactly with damping (Singer–Seering 1990's damped ZV and ZVD are this form).
    fn half_period_train(mode: &Mode<T>, a: &[T]) -> Result<Self, ParamError> {
        if a.len() > N {
            return Err(capacity_error(a.len()));
        }
        let k = mode.half_period_decay();
        let half = mode.damped_period_s() / c::<T>(2.0);
        let mut out = Self::empty();
        let mut weight = T::one();
        let mut sum = T::zero();
        for (i, &ai) in a.iter().enumerate() {
            out.amplitudes[i] = ai * weight;
            out.times_s[i] = half * c::<T>(i as f64);
            sum += out.amplitudes[i];
            weight *= k;
        }
        out.len = a.len();
        for x in out.amplitudes.iter_mut().take(a.len()) {
            *x /= sum;
        }
        Ok(out)
    }

    /// Zero vibration (ZV): `[1, K]/(1+K)` at `0, T_d/2` (Singer–Seering 1990; Smith's
    /// posicast, 1957). V(ω_m) = 0; V = |cos(π ω/2ω_m)| undamped, so
    /// 30.9 % at 0.8 ω_m.
    ///
    /// # Errors
    /// `impulses` if `N < 2`.
    pub fn zv(mode: &Mode<T>) -> Result<Self, ParamError> {
        Self::half_period_train(mode, &[T::one(), T::one()])
    }

    /// Zero vibration and derivative (ZVD): `[1, 2K, K²]/(1+K)²` at `0, T_d/2, T_d`
    /// (Singer–Seering 1990). V and ∂V/∂ω vanish at ω_m; undamped V = cos²(π ω/2ω_m), 9.5 % at
    /// 0.8 ω_m.
    ///
    /// # Errors
    /// `impulses` if `N < 3`.
    pub fn zvd(mode: &Mode<T>) -> Result<Self, ParamError> {
        Self::half_period_train(mode, &[T::one(), c(2.0), T::one()])
    }

    /// ZVDD: `[1, 3K, 3K², K³]/(1+K)³` at `0, T_d/2, T_d, 3T_d/2` — V and its first two
    /// derivatives vanish at ω_m (the next derivative constraint after Singer–Seering's ZVD;
    /// ZV ∗ ZV ∗ ZV). Undamped V = |cos³(π ω/2ω_m)|.
    ///
    /// # Errors
    /// `impulses` if `N < 4`.
    pub fn zvdd(mode: &Mode<T>) -> Result<Self, ParamError> {
        Self::half_period_train(mode, &[T::one(), c(3.0), c(3.0), T::one()])
    }

    /// Extra-insensitive (EI) shaper with V(ω_m) = `v_tol` exactly: Singhose's undamped closed
    /// form `[(1+V)/4, (1−V)/2, (1+V)/4]` at `0, T/2, T` (Singhose, Seering & Singer 1994,
    /// J. Mech. Design 116; Singhose, Derezinski & Singer 1996, J. Guidance Control Dyn. 19(2)
    /// 385–391), K-weighted for damping with `V = V′ = v_tol (1+K)²/(4K² − v_tol (1−K)²)` so
    /// that the weighted shaper's V at ω_m is `v_tol` (module docs). At ζ = 0 it is the closed
    /// form itself.
    ///
    /// # Errors
    /// `v_tol` not finite or not in `(0, 2K²/(1+K²))` (beyond it the middle impulse would be
    /// negative; the bound is 1 undamped, 0.24 at ζ = 0.3); `impulses` if `N < 3`.
    pub fn ei(mode: &Mode<T>, v_tol: T) -> Result<Self, ParamError> {
        let k = mode.half_period_decay();
        let (one, two, four) = (T::one(), c::<T>(2.0), c::<T>(4.0));
        let bound = two * k * k / (one + k * k);
        if !(v_tol.is_finite() && v_tol > T::zero() && v_tol < bound) {
            return Err(error(
                "v_tol",
                None,
                "must be in (0, 2K²/(1+K²)), K = exp(-ζπ/sqrt(1-ζ²)) of the mode",
                v_tol,
            ));
        }
        let (p, m) = ((one + k) * (one + k), (one - k) * (one - k));
        let v = v_tol * p / (four * k * k - v_tol * m);
        let (outer, middle) = ((one + v) / four, (one - v) / two);
        Self::half_period_train(mode, &[outer, middle, outer])
    }

    /// The EI shaper by Singhose's published damped approximation (Singhose, Derezinski &
    /// Singer 1996): curve fits of the numerically optimised three-impulse EI shaper, with
    /// `t₃ = T_d` and
    ///
    /// ```text
    /// A₁ = 0.24968 + 0.24961 V + 0.80008 ζ + 1.23328 Vζ + 0.49599 ζ² + 3.17316 Vζ²
    /// A₃ = 0.25149 + 0.21474 V − 0.83249 ζ + 1.41498 Vζ + 0.85181 ζ² − 4.90094 Vζ²
    /// A₂ = 1 − A₁ − A₃
    /// t₂ = T_d (0.49990 + 0.46159 Vζ + 4.26169 Vζ² + 1.75601 Vζ³
    ///           + 8.57843 V²ζ − 108.644 V²ζ² + 336.989 V²ζ³)
    /// ```
    ///
    /// For comparison with [`Shaper::ei`]: V(ω_m) is within 0.2 percentage points of V_tol
    /// = 5 % over ζ ≤ 0.3, within 0.84 points over V_tol ≤ 15 % (worst at ζ = 0, where the
    /// fit misses the exact closed form).
    ///
    /// # Errors
    /// `damping_ratio` above 0.3 (the fit's range); `v_tol` not in `(0, 0.15]`; `impulses`
    /// if `N < 3`.
    pub fn ei_singhose_fit(mode: &Mode<T>, v_tol: T) -> Result<Self, ParamError> {
        let z = mode.damping_ratio();
        if z > c(0.3) {
            return Err(error(
                "damping_ratio",
                None,
                "must be <= 0.3 for Singhose's EI fit",
                z,
            ));
        }
        if !(v_tol.is_finite() && v_tol > T::zero() && v_tol <= c(0.15)) {
            return Err(error(
                "v_tol",
                None,
                "must be in (0, 0.15] for Singhose's EI fit",
                v_tol,
            ));
        }
        if N < 3 {
            return Err(capacity_error(3));
        }
        let v = v_tol;
        let a1 = c::<T>(0.24968)
            + c::<T>(0.24961) * v
            + (c::<T>(0.80008) + c::<T>(1.23328) * v) * z
            + (c::<T>(0.49599) + c::<T>(3.17316) * v) * z * z;
        let a3 = c::<T>(0.25149) + c::<T>(0.21474) * v
            - (c::<T>(0.83249) - c::<T>(1.41498) * v) * z
            + (c::<T>(0.85181) - c::<T>(4.90094) * v) * z * z;
        let t2 = c::<T>(0.49990)
            + (c::<T>(0.46159) * z + c::<T>(4.26169) * z * z + c::<T>(1.75601) * z * z * z) * v
            + (c::<T>(8.57843) * z - c::<T>(108.644) * z * z + c::<T>(336.989) * z * z * z) * v * v;
        let td = mode.damped_period_s();
        let mut out = Self::empty();
        out.amplitudes[0] = a1;
        out.amplitudes[1] = T::one() - a1 - a3;
        out.amplitudes[2] = a3;
        out.times_s[1] = t2 * td;
        out.times_s[2] = td;
        out.len = 3;
        Ok(out)
    }

    /// Two-hump EI: Singhose's undamped closed form (Singhose, Seering & Singer 1997, "Vibration
    /// reduction using multi-hump input shapers", J. Dyn. Sys. Meas. Control 119(2) 320–326):
    /// `X = (V² (sqrt(1 − V²) + 1))^{1/3}`, `a₁ = a₄ = (3X² + 2X + 3V²)/(16X)`,
    /// `a₂ = a₃ = ½ − a₁` at `0, T/2, T, 3T/2` — zero vibration at ω_m and two humps of height
    /// `v_tol` either side — K-weighted for damping (module docs: the zero at ω_m stays exact,
    /// the humps fall below `v_tol`).
    ///
    /// # Errors
    /// `v_tol` not in `(0, 1)`; `impulses` if `N < 4`.
    pub fn two_hump_ei(mode: &Mode<T>, v_tol: T) -> Result<Self, ParamError> {
        if !(v_tol.is_finite() && v_tol > T::zero() && v_tol < T::one()) {
            return Err(error("v_tol", None, "must be in (0, 1)", v_tol));
        }
        let v2 = v_tol * v_tol;
        let x = (v2 * ((T::one() - v2).sqrt() + T::one())).cbrt();
        let a1 = (c::<T>(3.0) * x * x + c::<T>(2.0) * x + c::<T>(3.0) * v2) / (c::<T>(16.0) * x);
        let a2 = c::<T>(0.5) - a1;
        Self::half_period_train(mode, &[a1, a2, a2, a1])
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // in tests a failed unwrap is the failure report
mod tests {
    use super::*;

    fn undamped() -> Mode<f64> {
        Mode::new(1.0, 0.0).unwrap()
    }

    #[test]
    fn undamped_closed_forms() {
        // ZV / ZVD / ZVDD at 0.8 ω_m: |cos(0.4π)|ⁿ.
        let c = (0.4 * core::f64::consts::PI).cos();
        let zv = Shaper::<f64, 2>::zv(&undamped()).unwrap();
        let zvd = Shaper::<f64, 3>::zvd(&undamped()).unwrap();
        let zvdd = Shaper::<f64, 4>::zvdd(&undamped()).unwrap();
        assert!((zv.residual_vibration(0.8, 0.0) - c).abs() < 1e-15);
        assert!((zvd.residual_vibration(0.8, 0.0) - c * c).abs() < 1e-15);
        assert!((zvdd.residual_vibration(0.8, 0.0) - c * c * c).abs() < 1e-15);
        // EI: the closed form's amplitudes.
        let ei = Shaper::<f64, 3>::ei(&undamped(), 0.05).unwrap();
        for (a, b) in ei.amplitudes().iter().zip([0.2625, 0.475, 0.2625]) {
            assert!((a - b).abs() < 1e-15);
        }
        // Two-hump EI at 5 %: Singhose 1997's a₁ = 0.1598.
        let th = Shaper::<f64, 4>::two_hump_ei(&undamped(), 0.05).unwrap();
        assert!((th.amplitudes()[0] - 0.1598).abs() < 1e-4);
        assert!(th.residual_vibration(1.0, 0.0) < 1e-15);
    }

    #[test]
    fn damped_binomials_are_singer_seering() {
        let m = Mode::new(5.0, 0.1).unwrap();
        let k = m.half_period_decay();
        let zvd = Shaper::<f64, 3>::zvd(&m).unwrap();
        let d = (1.0 + k) * (1.0 + k);
        for (a, b) in zvd
            .amplitudes()
            .iter()
            .zip([1.0 / d, 2.0 * k / d, k * k / d])
        {
            assert!((a - b).abs() < 1e-15);
        }
        assert!((zvd.duration_s() - m.damped_period_s()).abs() < 1e-15);
        // V and its slope vanish at the design frequency.
        let h = 1e-4;
        let slope = (zvd.residual_vibration(5.0 + h, 0.1) - zvd.residual_vibration(5.0 - h, 0.1))
            / (2.0 * h);
        assert!(zvd.residual_vibration_of(&m) < 1e-15 && slope.abs() < 1e-6);
    }

    #[test]
    fn rejections() {
        let m = Mode::new(1.0, 0.3).unwrap();
        assert_eq!(Shaper::<f64, 1>::zv(&m).unwrap_err().field, "impulses");
        assert_eq!(Shaper::<f64, 2>::zvd(&m).unwrap_err().field, "impulses");
        assert_eq!(Shaper::<f64, 3>::zvdd(&m).unwrap_err().field, "impulses");
        assert_eq!(Shaper::<f64, 3>::ei(&m, 0.3).unwrap_err().field, "v_tol");
        assert_eq!(Shaper::<f64, 3>::ei(&m, 0.0).unwrap_err().field, "v_tol");
        assert!(Shaper::<f64, 3>::ei(&m, 0.2).is_ok());
        assert_eq!(
            Shaper::<f64, 2>::ei(&m, 0.05).unwrap_err().field,
            "impulses"
        );
        let e = Shaper::<f64, 3>::ei_singhose_fit(&Mode::new(1.0, 0.31).unwrap(), 0.05);
        assert_eq!(e.unwrap_err().field, "damping_ratio");
        let e = Shaper::<f64, 3>::ei_singhose_fit(&m, 0.16).unwrap_err();
        assert_eq!(e.field, "v_tol");
        assert_eq!(
            Shaper::<f64, 2>::ei_singhose_fit(&m, 0.05)
                .unwrap_err()
                .field,
            "impulses"
        );
        assert_eq!(
            Shaper::<f64, 4>::two_hump_ei(&m, 1.0).unwrap_err().field,
            "v_tol"
        );
        assert_eq!(
            Shaper::<f64, 4>::two_hump_ei(&m, f64::NAN)
                .unwrap_err()
                .field,
            "v_tol"
        );
        assert_eq!(
            Shaper::<f64, 3>::two_hump_ei(&m, 0.05).unwrap_err().field,
            "impulses"
        );
    }
}
