//! Planar two-link elastic-joint arm in a vertical plane (seed 004 §6.2, eq. 69–71, after
//! Al-Ashoor et al.).
//!
//! Coordinates `q = (θ₁, θ₂, φ₁, φ₂)`: the two link angles, then the two motor angles
//! (gear-output side, `φᵢ = θᵢ` when joint `i` is undeflected), rad. Link angles are **absolute**:
//! each measured from the horizontal, counter-clockwise, gravity along −y — the convention the
//! paper's gravity terms `G₁ = (m₁l_c1 + m₂l₁) g cos θ₁`, `G₂ = m₂l_c2 g cos θ₂` (eq. 71) imply.
//! Relative angles are `θ₁` and `θ₂ − θ₁`. Inputs: the two motor torques.
//!
//! With `a₁₂ = m₂ l₁ l_c2`, `s = sin(θ₂ − θ₁)`, `c = cos(θ₂ − θ₁)`:
//!
//! ```text
//! D(θ) = [ m₁l_c1² + m₂l₁² + J_l1    a₁₂ c         ]      C q̇ = [ −a₁₂ s θ̇₂² ]
//!        [ a₁₂ c                     m₂l_c2² + J_l2 ]            [  a₁₂ s θ̇₁² ]
//! ```
//!
//! which is eq. 70–71 with their typo `φ₁ − θ₁` read as `θ₂ − θ₁` (see
//! `docs/models/elastic_joints.md`). Gravity energy `U_g = (m₁l_c1 + m₂l₁) g sin θ₁ +
//! m₂l_c2 g sin θ₂`, zero with both links horizontal.

use super::{ElasticJointRobot, JointParams, RigidLinks, PAPER_GRAVITY_M_S2};
use crate::fixed_cost;
use crate::validate::{non_negative, positive, Field};
use crate::ParamError;
use nalgebra::{Matrix2, RealField, SVector, Vector2};

/// Parameters of one planar link (seed 004 §6.2), SI units. Plain data; [`PlanarTwoLink::new`]
/// validates it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PlanarLinkParams<T> {
    /// Link mass `mᵢ`, kg; must be > 0.
    pub mass_kg: T,
    /// Joint-to-joint length `lᵢ`, m; must be > 0 (only `l₁` enters the dynamics).
    pub length_m: T,
    /// Distance `l_ci` from the link's joint to its centre of mass, m; must be > 0.
    pub com_distance_m: T,
    /// Moment of inertia `J_li` about the centre of mass (eq. 70 adds `mᵢ l_ci²` to it), kg·m²;
    /// must be > 0.
    pub inertia_kg_m2: T,
}

impl<T: RealField + Copy> PlanarLinkParams<T> {
    fn validated(self, index: usize) -> Result<Self, ParamError> {
        Ok(Self {
            mass_kg: positive(Field::at("links", index, "mass_kg"), self.mass_kg)?,
            length_m: positive(Field::at("links", index, "length_m"), self.length_m)?,
            com_distance_m: positive(
                Field::at("links", index, "com_distance_m"),
                self.com_distance_m,
            )?,
            inertia_kg_m2: positive(
                Field::at("links", index, "inertia_kg_m2"),
                self.inertia_kg_m2,
            )?,
        })
    }
}

/// The rigid part of a planar two-link arm in absolute link angles (seed 004 eq. 70–71,
/// corrected). The constant coefficients are computed once at construction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarTwoLink<T> {
    links: [PlanarLinkParams<T>; 2],
    gravity_m_s2: T,
    /// `m₁l_c1² + m₂l₁² + J_l1`.
    d11: T,
    /// `m₂l_c2² + J_l2`.
    d22: T,
    /// `m₂ l₁ l_c2`, amplitude of the coupling inertia.
    d12: T,
    /// `(m₁l_c1 + m₂l₁) g`.
    g1: T,
    /// `m₂l_c2 g`.
    g2: T,
}

impl<T: RealField + Copy> PlanarTwoLink<T> {
    /// Two links and gravity `g` (m/s², 0 for an arm moving in a horizontal plane).
    ///
    /// Errors name the link: `links[1].com_distance_m: must be > 0, got -0.5`; gravity must be
    /// finite and ≥ 0 (`gravity_m_s2`).
    pub fn new(links: [PlanarLinkParams<T>; 2], gravity_m_s2: T) -> Result<Self, ParamError> {
        let [first, second] = links;
        let first = first.validated(0)?;
        let second = second.validated(1)?;
        let gravity_m_s2 = non_negative(Field::top("gravity_m_s2"), gravity_m_s2)?;
        Ok(Self::from_valid([first, second], gravity_m_s2))
    }

    fn from_valid(links: [PlanarLinkParams<T>; 2], gravity_m_s2: T) -> Self {
        let [l1, l2] = links;
        Self {
            links,
            gravity_m_s2,
            d11: l1.mass_kg * l1.com_distance_m * l1.com_distance_m
                + l2.mass_kg * l1.length_m * l1.length_m
                + l1.inertia_kg_m2,
            d22: l2.mass_kg * l2.com_distance_m * l2.com_distance_m + l2.inertia_kg_m2,
            d12: l2.mass_kg * l1.length_m * l2.com_distance_m,
            g1: (l1.mass_kg * l1.com_distance_m + l2.mass_kg * l1.length_m) * gravity_m_s2,
            g2: l2.mass_kg * l2.com_distance_m * gravity_m_s2,
        }
    }

    /// The same arm with gravity switched off (motion in a horizontal plane).
    pub fn without_gravity(self) -> Self {
        Self::from_valid(self.links, T::zero())
    }

    /// The validated link parameters.
    pub fn link_params(&self) -> &[PlanarLinkParams<T>; 2] {
        &self.links
    }

    /// Gravity `g`, m/s².
    pub fn gravity_m_s2(&self) -> T {
        self.gravity_m_s2
    }

    fn mass(&self, cos_rel: T) -> Matrix2<T> {
        let off = self.d12 * cos_rel;
        Matrix2::new(self.d11, off, off, self.d22)
    }

    fn coriolis(&self, sin_rel: T, qd: &SVector<T, 2>) -> Vector2<T> {
        let amplitude = self.d12 * sin_rel;
        Vector2::new(-amplitude * qd.y * qd.y, amplitude * qd.x * qd.x)
    }

    fn gravity(&self, q: &SVector<T, 2>) -> Vector2<T> {
        Vector2::new(
            self.g1 * fixed_cost::cos(q.x),
            self.g2 * fixed_cost::cos(q.y),
        )
    }
}

impl<T: RealField + Copy> RigidLinks<T, 2> for PlanarTwoLink<T> {
    /// Eq. 70 with `cos(θ₂ − θ₁)` in the coupling term.
    fn link_mass_matrix(&self, q: &SVector<T, 2>) -> Matrix2<T> {
        self.mass(fixed_cost::cos(q.y - q.x))
    }

    /// `(C₂₁ θ̇₂², C₁₂ θ̇₁²)`, eq. 69 and 71 with `sin(θ₂ − θ₁)`.
    fn link_velocity_forces(&self, q: &SVector<T, 2>, qd: &SVector<T, 2>) -> Vector2<T> {
        self.coriolis(fixed_cost::sin(q.y - q.x), qd)
    }

    /// `(G₁, G₂)`, eq. 71.
    fn link_gravity_forces(&self, q: &SVector<T, 2>) -> Vector2<T> {
        self.gravity(q)
    }

    /// `(m₁l_c1 + m₂l₁) g sin θ₁ + m₂l_c2 g sin θ₂`.
    fn link_gravity_energy(&self, q: &SVector<T, 2>) -> T {
        self.g1 * fixed_cost::sin(q.x) + self.g2 * fixed_cost::sin(q.y)
    }

    /// `D`, `C q̇` and `g` from one `sin_cos` of each link angle: `D` and `C q̇` need the sine
    /// and cosine of `θ₂ − θ₁`, gravity the cosines of `θ₁` and `θ₂`, and the angle-difference
    /// identities give the former from the latter (two `sin_cos` calls instead of a `sin_cos`
    /// and two `cos`; the same values to round-off, ≈ 1 ulp of 1), by [`fixed_cost::sin_cos`].
    #[inline]
    fn link_mass_and_bias(
        &self,
        q: &SVector<T, 2>,
        qd: &SVector<T, 2>,
    ) -> (Matrix2<T>, Vector2<T>) {
        let (sin1, cos1) = fixed_cost::sin_cos(q.x);
        let (sin2, cos2) = fixed_cost::sin_cos(q.y);
        let sin_rel = sin2 * cos1 - cos2 * sin1;
        let cos_rel = cos2 * cos1 + sin2 * sin1;
        let gravity = Vector2::new(self.g1 * cos1, self.g2 * cos2);
        (self.mass(cos_rel), self.coriolis(sin_rel, qd) + gravity)
    }
}

/// The two-link elastic-joint arm of seed 004 §6.2: `q = (θ₁, θ₂, φ₁, φ₂)`, `u = (u₁, u₂)`.
pub type TwoLinkElasticJoint<T> = ElasticJointRobot<T, PlanarTwoLink<T>, 2, 4>;

impl<T: RealField + Copy> TwoLinkElasticJoint<T> {
    /// The numbers of seed 004 §6.2 (from Al-Ashoor et al.): `m₁ = m₂ = 1 kg`,
    /// `J_l1 = J_l2 = 1 kg·m²`, `l₁ = l₂ = 1 m`, `l_c1 = l_c2 = 0.5 m`, `k₁ = k₂ = 100 N·m/rad`,
    /// `N₁²J_m1 = N₂²J_m2 = 1 kg·m²`, `g = 9.8 m/s²`, no damping. Then `D₁₁ = 2.25`,
    /// `D₂₂ = 1.25`, `a₁₂ = 0.5`, `G = (14.7 cos θ₁, 4.9 cos θ₂)` as in eq. 72.
    pub fn paper() -> Self {
        let c = nalgebra::convert::<f64, T>;
        let link = PlanarLinkParams {
            mass_kg: c(1.0),
            length_m: c(1.0),
            com_distance_m: c(0.5),
            inertia_kg_m2: c(1.0),
        };
        let joint = JointParams::undamped(c(100.0), c(1.0));
        Self::from_valid(
            PlanarTwoLink::from_valid([link, link], c(PAPER_GRAVITY_M_S2)),
            [joint, joint],
        )
    }
}
