//! The laws' sensor readings as named channels, and the seeded measurement noise and
//! quantization a scenario's `sensors` section adds to them.

use crate::scenario::SensorSpec;
use crate::setup::{c, err};
use crate::ScenarioError;
use flex_ctrl::laws::cheong_chung_youm::TipSensors;
use flex_ctrl::laws::deluca_siciliano::JointSensors;
use flex_ctrl::laws::elastic_joint_composite::JointSensors as ElasticJointSensors;
use flex_ctrl::laws::feliu_nested_loops::ArmSensors as FeliuSensors;
use flex_ctrl::laws::output_regulation::ArmSensors as RegulatorSensors;
use flex_dyn::nalgebra::RealField;
use flex_dyn::random::SplitMix64;

/// A law's sensor readings as named channels, for noise and quantization.
pub trait SensorChannels<T>: Clone {
    /// Channel names, in the order noise is drawn.
    const CHANNELS: &'static [&'static str];
    /// The values of channel `i` (empty for an unknown index).
    fn channel_mut(&mut self, i: usize) -> &mut [T];
}

/// An open-loop run reads no sensors.
impl<T> SensorChannels<T> for () {
    const CHANNELS: &'static [&'static str] = &[];
    fn channel_mut(&mut self, _i: usize) -> &mut [T] {
        &mut []
    }
}

impl<T: RealField + Copy, const L: usize, const M: usize> SensorChannels<T>
    for JointSensors<T, L, M>
{
    const CHANNELS: &'static [&'static str] = &["theta_rad", "theta_rate_rad_s", "deflection_m"];
    fn channel_mut(&mut self, i: usize) -> &mut [T] {
        match i {
            0 => self.theta_rad.as_mut_slice(),
            1 => self.theta_rate_rad_s.as_mut_slice(),
            2 => self.deflection_m.as_mut_slice(),
            _ => &mut [],
        }
    }
}

/// The state-feedback law reads the whole state as one channel.
impl<T: RealField + Copy, const X: usize> SensorChannels<T>
    for flex_ctrl::laws::state_feedback::FullState<T, X>
{
    const CHANNELS: &'static [&'static str] = &["state"];
    fn channel_mut(&mut self, i: usize) -> &mut [T] {
        match i {
            0 => self.0.as_mut_slice(),
            _ => &mut [],
        }
    }
}

impl<T: RealField + Copy> SensorChannels<T> for TipSensors<T> {
    const CHANNELS: &'static [&'static str] = &["theta_rad", "theta_rate_rad_s", "tip_position_m"];
    fn channel_mut(&mut self, i: usize) -> &mut [T] {
        match i {
            0 => self.theta_rad.as_mut_slice(),
            1 => self.theta_rate_rad_s.as_mut_slice(),
            2 => self.tip_position_m.as_mut_slice(),
            _ => &mut [],
        }
    }
}

impl<T: RealField + Copy> SensorChannels<T> for RegulatorSensors<T> {
    const CHANNELS: &'static [&'static str] = &[
        "joint_angle_rad",
        "joint_rate_rad_s",
        "deflection_rad",
        "deflection_rate_rad_s",
    ];
    fn channel_mut(&mut self, i: usize) -> &mut [T] {
        match i {
            0 => core::slice::from_mut(&mut self.joint_angle_rad),
            1 => core::slice::from_mut(&mut self.joint_rate_rad_s),
            2 => core::slice::from_mut(&mut self.deflection_rad),
            3 => core::slice::from_mut(&mut self.deflection_rate_rad_s),
            _ => &mut [],
        }
    }
}

impl<T: RealField + Copy, const L: usize> SensorChannels<T> for ElasticJointSensors<T, L> {
    const CHANNELS: &'static [&'static str] = &[
        "link_angle_rad",
        "link_rate_rad_s",
        "motor_angle_rad",
        "motor_rate_rad_s",
    ];
    fn channel_mut(&mut self, i: usize) -> &mut [T] {
        match i {
            0 => self.link_angle_rad.as_mut_slice(),
            1 => self.link_rate_rad_s.as_mut_slice(),
            2 => self.motor_angle_rad.as_mut_slice(),
            3 => self.motor_rate_rad_s.as_mut_slice(),
            _ => &mut [],
        }
    }
}

impl<T: RealField + Copy> SensorChannels<T> for FeliuSensors<T> {
    const CHANNELS: &'static [&'static str] =
        &["motor_angle_rad", "motor_rate_rad_s", "tip_angle_rad"];
    fn channel_mut(&mut self, i: usize) -> &mut [T] {
        match i {
            0 => core::slice::from_mut(&mut self.motor_angle_rad),
            1 => core::slice::from_mut(&mut self.motor_rate_rad_s),
            2 => core::slice::from_mut(&mut self.tip_angle_rad),
            _ => &mut [],
        }
    }
}

/// Seeded Gaussian noise (the project's [`SplitMix64`] + Box–Muller) and quantization,
/// applied to the law's sensors at every sample, channel by channel in the order of
/// `CHANNELS`, component by component: x ← x + σ n, then x ← step · round(x / step).
#[derive(Debug, Clone)]
pub struct Noise {
    rng: SplitMix64,
    spare: Option<f64>,
    /// (channel index, σ, quantization step or 0).
    channels: Vec<(usize, f64, f64)>,
}

impl Noise {
    /// The noise of `spec` on the channels `names` of law `law` (named in errors).
    pub fn new(spec: &SensorSpec, names: &[&str], law: &str) -> Result<Self, ScenarioError> {
        let lookup = |section: &str, key: &str| {
            names.iter().position(|n| n == &key).ok_or_else(|| {
                err(
                    format!("sensors.{section}.{key}"),
                    format!(
                        "unknown sensor channel of `{law}`, expected one of {}",
                        names.join(", ")
                    ),
                )
            })
        };
        let mut channels: Vec<(usize, f64, f64)> = Vec::new();
        for (key, std) in &spec.noise_std {
            let i = lookup("noise_std", key)?;
            if !(std.is_finite() && *std >= 0.0) {
                return Err(err(
                    format!("sensors.noise_std.{key}"),
                    format!("must be finite and >= 0, got {std}"),
                ));
            }
            channels.push((i, *std, 0.0));
        }
        for (key, step) in &spec.quantization {
            let i = lookup("quantization", key)?;
            if !(step.is_finite() && *step > 0.0) {
                return Err(err(
                    format!("sensors.quantization.{key}"),
                    format!("must be finite and > 0, got {step}"),
                ));
            }
            match channels.iter_mut().find(|ch| ch.0 == i) {
                Some(ch) => ch.2 = *step,
                None => channels.push((i, 0.0, *step)),
            }
        }
        channels.sort_by_key(|ch| ch.0);
        Ok(Self {
            rng: SplitMix64::new(spec.seed),
            spare: None,
            channels,
        })
    }

    /// A standard normal number (Box–Muller, the second of each pair kept for the next call).
    fn normal(&mut self) -> f64 {
        if let Some(x) = self.spare.take() {
            return x;
        }
        let u1 = self.rng.unit_f64_nonzero();
        let u2 = self.rng.unit_f64();
        let r = (-2.0 * u1.ln()).sqrt();
        let a = std::f64::consts::TAU * u2;
        self.spare = Some(r * a.sin());
        r * a.cos()
    }

    /// Adds the noise to `sensors` and quantizes them.
    pub fn apply<T: RealField + Copy, S: SensorChannels<T>>(&mut self, sensors: &mut S) {
        for ch in 0..self.channels.len() {
            let (i, std, step) = self.channels[ch];
            let n = sensors.channel_mut(i).len();
            for k in 0..n {
                let noise = if std > 0.0 { std * self.normal() } else { 0.0 };
                if let Some(x) = sensors.channel_mut(i).get_mut(k) {
                    *x += c::<T>(noise);
                    if step > 0.0 {
                        let step = c::<T>(step);
                        *x = step * (*x / step).round();
                    }
                }
            }
        }
    }
}
