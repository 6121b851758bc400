//! A linear state-space model `ẋ = A x + B u, y = C x + D u` (or `x⁺ = A x + B u` at a sample
//! period), with what is asked of one: poles with their frequency and damping, exact
//! zero-order-hold discretization and the frequency response.

use flex_dyn::nalgebra::{Complex, DMatrix, DVector};

/// Continuous-time plant, or the discrete-time closed loop at the control period.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelKind {
    /// The plant alone, continuous time, input = actuator torques.
    Plant,
    /// Plant (zero-order hold at the control period) and law, discrete time; input = a torque
    /// added to the law's command (a disturbance), state = (q, q̇, law state).
    ClosedLoop,
}

/// Where a model was linearized.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    /// Coordinates (rad, m).
    pub q: Vec<f64>,
    /// Rates.
    pub qd: Vec<f64>,
    /// Actuator torque there (N m): the holding torque, or the law's command.
    pub u: Vec<f64>,
    /// The law's state (closed loop).
    pub law_state: Vec<f64>,
    /// The time the law was evaluated at (s).
    pub time_s: f64,
    /// How far from an equilibrium: max |bias − B u| (N m) for the plant, max |G(z) − z| for
    /// the closed loop's fixed point.
    pub residual: f64,
}

/// A linear model with named states, inputs and outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// What the model describes.
    pub kind: ModelKind,
    /// State matrix.
    pub a: DMatrix<f64>,
    /// Input matrix.
    pub b: DMatrix<f64>,
    /// Output matrix.
    pub c: DMatrix<f64>,
    /// Feedthrough.
    pub d: DMatrix<f64>,
    /// Sample period (s); `None` for continuous time.
    pub dt: Option<f64>,
    /// State names (`theta1`, `theta1_rate`, …, `law.integral_nm`).
    pub state_names: Vec<String>,
    /// Input names (`torque1`, …).
    pub input_names: Vec<String>,
    /// Output names.
    pub output_names: Vec<String>,
    /// The plant's coordinate names.
    pub coordinate_names: Vec<String>,
    /// Where it was linearized.
    pub operating_point: OperatingPoint,
}

/// A pole with its continuous-time equivalent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pole {
    /// The eigenvalue of A (s-plane, or z-plane for a discrete model).
    pub value: Complex<f64>,
    /// Its continuous equivalent s (= value, or ln z / dt).
    pub s: Complex<f64>,
    /// Natural frequency |s| / 2π (Hz).
    pub frequency_hz: f64,
    /// Damping ratio −Re s / |s| (1 for a pole at the origin by convention: no oscillation).
    pub damping_ratio: f64,
}

impl LinearModel {
    /// The eigenvalues of A with their continuous equivalents, by ascending frequency.
    pub fn poles(&self) -> Vec<Pole> {
        let mut poles: Vec<Pole> = self
            .a
            .complex_eigenvalues()
            .iter()
            .map(|&value| {
                let s = match self.dt {
                    None => value,
                    Some(dt) => value.ln() / dt,
                };
                let w = s.norm();
                Pole {
                    value,
                    s,
                    frequency_hz: w / (2.0 * std::f64::consts::PI),
                    damping_ratio: if w > 0.0 { -s.re / w } else { 1.0 },
                }
            })
            .collect();
        poles.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        poles
    }

    /// True when every pole is strictly stable: Re < 0 (continuous) or |z| < 1 (discrete).
    pub fn is_stable(&self) -> bool {
        self.poles().iter().all(|p| match self.dt {
            None => p.value.re < 0.0,
            Some(_) => p.value.norm() < 1.0,
        })
    }

    /// The largest |z| (discrete) or Re s (continuous): the stability margin's sign.
    pub fn spectral_abscissa(&self) -> f64 {
        self.poles()
            .iter()
            .map(|p| match self.dt {
                None => p.value.re,
                Some(_) => p.value.norm(),
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The same model at sample period `dt` by an exact zero-order hold. Errors for a model
    /// that is already discrete or a `dt` that is not > 0.
    pub fn discretize(&self, dt: f64) -> Result<LinearModel, String> {
        if self.dt.is_some() {
            return Err("the model is already discrete".into());
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(format!("dt must be finite and > 0, got {dt}"));
        }
        let (a, b) = zoh(&self.a, &self.b, dt);
        Ok(LinearModel {
            a,
            b,
            dt: Some(dt),
            ..self.clone()
        })
    }

    /// `H(f) = C (sI − A)⁻¹ B + D` from input `input` to output `output` at each frequency (Hz),
    /// with `s = j2πf`, or `z = e^{j2πf dt}` for a discrete model. NaN where the resolvent is
    /// singular (exactly on a pole).
    pub fn frequency_response(
        &self,
        freqs_hz: &[f64],
        input: usize,
        output: usize,
    ) -> Vec<Complex<f64>> {
        let n = self.a.nrows();
        let a = self.a.map(|v| Complex::new(v, 0.0));
        let b = DVector::from_iterator(
            n,
            self.b.column(input).iter().map(|v| Complex::new(*v, 0.0)),
        );
        let c = self.c.row(output).map(|v| Complex::new(v, 0.0));
        let d = self.d[(output, input)];
        freqs_hz
            .iter()
            .map(|f| {
                let w = 2.0 * std::f64::consts::PI * f;
                let s = match self.dt {
                    None => Complex::new(0.0, w),
                    Some(dt) => Complex::new(0.0, w * dt).exp(),
                };
                let m = DMatrix::<Complex<f64>>::identity(n, n) * s - &a;
                match m.lu().solve(&b) {
                    Some(x) => (&c * x)[(0, 0)] + d,
                    None => Complex::new(f64::NAN, f64::NAN),
                }
            })
            .collect()
    }

    /// The index of a named output.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.output_names.iter().position(|n| n == name)
    }

    /// The index of a named state.
    pub fn state_index(&self, name: &str) -> Option<usize> {
        self.state_names.iter().position(|n| n == name)
    }
}

/// Exact zero-order-hold discretization: `exp([[A, B], [0, 0]] dt) = [[Φ, Γ], [0, I]]`, so
/// `Φ = e^{A dt}` and `Γ = ∫₀^dt e^{Aτ} dτ B` (nalgebra's Padé matrix exponential).
pub fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, dt: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = a.nrows();
    let m = b.ncols();
    let mut block = DMatrix::zeros(n + m, n + m);
    block.view_mut((0, 0), (n, n)).copy_from(&(a * dt));
    block.view_mut((0, n), (n, m)).copy_from(&(b * dt));
    let e = block.exp();
    (
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oscillator(w: f64, zeta: f64) -> LinearModel {
        LinearModel {
            kind: ModelKind::Plant,
            a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * zeta * w]),
            b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
            c: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            d: DMatrix::zeros(1, 1),
            dt: None,
            state_names: vec!["x".into(), "x_rate".into()],
            input_names: vec!["force".into()],
            output_names: vec!["x".into()],
            coordinate_names: vec!["x".into()],
            operating_point: OperatingPoint {
                q: vec![0.0],
                qd: vec![0.0],
                u: vec![0.0],
                law_state: vec![],
                time_s: 0.0,
                residual: 0.0,
            },
        }
    }

    #[test]
    fn oscillator_poles_frequency_response_and_zoh() {
        let (w, zeta) = (2.0 * std::f64::consts::PI * 3.0, 0.05);
        let m = oscillator(w, zeta);
        let p = m.poles();
        assert!((p[0].frequency_hz - 3.0).abs() < 1e-12, "{:?}", p[0]);
        assert!((p[0].damping_ratio - zeta).abs() < 1e-12);
        // |H(jw_n)| = 1/(2 ζ w²) with phase −90°.
        let h = m.frequency_response(&[3.0], 0, 0)[0];
        assert!((h.norm() - 1.0 / (2.0 * zeta * w * w)).abs() < 1e-12 * h.norm());
        assert!((h.arg() + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // The discrete model's poles are e^{s dt}; its steady gain equals the continuous 1/w².
        let dt = 1e-3;
        let md = m.discretize(dt).unwrap();
        let pd = md.poles();
        assert!((pd[0].frequency_hz - 3.0).abs() < 1e-9, "{:?}", pd[0]);
        assert!((pd[0].damping_ratio - zeta).abs() < 1e-9);
        let h0 = md.frequency_response(&[0.0], 0, 0)[0];
        assert!((h0.re - 1.0 / (w * w)).abs() < 1e-9 / (w * w), "{h0}");
        assert!(md.discretize(dt).is_err());
        assert!(m.discretize(0.0).is_err());
    }

    #[test]
    fn zoh_of_a_double_integrator_is_the_textbook_one() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let (p, g) = zoh(&a, &b, 0.1);
        let expect_p = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.0, 1.0]);
        let expect_g = DMatrix::from_row_slice(2, 1, &[0.005, 0.1]);
        assert!((p - expect_p).amax() < 1e-15);
        assert!((g - expect_g).amax() < 1e-15);
    }
}
