//! Human-like gripper motion for scripted demonstrations: minimum-jerk reaches, tremor, pauses.
//!
//! A kinaesthetic teacher moves the arm smoothly (a minimum-jerk profile is the classic model of
//! human reaching), with a small physiological tremor (8–12 Hz, about a millimetre) on top and
//! the occasional hesitation mid-way. Everything is drawn from a seeded `ChaCha8Rng`, so one
//! seed is one teacher's style, reproducible.

use geom::nalgebra::{Translation3, UnitQuaternion, Vector3};
use geom::Pose;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::TAU;

/// Sinusoids per axis in the tremor: two give a beating, non-periodic-looking signal.
const TREMOR_COMPONENTS: usize = 2;

/// The traits of one teacher's motion.
#[derive(Debug, Clone, PartialEq)]
pub struct HumanStyle {
    /// Peak tremor displacement per axis, metres (sum of the components' amplitudes).
    pub tremor_amplitude_m: f64,
    /// Peak tremor rotation per axis, radians.
    pub tremor_amplitude_rad: f64,
    /// Tremor frequencies are drawn in this band, hertz.
    pub tremor_band_hz: [f64; 2],
    /// Probability that a reach hesitates once mid-way.
    pub hesitation_probability: f64,
    /// Duration range of a hesitation, seconds.
    pub hesitation_s: [f64; 2],
    /// A demonstration's nominal durations are scaled by a factor drawn in this range.
    pub tempo_range: [f64; 2],
    /// How far from the intended point (horizontally) the teacher grasps or places, at most,
    /// metres.
    pub aim_error_m: f64,
}

impl Default for HumanStyle {
    fn default() -> Self {
        HumanStyle {
            tremor_amplitude_m: 0.001,
            tremor_amplitude_rad: 0.2_f64.to_radians(),
            tremor_band_hz: [8.0, 12.0],
            hesitation_probability: 0.15,
            hesitation_s: [0.2, 0.5],
            tempo_range: [0.8, 1.25],
            aim_error_m: 0.002,
        }
    }
}

impl HumanStyle {
    /// No tremor, no hesitation, nominal tempo: exact minimum-jerk motion.
    pub fn machine() -> Self {
        HumanStyle {
            tremor_amplitude_m: 0.0,
            tremor_amplitude_rad: 0.0,
            tremor_band_hz: [10.0, 10.0],
            hesitation_probability: 0.0,
            hesitation_s: [0.0, 0.0],
            tempo_range: [1.0, 1.0],
            aim_error_m: 0.0,
        }
    }
}

/// One sinusoid of the tremor.
#[derive(Debug, Clone, Copy)]
struct Wave {
    amplitude: f64,
    frequency_hz: f64,
    phase_rad: f64,
}

impl Wave {
    fn at(&self, t: f64) -> f64 {
        self.amplitude * (TAU * self.frequency_hz * t + self.phase_rad).sin()
    }
}

/// A teacher's hand: generates gripper poses with a continuous internal clock, so tremor is
/// smooth across consecutive segments and pauses.
#[derive(Debug, Clone)]
pub struct HumanMotion {
    rng: ChaCha8Rng,
    style: HumanStyle,
    /// Tremor waves: translation x, y, z then rotation x, y, z.
    waves: [[Wave; TREMOR_COMPONENTS]; 6],
    /// Time of the last sample generated, seconds.
    clock_s: f64,
}

impl HumanMotion {
    /// A teacher with the default [`HumanStyle`].
    pub fn new(seed: u64) -> Self {
        Self::with_style(seed, HumanStyle::default())
    }

    /// A teacher with the given style. Non-finite or negative figures count as 0.
    pub fn with_style(seed: u64, style: HumanStyle) -> Self {
        let style = sanitize(style);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let [low_hz, high_hz] = style.tremor_band_hz;
        let mut waves = [[Wave {
            amplitude: 0.0,
            frequency_hz: 0.0,
            phase_rad: 0.0,
        }; TREMOR_COMPONENTS]; 6];
        for (axis, axis_waves) in waves.iter_mut().enumerate() {
            let peak = if axis < 3 {
                style.tremor_amplitude_m
            } else {
                style.tremor_amplitude_rad
            };
            for wave in axis_waves.iter_mut() {
                let share: f64 = rng.random::<f64>();
                wave.frequency_hz = low_hz + (high_hz - low_hz) * share;
                wave.phase_rad = TAU * rng.random::<f64>();
                wave.amplitude = peak / TREMOR_COMPONENTS as f64;
            }
        }
        HumanMotion {
            rng,
            style,
            waves,
            clock_s: 0.0,
        }
    }

    /// The style in use.
    pub fn style(&self) -> &HumanStyle {
        &self.style
    }

    /// A nominal duration scaled by this teacher's tempo for one movement.
    pub fn tempo(&mut self, nominal_s: f64) -> f64 {
        let [low, high] = self.style.tempo_range;
        let factor = low + (high - low) * self.rng.random::<f64>();
        nominal_s * factor
    }

    /// A horizontal aiming error, uniform in the disk of radius [`HumanStyle::aim_error_m`].
    pub fn aim_offset(&mut self) -> Vector3<f64> {
        let radius = self.style.aim_error_m * self.rng.random::<f64>().sqrt();
        let angle = TAU * self.rng.random::<f64>();
        Vector3::new(radius * angle.cos(), radius * angle.sin(), 0.0)
    }

    /// A reach from `from` to `to` in about `duration_s`: a minimum-jerk profile on position and
    /// on the rotation (geodesic, the shorter way), with tremor, sometimes a hesitation mid-way
    /// (which lengthens the reach). Samples every `1 / rate_hz` seconds; `from` itself is not
    /// included and the last sample is the end of the reach, so consecutive segments chain.
    /// At least one sample; a non-positive or non-finite duration or rate gives one sample at
    /// `to`.
    pub fn segment(&mut self, from: &Pose, to: &Pose, duration_s: f64, rate_hz: f64) -> Vec<Pose> {
        if period(rate_hz).is_none() || !(duration_s.is_finite() && duration_s > 0.0) {
            return vec![*to];
        }
        let hesitate = self.rng.random::<f64>() < self.style.hesitation_probability;
        let split: f64 = 0.4 + 0.3 * self.rng.random::<f64>();
        let [low_s, high_s] = self.style.hesitation_s;
        let hesitation_s = low_s + (high_s - low_s) * self.rng.random::<f64>();
        if !hesitate || hesitation_s <= 0.0 {
            return self.min_jerk(from, to, duration_s, rate_hz);
        }
        // The hand slows to rest part-way, then continues: two reaches and a short hold.
        let middle = interpolate(from, to, split);
        let mut poses = self.min_jerk(from, &middle, duration_s * split, rate_hz);
        poses.extend(self.pause(&middle, hesitation_s, rate_hz));
        poses.extend(self.min_jerk(&middle, to, duration_s * (1.0 - split), rate_hz));
        poses
    }

    /// Holding still at `at` for `duration_s` (tremor only), sampled like [`Self::segment`].
    /// Gives no sample when the duration is shorter than one period.
    pub fn pause(&mut self, at: &Pose, duration_s: f64, rate_hz: f64) -> Vec<Pose> {
        let Some(period_s) = period(rate_hz) else {
            return vec![];
        };
        let count = sample_count(duration_s, period_s, 0);
        (0..count)
            .map(|_| {
                self.clock_s += period_s;
                self.with_tremor(at)
            })
            .collect()
    }

    /// The pose `at` with the tremor of the current clock on it.
    fn with_tremor(&self, at: &Pose) -> Pose {
        let value = |axis: usize| -> f64 {
            self.waves[axis]
                .iter()
                .map(|wave| wave.at(self.clock_s))
                .sum()
        };
        let shift = Vector3::new(value(0), value(1), value(2));
        let turn = UnitQuaternion::from_scaled_axis(Vector3::new(value(3), value(4), value(5)));
        Pose::from_parts(
            Translation3::from(at.translation.vector + shift),
            turn * at.rotation,
        )
    }

    fn min_jerk(&mut self, from: &Pose, to: &Pose, duration_s: f64, rate_hz: f64) -> Vec<Pose> {
        let Some(period_s) = period(rate_hz) else {
            return vec![*to];
        };
        let count = sample_count(duration_s, period_s, 1);
        (1..=count)
            .map(|k| {
                self.clock_s += period_s;
                let tau = k as f64 / count as f64;
                let base = interpolate(from, to, minimum_jerk(tau));
                self.with_tremor(&base)
            })
            .collect()
    }
}

/// The minimum-jerk time scaling s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (zero velocity and acceleration at
/// both ends).
pub fn minimum_jerk(tau: f64) -> f64 {
    let tau = tau.clamp(0.0, 1.0);
    tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
}

/// The pose a fraction `s` of the way from `from` to `to`: position linearly, rotation along
/// the geodesic (slerp, the shorter way; well defined even for half turns, unlike
/// nalgebra's `slerp`, which panics there).
pub fn interpolate(from: &Pose, to: &Pose, s: f64) -> Pose {
    let position = from.translation.vector.lerp(&to.translation.vector, s);
    let delta = from.rotation.inverse() * to.rotation;
    let rotation = from.rotation * UnitQuaternion::from_scaled_axis(delta.scaled_axis() * s);
    Pose::from_parts(Translation3::from(position), rotation)
}

fn period(rate_hz: f64) -> Option<f64> {
    (rate_hz.is_finite() && rate_hz > 0.0).then(|| 1.0 / rate_hz)
}

/// Samples covering `duration_s` at `period_s`, at least `minimum`, capped so that absurd
/// inputs cannot exhaust memory (a day at 1 kHz).
fn sample_count(duration_s: f64, period_s: f64, minimum: usize) -> usize {
    const MAX_SAMPLES: f64 = 86_400_000.0;
    let raw = if duration_s.is_finite() && duration_s > 0.0 {
        (duration_s / period_s - 1e-9).ceil().min(MAX_SAMPLES)
    } else {
        0.0
    };
    // `raw` is finite, non-negative and capped, so the conversion is exact.
    (raw as usize).max(minimum)
}

fn sanitize(style: HumanStyle) -> HumanStyle {
    let magnitude = |v: f64| if v.is_finite() { v.abs() } else { 0.0 };
    let range = |r: [f64; 2], fallback: f64| {
        let [a, b] = [magnitude(r[0]), magnitude(r[1])];
        if a == 0.0 && b == 0.0 {
            [fallback, fallback]
        } else {
            [a.min(b), a.max(b)]
        }
    };
    HumanStyle {
        tremor_amplitude_m: magnitude(style.tremor_amplitude_m),
        tremor_amplitude_rad: magnitude(style.tremor_amplitude_rad),
        tremor_band_hz: range(style.tremor_band_hz, 10.0),
        hesitation_probability: magnitude(style.hesitation_probability).min(1.0),
        hesitation_s: range(style.hesitation_s, 0.0),
        tempo_range: range(style.tempo_range, 1.0),
        aim_error_m: magnitude(style.aim_error_m),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
        Pose::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
                * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        )
    }

    #[test]
    fn minimum_jerk_profile_has_its_textbook_shape() {
        assert_eq!(minimum_jerk(0.0), 0.0);
        assert!((minimum_jerk(1.0) - 1.0).abs() < 1e-15);
        assert!((minimum_jerk(0.5) - 0.5).abs() < 1e-15);
        // Slow start: after 10 % of the time less than 1 % of the path.
        assert!(minimum_jerk(0.1) < 0.01);
        let mut previous = 0.0;
        for k in 1..=100 {
            let s = minimum_jerk(k as f64 / 100.0);
            assert!(s >= previous);
            previous = s;
        }
    }

    #[test]
    fn machine_segment_is_exact_and_reaches_the_target() {
        let mut hand = HumanMotion::with_style(1, HumanStyle::machine());
        let from = pose(0.3, 0.0, 0.3, 0.0);
        let to = pose(0.45, -0.15, 0.125, 1.0);
        let poses = hand.segment(&from, &to, 2.0, 30.0);
        assert_eq!(poses.len(), 60);
        let last = poses.last().expect("samples");
        assert!((last.translation.vector - to.translation.vector).norm() < 1e-12);
        assert!(last.rotation.angle_to(&to.rotation) < 1e-9);
        let middle = &poses[29];
        let expected = from.translation.vector.lerp(&to.translation.vector, 0.5);
        assert!((middle.translation.vector - expected).norm() < 1e-12);
        // Rotation halfway along the geodesic.
        let halfway = from.rotation.angle_to(&middle.rotation);
        assert!((halfway - from.rotation.angle_to(&to.rotation) / 2.0).abs() < 1e-9);
    }

    #[test]
    fn tremor_is_small_smooth_and_present() {
        let mut hand = HumanMotion::with_style(
            7,
            HumanStyle {
                hesitation_probability: 0.0,
                ..HumanStyle::default()
            },
        );
        let at = pose(0.45, 0.0, 0.2, 0.0);
        let rate = 240.0;
        let poses = hand.pause(&at, 5.0, rate);
        assert_eq!(poses.len(), 1200);
        let offsets: Vec<Vector3<f64>> = poses
            .iter()
            .map(|p| p.translation.vector - at.translation.vector)
            .collect();
        let peak = offsets
            .iter()
            .map(geom::nalgebra::Matrix::amax)
            .fold(0.0, f64::max);
        assert!(peak > 0.0003 && peak <= 0.001 + 1e-12, "peak {peak}");
        // Smooth: at 240 Hz a 12 Hz wave of 1 mm moves at most 2π·12·1 mm / 240 ≈ 0.31 mm per
        // sample per axis.
        let step = offsets
            .windows(2)
            .map(|w| (w[1] - w[0]).amax())
            .fold(0.0, f64::max);
        assert!(step < 0.00033, "step {step}");
        // 8–12 Hz: the x offset changes sign between 2·8 and 2·12 times a second.
        let crossings = offsets
            .windows(2)
            .filter(|w| (w[0].x > 0.0) != (w[1].x > 0.0))
            .count() as f64
            / 5.0;
        assert!(
            (12.0..=28.0).contains(&crossings),
            "crossings/s {crossings}"
        );
    }

    #[test]
    fn hesitations_lengthen_some_reaches_and_still_arrive() {
        let mut hand = HumanMotion::with_style(
            3,
            HumanStyle {
                hesitation_probability: 1.0,
                tremor_amplitude_m: 0.0,
                tremor_amplitude_rad: 0.0,
                ..HumanStyle::default()
            },
        );
        let from = pose(0.3, 0.0, 0.3, 0.0);
        let to = pose(0.45, 0.15, 0.1, 0.0);
        let poses = hand.segment(&from, &to, 1.0, 30.0);
        assert!(poses.len() >= 30 + 6, "len {}", poses.len());
        let last = poses.last().expect("samples");
        assert!((last.translation.vector - to.translation.vector).norm() < 1e-12);
        // A hesitation holds still: some consecutive samples coincide.
        assert!(poses
            .windows(2)
            .any(|w| (w[1].translation.vector - w[0].translation.vector).norm() < 1e-12));
    }

    #[test]
    fn deterministic_for_a_seed() {
        let from = pose(0.3, 0.0, 0.3, 0.0);
        let to = pose(0.45, 0.15, 0.1, 0.5);
        let run = |seed| {
            let mut hand = HumanMotion::new(seed);
            let mut poses = hand.segment(&from, &to, 1.5, 30.0);
            poses.extend(hand.pause(&to, 0.5, 30.0));
            poses
        };
        assert_eq!(run(5), run(5));
        assert_ne!(run(5), run(6));
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let mut hand = HumanMotion::new(0);
        let from = pose(0.3, 0.0, 0.3, 0.0);
        // A half turn: nalgebra's slerp would panic here.
        let to = Pose::from_parts(
            Translation3::new(0.3, 0.0, 0.3),
            from.rotation
                * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI),
        );
        assert!(!hand.segment(&from, &to, 1.0, 30.0).is_empty());
        assert_eq!(hand.segment(&from, &to, f64::NAN, 30.0).len(), 1);
        assert_eq!(hand.segment(&from, &to, 1.0, 0.0).len(), 1);
        assert!(hand.pause(&from, 1.0, f64::INFINITY).is_empty());
        assert!(hand.pause(&from, -1.0, 30.0).is_empty());
    }
}
