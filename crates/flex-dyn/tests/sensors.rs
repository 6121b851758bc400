//! Sensor models (`flex_dyn::sensors`): each link of the signal chain does exactly what its
//! documentation says — quantization to the encoder's step, bias, a delay of exactly one
//! sample, saturation, noise with the asked mean and σ (seeded, reproducible) — and the strain
//! gauge reads the closed-form curvature of the assumed modes.
// A test fails by panicking: the core crates' no-panic lints are for the library.
#![allow(clippy::unwrap_used)]

use flex_dyn::models::flexible_link::{FlexibleArmParams, TwoLinkFlexibleArm};
use flex_dyn::models::two_segment::TwoSegmentArm;
use flex_dyn::nalgebra::SVector;
use flex_dyn::random::SplitMix64;
use flex_dyn::sensors::{standard_normal, Channel, ChannelModel, SensorArray};
use flex_dyn::State;
use std::f64::consts::PI;

fn arm() -> TwoLinkFlexibleArm<f64> {
    TwoLinkFlexibleArm::new(FlexibleArmParams::de_luca_siciliano()).unwrap()
}

/// A state with every coordinate and rate set from `seed` (angles within ±π, δ within ±5 cm).
fn state(seed: u64) -> State<f64, 6> {
    let mut g = SplitMix64::new(seed);
    let q = SVector::<f64, 6>::from_fn(|k, _| {
        if k < 2 {
            PI * g.symmetric()
        } else {
            0.05 * g.symmetric()
        }
    });
    let qd = SVector::<f64, 6>::from_fn(|_, _| 3.0 * g.symmetric());
    State::new(q, qd)
}

#[test]
fn encoder_reads_the_nearest_count() {
    let counts = 1u32 << 16;
    let step = 2.0 * PI / f64::from(counts);
    let sensors = SensorArray::new([Channel::encoder(0, counts).unwrap()]).unwrap();
    let plant = arm();
    let mut s = sensors.initial_state(1);
    let mut worst: f64 = 0.0;
    for seed in 0..2000 {
        let x = state(seed);
        let y = sensors.read(&mut s, &plant, &x)[0];
        let n = y / step;
        assert!(
            (n - n.round()).abs() < 1e-9,
            "{y} is not a multiple of {step}"
        );
        assert_eq!(n.round(), (x.q[0] / step).round(), "not the nearest count");
        worst = worst.max((y - x.q[0]).abs());
    }
    assert!(
        worst <= step / 2.0 * (1.0 + 1e-12),
        "{worst} > q/2 = {}",
        step / 2.0
    );
    // Of 2000 uniform angles the worst error comes close to half a count.
    assert!(worst > 0.45 * step, "{worst}");
    // An angle exactly 3.4 counts reads 3 counts; 3.6 reads 4; −3.6 reads −4.
    for (x, expect) in [(3.4, 3.0), (3.6, 4.0), (-3.6, -4.0)] {
        let mut st = State::at_rest(SVector::zeros());
        st.q[0] = x * step;
        assert_eq!(sensors.read(&mut s, &plant, &st)[0], expect * step);
    }
    assert!(Channel::<f64, 6>::encoder(0, 0).is_err());
}

#[test]
fn bias_adds_exactly_and_tachometer_reads_the_rate() {
    let plant = arm();
    let sensors = SensorArray::new([
        Channel::tachometer(1).with_bias(0.25),
        Channel::new(flex_dyn::sensors::Quantity::Coordinate(4)).with_bias(-1e-3),
    ])
    .unwrap();
    let mut s = sensors.initial_state(2);
    for seed in 0..100 {
        let x = state(seed);
        let y = sensors.read(&mut s, &plant, &x);
        assert_eq!(y[0], x.qd[1] + 0.25);
        assert_eq!(y[1], x.q[4] + -1e-3);
    }
}

#[test]
fn delay_is_exactly_one_sample() {
    let plant = arm();
    let sensors = SensorArray::new([
        Channel::tachometer(0),
        Channel::tachometer(0).with_delay(),
        Channel::encoder(1, 4096).unwrap().with_delay(),
        Channel::encoder(1, 4096).unwrap(),
    ])
    .unwrap();
    let mut s = sensors.initial_state(3);
    let mut previous: Option<SVector<f64, 4>> = None;
    for seed in 0..200 {
        let y = sensors.read(&mut s, &plant, &state(seed));
        match previous {
            // No earlier reading: the first is repeated.
            None => {
                assert_eq!(y[1], y[0]);
                assert_eq!(y[2], y[3]);
            }
            Some(p) => {
                assert_eq!(y[1], p[0], "sample {seed}");
                assert_eq!(y[2], p[3], "sample {seed}");
                assert_ne!(y[1], y[0], "sample {seed}: the delayed channel reads now");
            }
        }
        previous = Some(y);
    }
}

#[test]
fn saturation_clips_to_the_limits_after_quantization() {
    let plant = arm();
    let sensors = SensorArray::new([Channel::tachometer(0)
        .with_quantum(0.3)
        .with_saturation(-1.0, 1.0)])
    .unwrap();
    let mut s = sensors.initial_state(4);
    let mut at_rest = State::at_rest(SVector::<f64, 6>::zeros());
    // (input, levels of 0.3 it rounds to, reading after the [−1, 1] clip)
    for (rate, expect) in [
        (5.0, 1.0),        // 17 levels = 5.1, clipped
        (-7.0, -1.0),      // −23 levels, clipped
        (1.2, 1.0),        // 4 levels = 1.2, clipped: 1.0 itself is no level
        (0.95, 3.0 * 0.3), // 3.17 → 3 levels
        (0.5, 2.0 * 0.3),  // 1.67 → 2 levels
        (-0.14, 0.0),      // −0.47 → 0
    ] {
        at_rest.qd[0] = rate;
        let y = sensors.read(&mut s, &plant, &at_rest)[0];
        assert_eq!(y, expect, "rate {rate}");
    }
    assert!(
        SensorArray::new([Channel::<f64, 6>::tachometer(0).with_saturation(1.0, 1.0)]).is_err()
    );
}

#[test]
fn noise_has_the_asked_mean_and_sigma_and_is_seeded() {
    let plant = arm();
    let (bias, sigma) = (0.02, 0.5);
    let sensors = SensorArray::new([
        Channel::tachometer(2).with_bias(bias).with_noise_std(sigma),
        Channel::tachometer(3).with_noise_std(sigma),
    ])
    .unwrap();
    let x = State::at_rest(SVector::<f64, 6>::zeros());
    let n = 200_000;
    let mut s = sensors.initial_state(42);
    let (mut sum, mut sum2, mut cross) = ([0.0; 2], [0.0; 2], 0.0);
    let mut beyond_3_sigma = 0usize;
    for _ in 0..n {
        let y = sensors.read(&mut s, &plant, &x);
        for k in 0..2 {
            let e = y[k] - if k == 0 { bias } else { 0.0 };
            sum[k] += e;
            sum2[k] += e * e;
            if e.abs() > 3.0 * sigma {
                beyond_3_sigma += 1;
            }
        }
        cross += (y[0] - bias) * y[1];
    }
    let nf = n as f64;
    for k in 0..2 {
        let mean = sum[k] / nf;
        let std = (sum2[k] / nf - mean * mean).sqrt();
        // 5 standard errors: σ/√n for the mean, σ/√(2n) for σ.
        assert!(
            mean.abs() < 5.0 * sigma / nf.sqrt(),
            "channel {k}: mean {mean}"
        );
        assert!(
            (std - sigma).abs() < 5.0 * sigma / (2.0 * nf).sqrt(),
            "channel {k}: σ {std}"
        );
    }
    // The channels are independent, and the tails are Gaussian: P(|n| > 3) = 0.0027.
    let corr = cross / nf / (sigma * sigma);
    assert!(corr.abs() < 5.0 / nf.sqrt(), "correlation {corr}");
    let tail = beyond_3_sigma as f64 / (2.0 * nf);
    assert!((tail - 0.0027).abs() < 0.0004, "tail {tail}");
    // Same seed, same stream; another seed, another stream.
    let (mut a, mut b, mut c) = (
        sensors.initial_state(7),
        sensors.initial_state(7),
        sensors.initial_state(8),
    );
    let ya = sensors.read(&mut a, &plant, &x);
    assert_eq!(ya, sensors.read(&mut b, &plant, &x));
    assert_ne!(ya, sensors.read(&mut c, &plant, &x));
    // The noise of a channel does not depend on the other channels' σ: one draw per channel
    // per sample, always.
    let quiet = SensorArray::new([
        Channel::tachometer(2),
        Channel::tachometer(3).with_noise_std(sigma),
    ])
    .unwrap();
    let (mut s1, mut s2) = (sensors.initial_state(9), quiet.initial_state(9));
    for _ in 0..10 {
        assert_eq!(
            sensors.read(&mut s1, &plant, &x)[1],
            quiet.read(&mut s2, &plant, &x)[1]
        );
    }
    // f32 draws are finite and of unit scale.
    let mut g = SplitMix64::new(5);
    let v: Vec<f32> = (0..1000).map(|_| standard_normal::<f32>(&mut g)).collect();
    assert!(v.iter().all(|x| x.is_finite() && x.abs() < 6.0));
}

#[test]
fn strain_gauge_reads_the_closed_form_curvature() {
    let plant = arm();
    let c = 1.5e-3;
    let points = [(0usize, 0.0), (0, 0.05), (0, 0.31), (1, 0.05), (1, 0.5)];
    let channels = points.map(|(link, x)| Channel::strain_gauge(&plant, link, x, c).unwrap());
    let sensors = SensorArray::new(channels).unwrap();
    let mut s = sensors.initial_state(0);
    for seed in 0..50 {
        let st = state(seed);
        let y = sensors.read(&mut s, &plant, &st);
        for (k, &(link, x)) in points.iter().enumerate() {
            // φ_j(x) = A (sin βx − sinh βx) + B (cos βx − cosh βx), so
            // φ_j''(x) = −β² (A (sin βx + sinh βx) + B (cos βx + cosh βx)).
            let md = &plant.modes()[link];
            let mut eps = 0.0;
            for j in 0..2 {
                let (b, a, bc) = (md.beta[j], md.coeff_sin[j], md.coeff_cos[j]);
                let bx = b * x;
                let curv = -b * b * (a * (bx.sin() + bx.sinh()) + bc * (bx.cos() + bx.cosh()));
                eps += c * curv * st.q[2 + 2 * link + j];
            }
            assert!(
                (y[k] - eps).abs() <= 1e-12 * eps.abs().max(1e-6),
                "link {link} x {x}: {} vs {eps}",
                y[k]
            );
        }
    }
    // Joint angles and rates do not strain a link.
    let mut st = state(1);
    for k in 2..6 {
        st.q[k] = 0.0;
    }
    assert!(sensors.read(&mut s, &plant, &st).iter().all(|e| *e == 0.0));
    // Construction errors name the field.
    for (link, x, c, field) in [
        (2, 0.1, 1e-3, "strain_gauge.link"),
        (0, 0.6, 1e-3, "strain_gauge.x_m"),
        (0, -0.1, 1e-3, "strain_gauge.x_m"),
        (0, 0.1, 0.0, "strain_gauge.half_thickness_m"),
    ] {
        let e = Channel::<f64, 6>::strain_gauge(&plant, link, x, c).unwrap_err();
        assert!(e.to_string().starts_with(field), "{e}");
    }
    let rigid = TwoSegmentArm::<f64>::paper();
    let e = Channel::<f64, 2>::strain_gauge(&rigid, 0, 0.1, 1e-3).unwrap_err();
    assert!(e.to_string().contains("flexible"), "{e}");
}

#[test]
fn camera_reads_the_tip_and_bad_channels_are_rejected() {
    let plant = arm();
    let sensors = SensorArray::new([Channel::tip_x(), Channel::tip_y()]).unwrap();
    let mut s = sensors.initial_state(0);
    for seed in 0..20 {
        let st = state(seed);
        let y = sensors.read(&mut s, &plant, &st);
        let tip = plant.tip_position(&st.q);
        assert_eq!((y[0], y[1]), (tip.x, tip.y));
    }
    let e = SensorArray::new([Channel::<f64, 6>::tachometer(6)]).unwrap_err();
    assert_eq!(
        e.to_string().split(':').next(),
        Some("channels[0].coordinate")
    );
    let bad = ChannelModel {
        noise_std: -1.0,
        ..ChannelModel::ideal()
    };
    let e = SensorArray::new([
        Channel::<f64, 6>::tachometer(0),
        Channel::tip_x().with_model(bad),
    ])
    .unwrap_err();
    assert!(e.to_string().starts_with("channels[1].noise_std"), "{e}");
}
