//! What a real arm measures, channel by channel: encoders, tachometers, strain gauges, a
//! tip accelerometer and a tip camera, each read through the same signal chain of bias, additive Gaussian noise,
//! quantization, saturation and an optional one-sample delay.
//!
//! A [`Channel`] is one scalar reading: *what* it measures ([`Quantity`], evaluated on the
//! plant's own kinematics) and *how* ([`ChannelModel`]). [`SensorArray`] holds `Y` channels;
//! its mutable part, [`SensorArrayState`] (the seeded generator and the held samples of the
//! delayed channels), sits behind `&mut` apart from the configuration, as every law's state
//! does. Reading is constant work: every channel draws one normal number every sample,
//! whatever its σ (so channel k's noise at sample n does not depend on the other channels'
//! settings), and no branch depends on the state.
//!
//! The signal chain of one channel at sample k, from the ideal value `x_k`:
//!
//! ```text
//! r_k = sat( q · round((x_k + b + σ n_k) / q) )      n_k ~ N(0, 1), q = 0: no quantization
//! y_k = r_k                                           (no delay)
//! y_k = r_{k−1},  y_0 = r_0                           (one-sample delay)
//! ```
//!
//! Quantization rounds to the nearest level (a mid-tread quantizer: error within ±q/2, zero
//! mean for a signal that moves across levels); saturation comes after it, so a reading never
//! leaves `[min, max]`. The delayed channel models a reading that is latched at one sample and
//! delivered at the next (a serial ADC, a camera frame): at the first sample there is no earlier
//! reading, and the first one is repeated.
//!
//! The measured quantities:
//! - **encoder** on coordinate i: the angle q_i (rad), quantized to `2π / counts_per_rev`;
//! - **tachometer** on coordinate i: the rate q̇_i (rad/s) — motor or link rate, whichever
//!   coordinate it is;
//! - **strain gauge** on link i at abscissa x (m from the joint), half-thickness c (m): the
//!   surface strain `ε = c Σⱼ φᵢⱼ''(x) δᵢⱼ` (De Luca–Siciliano 1993, seed 001: the curvature of
//!   the assumed modes, [`LinkShapes::link_curvature`]). That curvature is linear in q on
//!   every model (the small-deflection curvature of the assumed modes; zero on rigid links),
//!   so the gauge is stored as the row `c ∂κ/∂q` evaluated once at construction and read as one
//!   dot product;
//! - **tip camera**: the tip position's x or y (m) in the base frame
//!   ([`LinkShapes::link_point`] at the last link's length);
//! - **tip accelerometer**, one axis of a body-fixed accelerometer at the tip of the last link
//!   (m/s², below).
//!
//! ## The tip accelerometer
//!
//! The sensor sits at the tip point `p(q)` (the last link's point at its length) with its axes
//! turned by the angle ψ of the centerline's tangent there ([`TipMotion`]). Rigid plus
//! elastic: `p` carries every link's deflection and the frames the links before turn it by, so
//! with `J = ∂p/∂q`
//!
//! ```text
//! ṗ = J q̇,     p̈ = J q̈ + J̇ q̇                      (J̇ q̇: centripetal and Coriolis terms)
//! f = p̈ − g                                        (specific force; g the plant's gravity)
//! x_b = (cos ψ, sin ψ),   y_b = (−sin ψ, cos ψ)     (the tip tangent and its normal)
//! normal     = x_b · f                             (along the beam at the tip, outward)
//! tangential = y_b · f                             (across the beam: the tip's path in a
//!                                                    rigid rotation, counter-clockwise > 0)
//! ```
//!
//! The names are those of the tip's path in a rigid rotation about the joint: the tangential
//! axis is the direction a rigid link's tip moves (a link of length L spinning up at α reads
//! `α L`), the normal axis points along the beam away from the joint, so the centripetal
//! acceleration of a link turning at ω reads `−ω² L`. **Gravity is included**, as a real MEMS
//! accelerometer measures specific force: at rest the reading is `−g` on the axes (a
//! horizontal link at rest under g₀ along −y reads `tangential = +g₀`, `normal = 0`). The
//! frame's rotation enters through the axes only: `p̈` is the inertial acceleration of the
//! tip point (the accelerometer sits on it, no lever arm), projected on the rotating axes.
//!
//! The reading depends on q̈, that is on the applied torque: [`Channel::ideal_at`] and
//! [`SensorArray::read_at`] take q̈ beside the state (the caller's forward dynamics), and
//! [`Channel::ideal`] / [`SensorArray::read`] read with q̈ = 0 (exact for every other
//! channel). The kinematics is the plant's own [`LinkShapes::tip_motion`]; the work is one
//! `tip_motion`, one sine and one cosine per accelerometer channel, the same every sample.
//!
//! The generator is the project's one [`SplitMix64`]; the normal numbers come from
//! [`standard_normal`] (Box–Muller, two uniforms per number, no rejection loop).

use crate::fixed_cost;
use crate::random::SplitMix64;
use crate::shape::{LinkShapes, TipMotion};
use crate::validate::{finite, positive, Field};
use crate::{ParamError, State};
use nalgebra::{RealField, SVector, Vector2};

fn cst<T: RealField + Copy>(x: f64) -> T {
    nalgebra::convert::<f64, T>(x)
}

/// A standard normal number from two uniforms of `rng`: Box–Muller's `√(−2 ln u₁) cos 2πu₂`
/// with `u₁ ∈ (0, 1]` (no logarithm of zero) and `u₂ ∈ [0, 1)`. Always two draws, one
/// logarithm, one square root and one cosine: constant work, no rejection loop (the polar
/// method's loop is what this avoids). The sine branch of the pair is not kept: a cached spare
/// would make every other call cheaper and the stream depend on the call's parity.
pub fn standard_normal<T: RealField + Copy>(rng: &mut SplitMix64) -> T {
    let u1 = cst::<T>(rng.unit_f64_nonzero());
    let u2 = cst::<T>(rng.unit_f64());
    let radius = (cst::<T>(-2.0) * u1.ln()).sqrt();
    radius * (T::two_pi() * u2).cos()
}

/// How one channel turns the ideal value into a reading (module docs): bias, noise,
/// quantization, saturation, delay. [`ChannelModel::ideal`] is the identity.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ChannelModel<T> {
    /// Constant offset added to the ideal value (the channel's unit).
    pub bias: T,
    /// Standard deviation σ of the additive white Gaussian noise (the channel's unit).
    pub noise_std: T,
    /// Quantization step q (0: none): the reading is a multiple of it.
    pub quantum: T,
    /// Lower saturation limit (−∞: none).
    pub min: T,
    /// Upper saturation limit (+∞: none).
    pub max: T,
    /// Whether the reading arrives one sample late.
    pub delayed: bool,
}

impl<T: RealField + Copy> ChannelModel<T> {
    /// The ideal channel: no bias, noise, quantization, saturation or delay.
    pub fn ideal() -> Self {
        Self {
            bias: T::zero(),
            noise_std: T::zero(),
            quantum: T::zero(),
            min: -T::max_value().unwrap_or_else(T::one),
            max: T::max_value().unwrap_or_else(T::one),
            delayed: false,
        }
    }

    /// Checks the fields: finite bias, σ ≥ 0, q ≥ 0, min < max (limits may be infinite).
    ///
    /// # Errors
    /// The first bad field, in the group `channels[index]`.
    pub fn validate(&self, index: usize) -> Result<(), ParamError> {
        let at = |name| Field::at("channels", index, name);
        finite(at("bias"), self.bias)?;
        finite(at("noise_std"), self.noise_std)?;
        if self.noise_std < T::zero() {
            return Err(at("noise_std").error("must be >= 0", self.noise_std));
        }
        finite(at("quantum"), self.quantum)?;
        if self.quantum < T::zero() {
            return Err(at("quantum").error("must be >= 0 (0: no quantization)", self.quantum));
        }
        // NaN is not less than anything.
        if self.min.partial_cmp(&self.max) != Some(core::cmp::Ordering::Less) {
            return Err(at("max").error("must be > min", self.max));
        }
        Ok(())
    }

    /// The reading of the ideal value `x` with the standard normal number `n` (no delay).
    #[inline]
    pub fn shape(&self, x: T, n: T) -> T {
        let mut r = x + self.bias + self.noise_std * n;
        if self.quantum > T::zero() {
            r = self.quantum * (r / self.quantum).round();
        }
        r.clamp(self.min, self.max)
    }
}

/// What a channel measures (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity<T: RealField + Copy, const N: usize> {
    /// Coordinate `q[i]` (an encoder: rad; or any coordinate).
    Coordinate(usize),
    /// Rate `q̇[i]` (a tachometer: rad/s).
    Rate(usize),
    /// `row · q`: a reading linear in the coordinates (a strain gauge: `c ∂κ/∂q`).
    Linear(SVector<T, N>),
    /// Tip x in the base frame (m).
    TipX,
    /// Tip y in the base frame (m).
    TipY,
    /// One axis of the tip accelerometer: the specific force `p̈ − g` (m/s²) on that axis
    /// (module docs), with `gravity` the plant's acceleration of gravity (base frame, m/s²).
    TipAcceleration {
        /// Which axis.
        axis: AccelerometerAxis,
        /// g (m/s², base frame), taken from the plant at construction.
        gravity: Vector2<T>,
    },
}

/// An axis of the tip accelerometer (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum AccelerometerAxis {
    /// Across the beam at the tip (the tip tangent turned by +90°): a rigid link's `α L`.
    Tangential,
    /// Along the beam at the tip, outward: a rigid link's centripetal `−ω² L`.
    Normal,
}

impl<T: RealField + Copy, const N: usize> Quantity<T, N> {
    /// Whether the quantity depends on q̈ (the accelerometer's): then the reading needs
    /// [`Channel::ideal_at`] with the plant's acceleration.
    pub fn reads_acceleration(&self) -> bool {
        matches!(self, Self::TipAcceleration { .. })
    }
}

/// One scalar sensor reading: what it measures and its signal chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Channel<T: RealField + Copy, const N: usize> {
    /// What it measures.
    pub quantity: Quantity<T, N>,
    /// Bias, noise, quantization, saturation, delay.
    pub model: ChannelModel<T>,
}

impl<T: RealField + Copy, const N: usize> Channel<T, N> {
    /// An ideal channel reading `quantity`.
    pub fn new(quantity: Quantity<T, N>) -> Self {
        Self {
            quantity,
            model: ChannelModel::ideal(),
        }
    }

    /// An encoder on coordinate `coordinate` with `counts_per_rev` counts per revolution: the
    /// angle quantized to `2π / counts_per_rev` rad.
    ///
    /// # Errors
    /// `encoder.counts_per_rev` when zero.
    pub fn encoder(coordinate: usize, counts_per_rev: u32) -> Result<Self, ParamError> {
        if counts_per_rev == 0 {
            return Err(in_group("encoder", "counts_per_rev").error("must be > 0", T::zero()));
        }
        let mut ch = Self::new(Quantity::Coordinate(coordinate));
        ch.model.quantum = T::two_pi() / cst::<T>(f64::from(counts_per_rev));
        Ok(ch)
    }

    /// A tachometer on coordinate `coordinate`: its rate (rad/s), ideal.
    pub fn tachometer(coordinate: usize) -> Self {
        Self::new(Quantity::Rate(coordinate))
    }

    /// A strain gauge on link `link` (0-based) at `x_m` (m from its joint), at
    /// `half_thickness_m` (m) from the neutral axis: `ε = c Σⱼ φᵢⱼ''(x) δᵢⱼ` (dimensionless),
    /// stored as the row `c ∂κ/∂q` of the plant's curvature, which is linear in q (module
    /// docs), probed once along each coordinate here.
    ///
    /// # Errors
    /// `strain_gauge.link` past the last link or on a rigid link, `strain_gauge.x_m` off the
    /// link, `strain_gauge.half_thickness_m` not > 0.
    pub fn strain_gauge<P: LinkShapes<T, N>>(
        plant: &P,
        link: usize,
        x_m: T,
        half_thickness_m: T,
    ) -> Result<Self, ParamError> {
        let group = |name| in_group("strain_gauge", name);
        let link_value = cst::<T>(link as f64);
        if link >= P::LINKS {
            return Err(group("link").error("must name a link of the plant (0-based)", link_value));
        }
        if plant.flexural_rigidity(link).is_none() {
            return Err(group("link").error("must be a flexible link", link_value));
        }
        let x_m = finite(group("x_m"), x_m)?;
        if x_m < T::zero() || x_m > plant.link_length(link) {
            return Err(group("x_m").error("must lie on the link, 0 ..= its length", x_m));
        }
        let c = positive(group("half_thickness_m"), half_thickness_m)?;
        let mut row = SVector::<T, N>::zeros();
        for k in 0..N {
            let mut unit = SVector::<T, N>::zeros();
            unit[k] = T::one();
            row[k] = c * plant.link_curvature(&unit, link, x_m);
        }
        Ok(Self::new(Quantity::Linear(row)))
    }

    /// One axis of a tip accelerometer on `plant` (module docs: specific force, gravity
    /// included), ideal. The plant's gravity is read here, once.
    ///
    /// # Errors
    /// `tip_accelerometer.plant` when the plant gives no second-order tip kinematics
    /// ([`LinkShapes::tip_motion`] is `None`).
    pub fn tip_accelerometer<P: LinkShapes<T, N>>(
        plant: &P,
        axis: AccelerometerAxis,
    ) -> Result<Self, ParamError> {
        let zero = SVector::<T, N>::zeros();
        if plant.tip_motion(&zero, &zero, &zero).is_none() {
            return Err(in_group("tip_accelerometer", "plant")
                .error("must give its tip's second-order kinematics", T::zero()));
        }
        Ok(Self::new(Quantity::TipAcceleration {
            axis,
            gravity: plant.gravity_acceleration(),
        }))
    }

    /// A camera's tip x (m), ideal.
    pub fn tip_x() -> Self {
        Self::new(Quantity::TipX)
    }

    /// A camera's tip y (m), ideal.
    pub fn tip_y() -> Self {
        Self::new(Quantity::TipY)
    }

    /// The same channel with the signal chain `model`.
    pub fn with_model(mut self, model: ChannelModel<T>) -> Self {
        self.model = model;
        self
    }

    /// The same channel with a constant bias.
    pub fn with_bias(mut self, bias: T) -> Self {
        self.model.bias = bias;
        self
    }

    /// The same channel with additive Gaussian noise of standard deviation `std`.
    pub fn with_noise_std(mut self, std: T) -> Self {
        self.model.noise_std = std;
        self
    }

    /// The same channel quantized to `quantum` (replacing an encoder's step).
    pub fn with_quantum(mut self, quantum: T) -> Self {
        self.model.quantum = quantum;
        self
    }

    /// The same channel saturated to `[min, max]`.
    pub fn with_saturation(mut self, min: T, max: T) -> Self {
        self.model.min = min;
        self.model.max = max;
        self
    }

    /// The same channel delivered one sample late.
    pub fn with_delay(mut self) -> Self {
        self.model.delayed = true;
        self
    }

    /// The noise-free, undelayed value of what the channel measures at `state`, with q̈ = 0
    /// (exact for every channel but an accelerometer: [`ideal_at`](Self::ideal_at)).
    #[inline]
    pub fn ideal<P: LinkShapes<T, N>>(&self, plant: &P, state: &State<T, N>) -> T {
        self.ideal_at(plant, state, &SVector::zeros())
    }

    /// The noise-free, undelayed value of what the channel measures at `state` when the
    /// plant accelerates at `qdd` (q̈; only an accelerometer reads it).
    #[inline]
    pub fn ideal_at<P: LinkShapes<T, N>>(
        &self,
        plant: &P,
        state: &State<T, N>,
        qdd: &SVector<T, N>,
    ) -> T {
        let at = |v: &SVector<T, N>, i: usize| v.get(i).copied().unwrap_or_else(T::zero);
        match &self.quantity {
            Quantity::Coordinate(i) => at(&state.q, *i),
            Quantity::Rate(i) => at(&state.qd, *i),
            Quantity::Linear(row) => row.dot(&state.q),
            Quantity::TipX | Quantity::TipY => {
                let last = P::LINKS.saturating_sub(1);
                let tip = plant.link_point(&state.q, last, plant.link_length(last));
                if matches!(self.quantity, Quantity::TipX) {
                    tip.x
                } else {
                    tip.y
                }
            }
            Quantity::TipAcceleration { axis, gravity } => plant
                .tip_motion(&state.q, &state.qd, qdd)
                .map_or_else(T::zero, |m| specific_force(&m, gravity, *axis)),
        }
    }
}

/// The accelerometer's reading on `axis` of the tip frame `m` under gravity `g` (module docs):
/// `(p̈ − g)` projected on the tip's normal (tangential axis) or tangent (normal axis).
pub fn specific_force<T: RealField + Copy>(
    m: &TipMotion<T>,
    g: &Vector2<T>,
    axis: AccelerometerAxis,
) -> T {
    let f = m.acceleration - g;
    let (s, c) = fixed_cost::sin_cos(m.angle);
    match axis {
        AccelerometerAxis::Tangential => -s * f.x + c * f.y,
        AccelerometerAxis::Normal => c * f.x + s * f.y,
    }
}

/// `Y` channels read together at every sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorArray<T: RealField + Copy, const N: usize, const Y: usize> {
    channels: [Channel<T, N>; Y],
}

/// The mutable part of a [`SensorArray`]: the noise generator and the held readings of the
/// delayed channels.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorArrayState<T: RealField + Copy, const Y: usize> {
    rng: SplitMix64,
    held: SVector<T, Y>,
    primed: bool,
}

impl<T: RealField + Copy, const N: usize, const Y: usize> SensorArray<T, N, Y> {
    /// Validates the channels: coordinates within the plant's `N`, every [`ChannelModel`].
    ///
    /// # Errors
    /// `channels[k].coordinate` past the last coordinate, or the model's first bad field.
    pub fn new(channels: [Channel<T, N>; Y]) -> Result<Self, ParamError> {
        for (k, ch) in channels.iter().enumerate() {
            if let Quantity::Coordinate(i) | Quantity::Rate(i) = ch.quantity {
                if i >= N {
                    return Err(Field::at("channels", k, "coordinate").error(
                        "must be a coordinate of the plant (0-based)",
                        cst::<T>(i as f64),
                    ));
                }
            }
            if let Quantity::Linear(row) = &ch.quantity {
                if !row.iter().all(|v| v.is_finite()) {
                    return Err(Field::at("channels", k, "row")
                        .error("must be finite", T::zero() / T::zero()));
                }
            }
            ch.model.validate(k)?;
        }
        Ok(Self { channels })
    }

    /// The channels.
    pub fn channels(&self) -> &[Channel<T, N>; Y] {
        &self.channels
    }

    /// The state at start-up: the generator seeded with `seed`, nothing held yet.
    pub fn initial_state(&self, seed: u64) -> SensorArrayState<T, Y> {
        SensorArrayState {
            rng: SplitMix64::new(seed),
            held: SVector::zeros(),
            primed: false,
        }
    }

    /// Whether a channel reads q̈ (an accelerometer): then read with
    /// [`read_at`](Self::read_at) and the plant's acceleration.
    pub fn reads_acceleration(&self) -> bool {
        self.channels
            .iter()
            .any(|c| c.quantity.reads_acceleration())
    }

    /// Every channel's noise-free, undelayed value at `state` (q̈ = 0).
    pub fn ideal<P: LinkShapes<T, N>>(&self, plant: &P, state: &State<T, N>) -> SVector<T, Y> {
        SVector::from_fn(|k, _| self.channels[k].ideal(plant, state))
    }

    /// Every channel's noise-free, undelayed value at `state` when the plant accelerates at
    /// `qdd`.
    pub fn ideal_at<P: LinkShapes<T, N>>(
        &self,
        plant: &P,
        state: &State<T, N>,
        qdd: &SVector<T, N>,
    ) -> SVector<T, Y> {
        SVector::from_fn(|k, _| self.channels[k].ideal_at(plant, state, qdd))
    }

    /// The readings at this sample with q̈ = 0 ([`read_at`](Self::read_at); exact for an
    /// array that does not [`read acceleration`](Self::reads_acceleration)).
    pub fn read<P: LinkShapes<T, N>>(
        &self,
        s: &mut SensorArrayState<T, Y>,
        plant: &P,
        state: &State<T, N>,
    ) -> SVector<T, Y> {
        self.read_at(s, plant, state, &SVector::zeros())
    }

    /// The readings at this sample (module docs) when the plant accelerates at `qdd`: one
    /// normal number drawn per channel, the delayed channels returning what they latched at
    /// the previous sample.
    pub fn read_at<P: LinkShapes<T, N>>(
        &self,
        s: &mut SensorArrayState<T, Y>,
        plant: &P,
        state: &State<T, N>,
        qdd: &SVector<T, N>,
    ) -> SVector<T, Y> {
        let mut out = SVector::<T, Y>::zeros();
        for k in 0..Y {
            let ch = &self.channels[k];
            let n = standard_normal::<T>(&mut s.rng);
            let r = ch.model.shape(ch.ideal_at(plant, state, qdd), n);
            out[k] = if ch.model.delayed && s.primed {
                s.held[k]
            } else {
                r
            };
            s.held[k] = r;
        }
        s.primed = true;
        out
    }
}

/// Field `name` of the top-level group `group` (`encoder.counts_per_rev`).
const fn in_group(group: &'static str, name: &'static str) -> Field {
    Field {
        group,
        index: None,
        name,
    }
}
