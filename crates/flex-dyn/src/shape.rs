//! The planar shape of a plant's links: what a viewer draws.
//!
//! Every shipped model moves in a plane. [`LinkShapes`] gives, at a configuration `q`, the
//! centerline of each link as a curve in the base frame, computed from the same kinematics the
//! model's dynamics uses: for the flexible-link arm the deflected beam of the assumed modes,
//! mounted on the deflected tip of the link before it; for the two-segment arm its two rigid
//! segments; for the elastic-joint robots their rigid links, with the motor angles as markers.
//!
//! The flexible-link arm's implementation sits with the model
//! (`models/flexible_link/shape.rs`, [`FlexibleLinkArm::link_centerline`]); the rigid models'
//! are here, on their public kinematics. No allocation, no panic; not meant for the step path
//! (the mode shapes are evaluated with the scalar's own `sin` and `sinh`).
//!
//! [`FlexibleLinkArm::link_centerline`]: crate::models::flexible_link::FlexibleLinkArm::link_centerline

use crate::fixed_cost;
use crate::friction::WithFriction;
use crate::models::elastic_joint::{SingleLinkElasticJoint, TwoLinkElasticJoint};
use crate::models::two_segment::TwoSegmentArm;
use nalgebra::{RealField, SVector, Vector2};

/// The links of a planar arm as curves in the base frame (m), at a configuration `q` of its
/// `N` generalized coordinates.
///
/// Link `i` is parametrized by its abscissa `x ∈ [0, link_length(i)]` along its undeformed
/// axis, from its joint (`x = 0`) to its tip. The point of the last link at its length is the
/// real tip of the model (`tip_position` of each model).
pub trait LinkShapes<T: RealField + Copy, const N: usize> {
    /// How many links are drawn, from the base outwards.
    const LINKS: usize;

    /// Length (m) of link `link` along its undeformed axis. A `link` past the last reads the
    /// last.
    fn link_length(&self, link: usize) -> T;

    /// The point of link `link` at abscissa `x_m` (m from its joint along its undeformed
    /// axis), in the base frame (m), at `q`. A `link` past the last reads the last.
    fn link_point(&self, q: &SVector<T, N>, link: usize, x_m: T) -> Vector2<T>;

    /// Where the motor of joint `link` points, as an angle in the plane (rad, from the base
    /// frame's x axis, counter-clockwise): the direction link `link` would have if its joint
    /// were rigid. `None` for plants whose motors turn with their links (no separate motor
    /// coordinate), which is the default.
    fn motor_direction(&self, _q: &SVector<T, N>, _link: usize) -> Option<T> {
        None
    }

    /// Curvature (1/m) of link `link`'s centerline at abscissa `x_m`, at `q`: what a strain
    /// gauge there reads, divided by its distance from the neutral axis. Zero for rigid links
    /// (the default).
    fn link_curvature(&self, _q: &SVector<T, N>, _link: usize, _x_m: T) -> T {
        T::zero()
    }

    /// Flexural rigidity EI (N m²) of link `link` (bending moment = EI · curvature); `None`
    /// for rigid links (the default).
    fn flexural_rigidity(&self, _link: usize) -> Option<T> {
        None
    }

    /// The motion of the tip frame of the last link at `(q, q̇, q̈)` (second-order kinematics:
    /// what a tip accelerometer reads, `crate::sensors`); `None` for plants that do not
    /// provide it, which is the default.
    fn tip_motion(
        &self,
        _q: &SVector<T, N>,
        _qd: &SVector<T, N>,
        _qdd: &SVector<T, N>,
    ) -> Option<TipMotion<T>> {
        None
    }

    /// The acceleration of gravity in the base frame (m/s²), as the plant's dynamics applies
    /// it: what an accelerometer at rest reads the opposite of. Zero by default (plants that
    /// give [`tip_motion`](Self::tip_motion) give theirs).
    fn gravity_acceleration(&self) -> Vector2<T> {
        Vector2::zeros()
    }
}

/// The motion of the frame carried by the tip of the last link: its origin is the tip point
/// `p` (the point of the last link at its length), its x axis the tangent of the link's
/// centerline there, at the angle `angle` from the base frame's x axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TipMotion<T> {
    /// Tip position p (m, base frame).
    pub position: Vector2<T>,
    /// ṗ (m/s, base frame).
    pub velocity: Vector2<T>,
    /// p̈ (m/s², base frame): the inertial acceleration of the tip point.
    pub acceleration: Vector2<T>,
    /// Angle ψ of the centerline's tangent at the tip (rad, counter-clockwise from the base x
    /// axis).
    pub angle: T,
    /// ψ̇ (rad/s).
    pub angular_rate: T,
}

/// `LinkShapes` for a wrapper that changes the dynamics but not the geometry: every method is
/// the wrapped plant's (`self.plant()`).
macro_rules! link_shapes_of_the_wrapped_plant {
    ($wrapper:ty, $($generics:tt)*) => {
        impl<$($generics)*> LinkShapes<T, N> for $wrapper
        where
            T: RealField + Copy,
            P: LinkShapes<T, N>,
        {
            const LINKS: usize = P::LINKS;

            fn link_length(&self, link: usize) -> T {
                self.plant().link_length(link)
            }

            fn link_point(&self, q: &SVector<T, N>, link: usize, x_m: T) -> Vector2<T> {
                self.plant().link_point(q, link, x_m)
            }

            fn link_curvature(&self, q: &SVector<T, N>, link: usize, x_m: T) -> T {
                self.plant().link_curvature(q, link, x_m)
            }

            fn flexural_rigidity(&self, link: usize) -> Option<T> {
                self.plant().flexural_rigidity(link)
            }

            fn motor_direction(&self, q: &SVector<T, N>, link: usize) -> Option<T> {
                self.plant().motor_direction(q, link)
            }

            fn tip_motion(
                &self,
                q: &SVector<T, N>,
                qd: &SVector<T, N>,
                qdd: &SVector<T, N>,
            ) -> Option<TipMotion<T>> {
                self.plant().tip_motion(q, qd, qdd)
            }

            fn gravity_acceleration(&self) -> Vector2<T> {
                self.plant().gravity_acceleration()
            }
        }
    };
}

// Friction adds forces, not geometry.
link_shapes_of_the_wrapped_plant!(WithFriction<T, P, N>, T, P, const N: usize);
// Prescribing the joints' motion changes the dynamics, not the geometry.
link_shapes_of_the_wrapped_plant!(crate::prescribed::PrescribedJoints<P>, T, P, const N: usize);

/// The two rigid segments of ℓ/2 each: the first along θ, the second along θ + δ from the
/// first's end; the end of the second is [`TwoSegmentArm::tip_position`], bit for bit.
impl<T: RealField + Copy> LinkShapes<T, 2> for TwoSegmentArm<T> {
    const LINKS: usize = 2;

    fn link_length(&self, _link: usize) -> T {
        self.params().length_m * nalgebra::convert::<f64, T>(0.5)
    }

    fn link_point(&self, q: &SVector<T, 2>, link: usize, x_m: T) -> Vector2<T> {
        let half = self.link_length(0);
        let (sin_th, cos_th) = fixed_cost::sin_cos(q.x);
        if link == 0 {
            return Vector2::new(x_m * cos_th, x_m * sin_th);
        }
        let (sin_phi, cos_phi) = fixed_cost::sin_cos(q.x + q.y);
        if x_m == half {
            // The tip as `tip_position` writes it.
            return Vector2::new(half * (cos_th + cos_phi), half * (sin_th + sin_phi));
        }
        Vector2::new(half * cos_th + x_m * cos_phi, half * sin_th + x_m * sin_phi)
    }
}

/// The pendulum link of `2L` (seed 004 Table 1: the centre of mass at mid-length), hanging
/// along −y at `q₁ = 0` and swinging counter-clockwise for `q₁ > 0`; the motor marker at the
/// motor angle `q₂`, measured the same way.
impl<T: RealField + Copy> LinkShapes<T, 2> for SingleLinkElasticJoint<T> {
    const LINKS: usize = 1;

    fn link_length(&self, _link: usize) -> T {
        self.links().com_distance_m() * nalgebra::convert::<f64, T>(2.0)
    }

    fn link_point(&self, q: &SVector<T, 2>, _link: usize, x_m: T) -> Vector2<T> {
        let (s, c) = fixed_cost::sin_cos(q.x);
        Vector2::new(x_m * s, -(x_m * c))
    }

    fn motor_direction(&self, q: &SVector<T, 2>, _link: usize) -> Option<T> {
        Some(q.y - T::frac_pi_2())
    }
}

/// The two rigid links in absolute angles from the horizontal (seed 004 §6.2): link 1 from the
/// base along θ₁, link 2 from its end along θ₂; the motor markers at the absolute motor angles
/// φ₁, φ₂.
impl<T: RealField + Copy> LinkShapes<T, 4> for TwoLinkElasticJoint<T> {
    const LINKS: usize = 2;

    fn link_length(&self, link: usize) -> T {
        self.links().link_params()[link.min(1)].length_m
    }

    fn link_point(&self, q: &SVector<T, 4>, link: usize, x_m: T) -> Vector2<T> {
        let (s1, c1) = fixed_cost::sin_cos(q[0]);
        if link == 0 {
            return Vector2::new(x_m * c1, x_m * s1);
        }
        let l1 = self.link_length(0);
        let (s2, c2) = fixed_cost::sin_cos(q[1]);
        Vector2::new(l1 * c1 + x_m * c2, l1 * s1 + x_m * s2)
    }

    fn motor_direction(&self, q: &SVector<T, 4>, link: usize) -> Option<T> {
        Some(q[2 + link.min(1)])
    }
}
