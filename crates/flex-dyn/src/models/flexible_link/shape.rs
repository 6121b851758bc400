//! The deflected centerline of each link (for drawing), from the model's own kinematics.
//!
//! A point at abscissa x of link i sits at `o_i + x e_i + w_i(x) n_i` (the module's kinetic
//! energy is that of exactly these points), with `w_i(x) = Σ_j φ_ij(x) δ_ij`, the frame
//! `(e_i, n_i)` turned by the link angle `α_i = a_iᵀ q` (the joint angles and the tip slopes of
//! the links before), and the origin `o_i` the deflected tip of link i−1.

use super::modal::{curvature, shape};
use super::{FlexibleLinkArm, LinkModes};
use crate::fixed_cost;
use crate::shape::{LinkShapes, TipMotion};
use nalgebra::{RealField, SVector, Vector2};

impl<T: RealField + Copy, const M: usize> LinkModes<T, M> {
    /// The normalized mode shapes φ_j(x) and their slopes φ'_j(x) (1/m) at abscissa `x_m` (m
    /// from the link's joint), j = 1 … M: `φ_j(x) = A_j (sin β_j x − sinh β_j x) + B_j (cos β_j x
    /// − cosh β_j x)`, the function whose integrals the dynamics uses. At `x_m = ℓ` they equal
    /// [`phi_tip`](Self::phi_tip) and [`dphi_tip`](Self::dphi_tip) to round-off.
    pub fn shapes_at(&self, x_m: T) -> ([T; M], [T; M]) {
        let mut phi = [T::zero(); M];
        let mut slope = [T::zero(); M];
        for j in 0..M {
            let (p, d) = shape(self.beta[j], self.coeff_sin[j], self.coeff_cos[j], x_m);
            phi[j] = p;
            slope[j] = d;
        }
        (phi, slope)
    }

    /// The curvatures φ''_j(x) (1/m²) of the normalized mode shapes at abscissa `x_m`: the
    /// bending moment of link deflection `w = Σ φ_j δ_j` is `EI Σ φ''_j δ_j`, and the surface
    /// strain at half-thickness `c` is `c Σ φ''_j δ_j`.
    pub fn curvatures_at(&self, x_m: T) -> [T; M] {
        let mut kappa = [T::zero(); M];
        for (j, k) in kappa.iter_mut().enumerate() {
            *k = curvature(self.beta[j], self.coeff_sin[j], self.coeff_cos[j], x_m);
        }
        kappa
    }
}

impl<T: RealField + Copy, const L: usize, const M: usize, const N: usize>
    FlexibleLinkArm<T, L, M, N>
{
    /// The deflection `w_i(x) = Σ_j φ_ij(x) δ_ij` (m) of link `link` at abscissa `x_m` (m from
    /// its joint), normal to the link's undeformed axis, at `q`. A `link` past the last reads
    /// the last.
    pub fn link_deflection(&self, q: &SVector<T, N>, link: usize, x_m: T) -> T {
        let i = link.min(L - 1);
        let (phi, _) = self.modes[i].shapes_at(x_m);
        let mut w = T::zero();
        for (j, p) in phi.iter().enumerate() {
            w += *p * q[Self::delta_index(i, j)];
        }
        w
    }

    /// The curvature `w_i''(x) = Σ_j φ''_ij(x) δ_ij` (1/m) of link `link` at abscissa `x_m` at
    /// `q` (linear in δ: the small-deflection curvature the assumed modes carry). A `link` past
    /// the last reads the last.
    pub fn link_curvature(&self, q: &SVector<T, N>, link: usize, x_m: T) -> T {
        let i = link.min(L - 1);
        let kappa = self.modes[i].curvatures_at(x_m);
        let mut w = T::zero();
        for (j, k) in kappa.iter().enumerate() {
            w += *k * q[Self::delta_index(i, j)];
        }
        w
    }

    /// The point (m, base frame) of link `link` at abscissa `x_m` (m from its joint along its
    /// undeformed axis) at `q`: `o_i + x e_i + w_i(x) n_i`, mounted on the deflected tip of the
    /// link before it and turned by its tip slope, exactly as
    /// [`tip_kinematics`](Self::tip_kinematics) places the tip: the point of the last link at
    /// `x_m = ℓ` is [`tip_position`](Self::tip_position), bit for bit (the stored φ(ℓ) is used
    /// there). With every δ = 0 the links are straight. A `link` past the last reads the last.
    pub fn link_centerline(&self, q: &SVector<T, N>, link: usize, x_m: T) -> Vector2<T> {
        let i = link.min(L - 1);
        let mut position = Vector2::<T>::zeros();
        for k in 0..=i {
            let alpha = self.angle_rows[k].dot(q);
            let (s, c) = fixed_cost::sin_cos(alpha);
            let e = Vector2::new(c, s);
            let n = Vector2::new(-s, c);
            let md = &self.modes[k];
            let len = self.params.links[k].length_m;
            let base = Self::delta_index(k, 0);
            // The links before: their whole length, their tip deflection (as `tip_kinematics`
            // sums them, term by term); this link: up to x.
            let (x, phi) = if k < i || x_m == len {
                (len, md.phi_tip)
            } else {
                (x_m, md.shapes_at(x_m).0)
            };
            position += e * x;
            for j in 0..M {
                position += n * (phi[j] * q[base + j]);
            }
        }
        position
    }
}

impl<T: RealField + Copy, const L: usize, const M: usize, const N: usize> LinkShapes<T, N>
    for FlexibleLinkArm<T, L, M, N>
{
    const LINKS: usize = L;

    fn link_length(&self, link: usize) -> T {
        self.params.links[link.min(L - 1)].length_m
    }

    /// [`FlexibleLinkArm::link_centerline`].
    fn link_point(&self, q: &SVector<T, N>, link: usize, x_m: T) -> Vector2<T> {
        self.link_centerline(q, link, x_m)
    }

    /// [`FlexibleLinkArm::link_curvature`].
    fn link_curvature(&self, q: &SVector<T, N>, link: usize, x_m: T) -> T {
        FlexibleLinkArm::link_curvature(self, q, link, x_m)
    }

    fn flexural_rigidity(&self, link: usize) -> Option<T> {
        Some(self.params.links[link.min(L - 1)].flexural_rigidity_nm2)
    }

    /// The tip point `p = h(q)` of [`tip_kinematics`](FlexibleLinkArm::tip_kinematics) and
    /// its derivatives `ṗ = J q̇`, `p̈ = J q̈ + J̇ q̇` (the velocity product of
    /// `tip_kinematics`: the centripetal `−α̇² (ℓ e + φδ n)` and Coriolis `−2 α̇ φδ̇ e` terms of
    /// every link); the frame turned by the last link's tip slope, `ψ = α_L + Σⱼ φ'_Lj(ℓ)
    /// δ_Lj`, the angle the model gives the payload's rotary inertia (the small-deflection
    /// slope, as the next link would be mounted), so `ψ̇ = a_ψ · q̇` with the same row.
    fn tip_motion(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        qdd: &SVector<T, N>,
    ) -> Option<TipMotion<T>> {
        let k = self.tip_kinematics(q, qd);
        let last = L - 1;
        let mut row = self.angle_rows[last];
        for j in 0..M {
            row[Self::delta_index(last, j)] = self.modes[last].dphi_tip[j];
        }
        Some(TipMotion {
            position: k.position,
            velocity: k.jacobian * qd,
            acceleration: k.jacobian * qdd + k.velocity_product,
            angle: row.dot(q),
            angular_rate: row.dot(qd),
        })
    }

    /// `(0, −g₀)`: the model's gravity acts along −y (its potential is zero with every link
    /// horizontal).
    fn gravity_acceleration(&self) -> Vector2<T> {
        Vector2::new(T::zero(), -self.params.gravity_m_s2)
    }
}
