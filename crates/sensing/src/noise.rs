//! A camera noise model after docs/robot-conventions.md §8 (ArUco at 1 m): noise, flips, dropouts.
//!
//! A [`Camera`] turns true object poses into perceived ones. Per detection, in the camera frame:
//! Gaussian noise across the viewing ray (`sigma_lateral_m`) and along it (`sigma_depth_m`),
//! a well-measured rotation about the marker normal (`sigma_yaw_rad`), a poorly measured tilt of
//! the normal (`sigma_tilt_rad`), and the single-marker ambiguity flip (the normal reflected about
//! the viewing ray, which doubles its true tilt). Per object per camera: a static bias along and
//! across the ray (calibration error, detector corner bias). Dropouts and occlusions give `None`.
//!
//! The marker normal is the object axis (±x, ±y, ±z) that faces the camera best, so a cube seen
//! from above has the marker on its top face: yaw is good, roll and pitch are noisy.
//!
//! Randomness: one `ChaCha8Rng` per object, seeded from the camera seed and the object id, so an
//! object's noise stream does not depend on which other objects are in the scene.

use crate::ObjectObs;
use geom::nalgebra::{Point3, Translation3, Unit, UnitQuaternion, Vector3};
use geom::Pose;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use std::collections::BTreeMap;

/// Tilt σ of the default model. §8 gives 2° (oblique view) to 8° (fronto-parallel); an overhead
/// camera sees the cubes' top markers fronto-parallel, so the default takes the harsh end.
pub const DEFAULT_SIGMA_TILT_DEG: f64 = 8.0;

/// Height of [`Camera::overhead`] above the table, metres (the distance §8's figures are for).
pub const OVERHEAD_HEIGHT_M: f64 = 1.0;

/// Noise figures of one camera. All σ are standard deviations of zero-mean Gaussians;
/// biases are drawn uniformly in `[-max, +max]` once per object per camera.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CameraNoise {
    /// Across the viewing ray, per axis.
    pub sigma_lateral_m: f64,
    /// Along the viewing ray.
    pub sigma_depth_m: f64,
    /// Rotation about the marker normal.
    pub sigma_yaw_rad: f64,
    /// Rotation of the marker normal, per axis perpendicular to the viewing ray.
    pub sigma_tilt_rad: f64,
    /// Probability that a detection takes the other IPPE solution (normal reflected about the ray).
    pub flip_probability: f64,
    /// Probability that a visible object is not detected in a frame.
    pub dropout_probability: f64,
    /// Static bias along the ray, drawn in `[-max, +max]` once per object.
    pub bias_depth_max_m: f64,
    /// Static bias across the ray, per axis, drawn in `[-max, +max]` once per object.
    pub bias_lateral_max_m: f64,
}

impl Default for CameraNoise {
    /// The §8 recommendation for 40–50 mm markers at about 1 m on a 720p webcam.
    fn default() -> Self {
        CameraNoise {
            sigma_lateral_m: 0.0003,
            sigma_depth_m: 0.005,
            sigma_yaw_rad: 0.5_f64.to_radians(),
            sigma_tilt_rad: DEFAULT_SIGMA_TILT_DEG.to_radians(),
            flip_probability: 0.03,
            dropout_probability: 0.03,
            bias_depth_max_m: 0.010,
            bias_lateral_max_m: 0.001,
        }
    }
}

impl CameraNoise {
    /// A perfect camera: every visible object is reported at its true pose.
    pub fn none() -> Self {
        CameraNoise {
            sigma_lateral_m: 0.0,
            sigma_depth_m: 0.0,
            sigma_yaw_rad: 0.0,
            sigma_tilt_rad: 0.0,
            flip_probability: 0.0,
            dropout_probability: 0.0,
            bias_depth_max_m: 0.0,
            bias_lateral_max_m: 0.0,
        }
    }

    /// True when every figure is finite, σ and biases are ≥ 0 and probabilities lie in [0, 1].
    /// A [`Camera`] built from an invalid model uses [`CameraNoise::sanitized`] instead.
    pub fn is_valid(&self) -> bool {
        let magnitudes = [
            self.sigma_lateral_m,
            self.sigma_depth_m,
            self.sigma_yaw_rad,
            self.sigma_tilt_rad,
            self.bias_depth_max_m,
            self.bias_lateral_max_m,
        ];
        let probabilities = [self.flip_probability, self.dropout_probability];
        magnitudes.iter().all(|v| v.is_finite() && *v >= 0.0)
            && probabilities
                .iter()
                .all(|p| p.is_finite() && (0.0..=1.0).contains(p))
    }

    /// The model with non-finite figures set to 0, negative magnitudes made positive and
    /// probabilities clamped to [0, 1], so that noise generation can never fail or panic.
    pub fn sanitized(&self) -> Self {
        let magnitude = |v: f64| if v.is_finite() { v.abs() } else { 0.0 };
        let probability = |p: f64| {
            if p.is_finite() {
                p.clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        CameraNoise {
            sigma_lateral_m: magnitude(self.sigma_lateral_m),
            sigma_depth_m: magnitude(self.sigma_depth_m),
            sigma_yaw_rad: magnitude(self.sigma_yaw_rad),
            sigma_tilt_rad: magnitude(self.sigma_tilt_rad),
            flip_probability: probability(self.flip_probability),
            dropout_probability: probability(self.dropout_probability),
            bias_depth_max_m: magnitude(self.bias_depth_max_m),
            bias_lateral_max_m: magnitude(self.bias_lateral_max_m),
        }
    }
}

/// Per-object state of a camera: its own random stream and its static bias.
#[derive(Debug, Clone)]
struct ObjectNoiseState {
    rng: ChaCha8Rng,
    /// Bias along the ray, metres.
    bias_depth_m: f64,
    /// Bias along the two lateral axes of [`ray_basis`], metres.
    bias_lateral_m: [f64; 2],
}

/// A simulated camera that perceives objects with [`CameraNoise`].
#[derive(Debug, Clone)]
pub struct Camera {
    noise: CameraNoise,
    world_from_camera: Pose,
    seed: u64,
    objects: BTreeMap<String, ObjectNoiseState>,
}

impl Camera {
    /// A camera at `world_from_camera` (OpenCV optical frame: z forward along the optical axis,
    /// x right, y down), deterministic for `seed`.
    pub fn new(noise: CameraNoise, world_from_camera: Pose, seed: u64) -> Camera {
        Camera {
            noise: noise.sanitized(),
            world_from_camera,
            seed,
            objects: BTreeMap::new(),
        }
    }

    /// The paper's camera: [`OVERHEAD_HEIGHT_M`] above the table centre of the paper's cell
    /// ([`crate::synth::PAPER_TABLE_CENTRE_M`]), looking straight down. Optical x = world x,
    /// optical y = world −y, optical z = world −z (a half turn about world x).
    pub fn overhead(noise: CameraNoise, seed: u64) -> Camera {
        let [x, y, z] = crate::synth::PAPER_TABLE_CENTRE_M;
        let world_from_camera = Pose::from_parts(
            Translation3::new(x, y, z + OVERHEAD_HEIGHT_M),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        );
        Camera::new(noise, world_from_camera, seed)
    }

    /// The noise model in use (after [`CameraNoise::sanitized`]).
    pub fn noise(&self) -> &CameraNoise {
        &self.noise
    }

    /// Where the camera is.
    pub fn world_from_camera(&self) -> &Pose {
        &self.world_from_camera
    }

    /// Perceives one object. `None` when `occluded`, when the detection drops out, or when the
    /// object is not in front of the camera. Occluded calls consume no randomness.
    pub fn observe(
        &mut self,
        id: &str,
        class: &str,
        world_from_object: &Pose,
        occluded: bool,
    ) -> Option<ObjectObs> {
        if occluded {
            return None;
        }
        let camera_position = self.world_from_camera.translation.vector;
        let object_position = world_from_object.translation.vector;
        let to_object = object_position - camera_position;
        let distance = to_object.norm();
        let optical_axis = self.world_from_camera.rotation * Vector3::z();
        if distance.is_nan() || distance <= 1e-9 || to_object.dot(&optical_axis) <= 0.0 {
            return None;
        }
        let ray = Unit::new_unchecked(to_object / distance);
        let camera_x = self.world_from_camera.rotation * Vector3::x();
        let (lateral_u, lateral_v) = ray_basis(&ray, &camera_x);

        let noise = self.noise.clone();
        let seed = self.seed;
        let state = self
            .objects
            .entry(id.to_string())
            .or_insert_with(|| ObjectNoiseState::new(seed, id, &noise));
        let rng = &mut state.rng;

        // A fixed number of draws per detection keeps the stream aligned whatever the outcome.
        let dropped = rng.random::<f64>() < noise.dropout_probability;
        let flipped = rng.random::<f64>() < noise.flip_probability;
        let e_u: f64 = rng.sample(StandardNormal);
        let e_v: f64 = rng.sample(StandardNormal);
        let e_depth: f64 = rng.sample(StandardNormal);
        let e_yaw: f64 = rng.sample(StandardNormal);
        let e_tilt_u: f64 = rng.sample(StandardNormal);
        let e_tilt_v: f64 = rng.sample(StandardNormal);
        if dropped {
            return None;
        }

        let offset = lateral_u.into_inner()
            * (state.bias_lateral_m[0] + noise.sigma_lateral_m * e_u)
            + lateral_v.into_inner() * (state.bias_lateral_m[1] + noise.sigma_lateral_m * e_v)
            + ray.into_inner() * (state.bias_depth_m + noise.sigma_depth_m * e_depth);
        let position = object_position + offset;

        let true_rotation = world_from_object.rotation;
        let normal = marker_normal(&true_rotation, &ray);
        let mut rotation = true_rotation;
        let mut observed_normal = normal;
        if flipped {
            // The other IPPE solution: the normal turned a half turn about the viewing ray.
            let reflected = ray.into_inner() * (2.0 * normal.dot(&ray)) - normal.into_inner();
            let reflected = Unit::new_normalize(reflected);
            let flip = UnitQuaternion::rotation_between_axis(&normal, &reflected)
                .unwrap_or_else(UnitQuaternion::identity);
            rotation = flip * rotation;
            observed_normal = reflected;
        }
        let yaw = UnitQuaternion::from_axis_angle(&observed_normal, noise.sigma_yaw_rad * e_yaw);
        let tilt = UnitQuaternion::from_scaled_axis(
            lateral_u.into_inner() * (noise.sigma_tilt_rad * e_tilt_u)
                + lateral_v.into_inner() * (noise.sigma_tilt_rad * e_tilt_v),
        );
        rotation = tilt * yaw * rotation;

        Some(ObjectObs {
            id: id.to_string(),
            class: class.to_string(),
            world_from_object: Pose::from_parts(Translation3::from(position), rotation),
        })
    }

    /// The static bias of an object (along the ray, then the two lateral components), drawn on
    /// first use exactly as [`Camera::observe`] would. For tests and diagnostics.
    pub fn object_bias_m(&mut self, id: &str) -> (f64, [f64; 2]) {
        let noise = self.noise.clone();
        let seed = self.seed;
        let state = self
            .objects
            .entry(id.to_string())
            .or_insert_with(|| ObjectNoiseState::new(seed, id, &noise));
        (state.bias_depth_m, state.bias_lateral_m)
    }

    /// The point the camera is at, for callers that reason about lines of sight.
    pub fn position(&self) -> Point3<f64> {
        Point3::from(self.world_from_camera.translation.vector)
    }
}

impl ObjectNoiseState {
    fn new(camera_seed: u64, id: &str, noise: &CameraNoise) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(mix64(camera_seed ^ mix64(fnv1a64(id.as_bytes()))));
        let mut symmetric = |max: f64| {
            let unit: f64 = rng.random::<f64>() * 2.0 - 1.0;
            unit * max
        };
        let bias_depth_m = symmetric(noise.bias_depth_max_m);
        let bias_lateral_m = [
            symmetric(noise.bias_lateral_max_m),
            symmetric(noise.bias_lateral_max_m),
        ];
        ObjectNoiseState {
            rng,
            bias_depth_m,
            bias_lateral_m,
        }
    }
}

/// Two unit axes perpendicular to the ray: the camera's x projected off the ray, and the ray ×
/// that. Falls back to another axis when the camera x is (nearly) along the ray.
fn ray_basis(
    ray: &Unit<Vector3<f64>>,
    camera_x: &Vector3<f64>,
) -> (Unit<Vector3<f64>>, Unit<Vector3<f64>>) {
    let mut reference = *camera_x;
    if reference.cross(ray).norm() < 1e-6 {
        reference = Vector3::y();
        if reference.cross(ray).norm() < 1e-6 {
            reference = Vector3::z();
        }
    }
    let u = Unit::new_normalize(reference - ray.into_inner() * reference.dot(ray));
    let v = Unit::new_normalize(ray.cross(&u));
    (u, v)
}

/// The object axis (±x, ±y, ±z, in world) that faces the camera best: where the marker is.
fn marker_normal(
    world_from_object: &UnitQuaternion<f64>,
    ray: &Unit<Vector3<f64>>,
) -> Unit<Vector3<f64>> {
    let towards_camera = -ray.into_inner();
    let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
    let mut best = Vector3::z();
    let mut best_score = f64::NEG_INFINITY;
    for axis in axes {
        let world_axis = world_from_object * axis;
        for candidate in [world_axis, -world_axis] {
            let score = candidate.dot(&towards_camera);
            if score > best_score {
                best_score = score;
                best = candidate;
            }
        }
    }
    Unit::new_normalize(best)
}

/// FNV-1a: a stable hash of object ids (std's hasher is not stable across releases).
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in bytes {
        hash ^= u64::from(*byte);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// SplitMix64 finaliser: spreads nearby seeds over the whole range.
fn mix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

#[cfg(test)]
mod tests;
