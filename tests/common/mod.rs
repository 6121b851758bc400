//! Shared test helpers: tolerance checks, a seeded sampler, and the property checks every
//! plant must pass (M SPD, Ṁ − 2C skew with c = C q̇, energy conservation and dissipation).
#![allow(dead_code)] // each test binary uses a different subset of the helpers

use flex_dyn::nalgebra::{SMatrix, SVector};
use flex_dyn::{integrate, Method, Plant, State};

/// |a − b| ≤ rel · max(|a|, |b|, floor): relative comparison with an absolute floor for values
/// near zero.
pub fn assert_close(what: &str, a: f64, b: f64, rel: f64, floor: f64) {
    let scale = a.abs().max(b.abs()).max(floor);
    assert!(
        (a - b).abs() <= rel * scale,
        "{what}: {a} vs {b} differ by {} (allowed {} = {rel} × {scale})",
        (a - b).abs(),
        rel * scale
    );
}

/// A seeded sampler over the project's generator ([`flex_dyn::random::SplitMix64`]) so every
/// property test is reproducible.
pub struct Sampler(flex_dyn::random::SplitMix64);

impl Sampler {
    pub fn new(seed: u64) -> Self {
        Self(flex_dyn::random::SplitMix64::new(seed))
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.uniform(lo, hi)
    }
    /// A vector with entry i uniform in [-scale[i], scale[i]).
    pub fn vector<const N: usize>(&mut self, scale: &[f64; N]) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.uniform(-scale[i], scale[i]))
    }
}

/// M(q) symmetric (to round-off) and positive definite.
pub fn check_mass_spd<P: Plant<f64, N, U>, const N: usize, const U: usize>(
    plant: &P,
    q: &SVector<f64, N>,
) {
    let m = plant.mass_matrix(q);
    let asym = (m - m.transpose()).abs().max();
    assert!(
        asym <= 1e-12 * m.abs().max(),
        "M not symmetric at q = {q}: max |M − Mᵀ| = {asym}"
    );
    // Cholesky succeeds exactly for symmetric positive definite matrices; a tiny pivot would
    // mean M is numerically singular, so require the smallest one to be well above round-off.
    let l = flex_dyn::nalgebra::Cholesky::new(m)
        .unwrap_or_else(|| panic!("M not positive definite at q = {q}: {m}"))
        .unpack();
    let min_pivot = l
        .diagonal()
        .iter()
        .fold(f64::INFINITY, |a, &b| a.min(b * b));
    assert!(
        min_pivot > 1e-9 * m.abs().max(),
        "M nearly singular at q = {q}: min pivot {min_pivot}"
    );
}

/// The Christoffel matrix C(q, q̇) computed from central finite differences of M:
/// C_kj = Σ_i ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k) q̇_i.
pub fn christoffel_fd<P: Plant<f64, N, U>, const N: usize, const U: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    h: f64,
) -> SMatrix<f64, N, N> {
    let dm: [SMatrix<f64, N, N>; N] = core::array::from_fn(|i| {
        let mut e = SVector::<f64, N>::zeros();
        e[i] = h;
        (plant.mass_matrix(&(q + e)) - plant.mass_matrix(&(q - e))) / (2.0 * h)
    });
    SMatrix::from_fn(|k, j| {
        (0..N)
            .map(|i| 0.5 * (dm[i][(k, j)] + dm[j][(k, i)] - dm[k][(i, j)]) * qd[i])
            .sum()
    })
}

/// The plant's c(q, q̇) equals C q̇ for the Christoffel C of its own M, and Ṁ − 2C is
/// skew-symmetric (Ṁ by finite differences along q̇). Tolerances are relative to the size of
/// the terms; finite differences limit them to about 1e-6.
pub fn check_coriolis<P: Plant<f64, N, U>, const N: usize, const U: usize>(
    plant: &P,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) {
    let h = 1e-6;
    let c_mat = christoffel_fd(plant, q, qd, h);
    let c_model = plant.velocity_forces(q, qd);
    let c_fd = c_mat * qd;
    let scale = c_fd
        .abs()
        .max()
        .max(1e-9 * plant.mass_matrix(q).abs().max() * qd.norm_squared());
    let err = (c_model - c_fd).abs().max();
    assert!(
        err <= 1e-6 * scale.max(1e-12),
        "c(q, q̇) differs from C q̇ at q = {q}, q̇ = {qd}: model {c_model}, Christoffel {c_fd}"
    );
    let m_dot = (plant.mass_matrix(&(q + qd * h)) - plant.mass_matrix(&(q - qd * h))) / (2.0 * h);
    let n = m_dot - c_mat * 2.0;
    let skew_err = (n + n.transpose()).abs().max();
    assert!(
        skew_err <= 1e-6 * n.abs().max().max(1e-12),
        "Ṁ − 2C not skew-symmetric at q = {q}: max |N + Nᵀ| = {skew_err}"
    );
}

/// The gravity and elastic forces are the gradients of the model's energies (central
/// differences), so the energy balance tests test the model and not just the integrator.
pub fn check_potential_gradients<P: Plant<f64, N, U>, const N: usize, const U: usize>(
    plant: &P,
    q: &SVector<f64, N>,
) {
    let h = 1e-6;
    let g = plant.gravity_forces(q);
    let k = plant.elastic_forces(q);
    for i in 0..N {
        let mut e = SVector::<f64, N>::zeros();
        e[i] = h;
        let dg = (plant.gravity_energy(&(q + e)) - plant.gravity_energy(&(q - e))) / (2.0 * h);
        let dk = (plant.elastic_energy(&(q + e)) - plant.elastic_energy(&(q - e))) / (2.0 * h);
        assert_close(
            &format!("∂U_g/∂q[{i}]"),
            g[i],
            dg,
            1e-6,
            1e-6 * (1.0 + g.norm()),
        );
        assert_close(
            &format!("∂U_e/∂q[{i}]"),
            k[i],
            dk,
            1e-6,
            1e-6 * (1.0 + k.norm()),
        );
    }
}

/// Runs `steps` RK4 steps of `dt` (each of `substeps` sub-steps) with zero input and returns
/// the total energy after each step.
pub fn energy_history<P: Plant<f64, N, U>, const N: usize, const U: usize>(
    plant: &P,
    start: State<f64, N>,
    dt: f64,
    steps: usize,
    substeps: usize,
) -> Vec<f64> {
    let u = SVector::<f64, U>::zeros();
    let mut s = start;
    let mut out = Vec::with_capacity(steps + 1);
    out.push(plant.total_energy(&s));
    for _ in 0..steps {
        s = integrate(plant, Method::Rk4, &s, &u, dt, substeps).expect("dynamics stayed regular");
        out.push(plant.total_energy(&s));
    }
    out
}

/// With damping and input off: total energy conserved to `rel` over `steps` steps of `dt`,
/// each integrated in `substeps` RK4 sub-steps (relative to the
/// largest of |E0| and the initial kinetic + elastic energy, so that a zero-crossing total
/// energy does not make the check vacuous or impossible).
pub fn check_energy_conserved<P: Plant<f64, N, U>, const N: usize, const U: usize>(
    plant: &P,
    start: State<f64, N>,
    dt: f64,
    steps: usize,
    rel: f64,
) {
    check_energy_conserved_substeps(plant, start, (dt, 1), steps, rel);
}

/// [`check_energy_conserved`] with each step of `dt` integrated in `substeps` RK4 sub-steps.
pub fn check_energy_conserved_substeps<P: Plant<f64, N, U>, const N: usize, const U: usize>(
    plant: &P,
    start: State<f64, N>,
    (dt, substeps): (f64, usize),
    steps: usize,
    rel: f64,
) {
    let e = energy_history(plant, start, dt, steps, substeps);
    let scale = e[0]
        .abs()
        .max(plant.kinetic_energy(&start.q, &start.qd) + plant.elastic_energy(&start.q))
        .max(1e-12);
    let drift = e.iter().map(|x| (x - e[0]).abs()).fold(0.0, f64::max) / scale;
    assert!(
        drift <= rel,
        "energy drift {drift:e} > {rel:e} (E0 = {})",
        e[0]
    );
}

/// With damping on and input off: energy never increases from one step to the next beyond
/// integration round-off (`tol` relative to the energy scale).
pub fn check_energy_dissipated<P: Plant<f64, N, U>, const N: usize, const U: usize>(
    plant: &P,
    start: State<f64, N>,
    dt: f64,
    steps: usize,
    tol: f64,
) {
    let e = energy_history(plant, start, dt, steps, 1);
    let scale = e[0]
        .abs()
        .max(plant.kinetic_energy(&start.q, &start.qd) + plant.elastic_energy(&start.q))
        .max(1e-12);
    for (i, w) in e.windows(2).enumerate() {
        assert!(
            w[1] - w[0] <= tol * scale,
            "energy rose at step {i}: {} -> {}",
            w[0],
            w[1]
        );
    }
    assert!(
        e[e.len() - 1] < e[0],
        "damping dissipated nothing: {} -> {}",
        e[0],
        e[e.len() - 1]
    );
}

/// The shipped scenarios whose closed loop runs away by design: the seed 002 inversion law
/// (eq. 37, unstable zero dynamics), the seed 004 rigid-model laws alone on the elastic
/// joints (Fig. 2, 5, 9), and the spin-up beam without stiffening above its first cantilever
/// frequency (the linear model's negative rotating-frame stiffness: exponential growth is its
/// answer, not an integration error; at 100 Hz the 3000 periods are the whole 30 s run). A
/// check over "every shipped loop" that needs a bounded run skips them and checks that they
/// do run away (`tests/substep_convergence.rs`).
pub const RUN_AWAY: &[&str] = &[
    "deluca_lanari_ulivi_inversion",
    "taghirad_khosravi_rigid_computed_torque",
    "taghirad_khosravi_rigid_pid",
    "taghirad_khosravi_two_link_rigid",
    "spin_up_unstiffened_4",
    "spin_up_unstiffened_6",
    "spin_up_unstiffened_10",
];
