//! The closed-form step-path solves of the small plants: `flex_dyn::plant::solve_spd` (closed form
//! for N ≤ 2, in-place LDLᵀ above) against nalgebra's Cholesky, its errors on non-positive pivots,
//! the two-segment arm's Cramer solve against the generic path, and the integrator's RK4 against
//! the textbook tableau evaluated separately (bit for bit).

mod common;

use common::{assert_close, Sampler};
use flex_dyn::models::elastic_joint::SingleLinkElasticJoint;
use flex_dyn::models::two_segment::{TwoSegmentArm, TwoSegmentParams};
use flex_dyn::nalgebra::{Cholesky, SMatrix, SVector, Vector1, Vector2};
use flex_dyn::plant::{solve_spd, solve_spd2};
use flex_dyn::{integrate, DynamicsError, Method, Plant, State};

/// A random SPD matrix `A Aᵀ + εI` with condition number up to ≈ 1e3.
fn random_spd<const N: usize>(rng: &mut Sampler) -> SMatrix<f64, N, N> {
    let a = SMatrix::<f64, N, N>::from_fn(|_, _| rng.uniform(-1.0, 1.0));
    a * a.transpose() + SMatrix::identity() * 1e-2
}

fn check_against_cholesky<const N: usize>(seed: u64) {
    let mut rng = Sampler::new(seed);
    for _ in 0..200 {
        let m = random_spd::<N>(&mut rng);
        let b: SVector<f64, N> = rng.vector(&[3.0; N]);
        let expected = Cholesky::new(m).expect("SPD").solve(&b);
        let x = solve_spd(&m, &b).expect("SPD");
        // Both are backward stable: compare with the condition number in the tolerance.
        let cond = m.norm() * m.try_inverse().expect("regular").norm();
        for i in 0..N {
            assert_close(
                &format!("x[{i}]"),
                x[i],
                expected[i],
                1e-14 * cond,
                expected.norm(),
            );
        }
    }
}

#[test]
fn closed_forms_match_cholesky() {
    check_against_cholesky::<1>(1);
    check_against_cholesky::<2>(2);
    check_against_cholesky::<3>(3);
}

#[test]
fn non_positive_pivots_are_errors_as_with_cholesky() {
    let err = Some(DynamicsError::MassMatrixNotPositiveDefinite);
    let b1 = Vector1::new(1.0);
    for m11 in [0.0, -1.0, f64::NAN] {
        assert_eq!(solve_spd(&SMatrix::<f64, 1, 1>::new(m11), &b1).err(), err);
    }
    let b2 = Vector2::new(1.0, 2.0);
    for m in [
        SMatrix::<f64, 2, 2>::new(0.0, 0.0, 0.0, 1.0), // first pivot 0
        SMatrix::<f64, 2, 2>::new(-1.0, 0.0, 0.0, 1.0), // first pivot < 0
        SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 1.0), // indefinite: second pivot < 0
        SMatrix::<f64, 2, 2>::new(1.0, 1.0, 1.0, 1.0), // singular: second pivot 0
        SMatrix::<f64, 2, 2>::new(1.0, f64::NAN, f64::NAN, 1.0),
    ] {
        assert!(Cholesky::new(m).is_none(), "{m}");
        assert_eq!(solve_spd(&m, &b2).err(), err, "{m}");
    }
    assert_eq!(solve_spd2(1.0, 0.0, 1.0, f64::NAN, 1.0, 1.0).err(), err);
    let indefinite3 = SMatrix::<f64, 3, 3>::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0);
    assert_eq!(solve_spd(&indefinite3, &SVector::zeros()).err(), err);
}

#[test]
fn two_segment_cramer_solve_matches_the_generic_cholesky_path() {
    let vertical = TwoSegmentArm::new(TwoSegmentParams {
        gravity_m_s2: 9.81,
        ..TwoSegmentParams::paper()
    })
    .expect("valid");
    let mut rng = Sampler::new(0x5EED);
    for arm in [TwoSegmentArm::<f64>::paper(), vertical] {
        for _ in 0..200 {
            let q: SVector<f64, 2> = rng.vector(&[3.0, 3.0]);
            let qd: SVector<f64, 2> = rng.vector(&[4.0, 6.0]);
            let u: SVector<f64, 1> = rng.vector(&[2.0]);
            let (m, bias) = arm.mass_and_bias(&q, &qd);
            let full = Cholesky::new(m)
                .expect("SPD")
                .solve(&(arm.input_map(&q) * u - bias));
            let fast = arm.forward_dynamics(&q, &qd, &u).expect("SPD");
            for i in 0..2 {
                assert_close(&format!("q̈[{i}]"), fast[i], full[i], 1e-13, 1.0);
            }
        }
    }
    // A non-finite deflection is still reported, as the Cholesky path did.
    let arm = TwoSegmentArm::<f64>::paper();
    let nan = Vector2::new(0.0, f64::NAN);
    assert_eq!(
        arm.forward_dynamics(&nan, &Vector2::zeros(), &Vector1::zeros()),
        Err(DynamicsError::MassMatrixNotPositiveDefinite)
    );
}

/// The textbook RK4 sub-step, written independently of `flex_dyn::integrate`.
fn textbook_rk4<P: Plant<f64, 2, 1>>(
    plant: &P,
    s: &State<f64, 2>,
    u: &Vector1<f64>,
    h: f64,
) -> State<f64, 2> {
    let f = |q: &Vector2<f64>, v: &Vector2<f64>| plant.forward_dynamics(q, v, u).expect("SPD");
    let (q, v) = (s.q, s.qd);
    let a1 = f(&q, &v);
    let (q2, v2) = (q + v * (h * 0.5), v + a1 * (h * 0.5));
    let a2 = f(&q2, &v2);
    let (q3, v3) = (q + v2 * (h * 0.5), v + a2 * (h * 0.5));
    let a3 = f(&q3, &v3);
    let (q4, v4) = (q + v3 * h, v + a3 * h);
    let a4 = f(&q4, &v4);
    State::new(
        q + (v + v2 * 2.0 + v3 * 2.0 + v4) * (h / 6.0),
        v + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (h / 6.0),
    )
}

#[test]
fn rk4_is_the_textbook_tableau_bit_for_bit() {
    let plant = SingleLinkElasticJoint::<f64>::nominal();
    let arm = TwoSegmentArm::<f64>::paper();
    let mut rng = Sampler::new(77);
    for _ in 0..50 {
        let s = State::new(rng.vector(&[1.0, 1.0]), rng.vector(&[2.0, 2.0]));
        let u: Vector1<f64> = rng.vector(&[3.0]);
        let mut expected = s;
        let mut expected_arm = s;
        for _ in 0..8 {
            expected = textbook_rk4(&plant, &expected, &u, 1e-3 / 8.0);
            expected_arm = textbook_rk4(&arm, &expected_arm, &u, 1e-3 / 8.0);
        }
        assert_eq!(
            integrate(&plant, Method::Rk4, &s, &u, 1e-3, 8),
            Ok(expected)
        );
        assert_eq!(
            integrate(&arm, Method::Rk4, &s, &u, 1e-3, 8),
            Ok(expected_arm)
        );
    }
}
