//! Light temporal filtering of one object's perceived pose: mean position, medoid rotation.
//!
//! The filter holds the last `window` observations in a fixed reference frame (the world for a
//! free object, the gripper for a held one, where the object is still). The position is their
//! mean (Gaussian depth noise: σ/√window); the rotation is their medoid, the sample with the
//! smallest summed distance to the others, so a single-marker ambiguity flip (§8: 2–5 % of
//! detections, tilt doubled) is never chosen while most of the window agrees.

use geom::nalgebra::{Translation3, UnitQuaternion, Vector3};
use geom::Pose;

#[derive(Debug, Clone)]
pub(crate) struct PoseFilter {
    capacity: usize,
    positions: Vec<Vector3<f64>>,
    rotations: Vec<UnitQuaternion<f64>>,
    /// Ring index of the oldest sample once the window is full.
    oldest: usize,
    sum: Vector3<f64>,
    /// Rotation distances between ring slots, `capacity × capacity`, row-major.
    distance: Vec<f64>,
    /// Per slot, the summed distance to the other samples (the medoid minimises it).
    cost: Vec<f64>,
    /// Pushes since the running sums were recomputed from scratch (bounds rounding drift).
    pushes_since_exact_sum: usize,
    estimate: Pose,
}

/// A distance between rotations that grows with their angle θ: |sin(θ/2)| = √(1 − ⟨q_i, q_j⟩²).
/// It needs no acos, and q and −q (the same rotation) get the same value.
fn rotation_distance(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    let dot = a.quaternion().dot(b.quaternion());
    (1.0 - dot * dot).max(0.0).sqrt()
}

impl PoseFilter {
    /// A filter of `window` observations (at least 1), holding `pose` as its only sample.
    pub fn new(window: usize, pose: &Pose) -> Self {
        let capacity = window.max(1);
        let mut filter = PoseFilter {
            capacity,
            positions: Vec::with_capacity(capacity),
            rotations: Vec::with_capacity(capacity),
            oldest: 0,
            sum: Vector3::zeros(),
            distance: vec![0.0; capacity * capacity],
            cost: vec![0.0; capacity],
            pushes_since_exact_sum: 0,
            estimate: *pose,
        };
        filter.reset(pose);
        filter
    }

    /// Forgets every sample and starts again from `pose`.
    pub fn reset(&mut self, pose: &Pose) {
        self.positions.clear();
        self.rotations.clear();
        self.oldest = 0;
        self.positions.push(pose.translation.vector);
        self.rotations.push(pose.rotation);
        self.sum = pose.translation.vector;
        self.cost[0] = 0.0;
        self.pushes_since_exact_sum = 0;
        self.estimate = *pose;
    }

    /// Adds an observation; one farther than `reset_jump_m` from the estimate restarts the window.
    pub fn push(&mut self, pose: &Pose, reset_jump_m: f64) {
        let position = pose.translation.vector;
        if (position - self.estimate.translation.vector).norm() > reset_jump_m {
            self.reset(pose);
            return;
        }
        let slot = if self.positions.len() < self.capacity {
            self.positions.push(position);
            self.rotations.push(pose.rotation);
            self.sum += position;
            self.positions.len() - 1
        } else {
            let slot = self.oldest;
            self.sum += position - self.positions[slot];
            self.positions[slot] = position;
            self.rotations[slot] = pose.rotation;
            self.oldest = (slot + 1) % self.capacity;
            // The evicted sample no longer counts in anyone's cost.
            for j in 0..self.rotations.len() {
                if j != slot {
                    self.cost[j] -= self.distance[j * self.capacity + slot];
                }
            }
            slot
        };
        // O(window) per push: only the new sample's distances are computed.
        let mut own_cost = 0.0;
        for j in 0..self.rotations.len() {
            if j != slot {
                let d = rotation_distance(&self.rotations[slot], &self.rotations[j]);
                self.distance[j * self.capacity + slot] = d;
                self.distance[slot * self.capacity + j] = d;
                self.cost[j] += d;
                own_cost += d;
            }
        }
        self.cost[slot] = own_cost;
        self.pushes_since_exact_sum += 1;
        if self.pushes_since_exact_sum >= 1024 {
            self.recompute_sums();
        }
        let mean = self.sum / self.positions.len() as f64;
        self.estimate = Pose::from_parts(Translation3::from(mean), self.medoid_rotation());
    }

    fn recompute_sums(&mut self) {
        self.sum = self.positions.iter().sum();
        let n = self.rotations.len();
        for i in 0..n {
            self.cost[i] = (0..n)
                .filter(|j| *j != i)
                .map(|j| self.distance[i * self.capacity + j])
                .sum();
        }
        self.pushes_since_exact_sum = 0;
    }

    /// The filtered pose in the filter's reference frame.
    pub fn estimate(&self) -> &Pose {
        &self.estimate
    }

    fn medoid_rotation(&self) -> UnitQuaternion<f64> {
        let mut best = 0;
        for i in 1..self.rotations.len() {
            if self.cost[i] < self.cost[best] {
                best = i;
            }
        }
        self.rotations[best]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x: f64, y: f64, z: f64, tilt: f64) -> Pose {
        Pose::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), tilt),
        )
    }

    #[test]
    fn position_is_the_mean_of_the_window() {
        let mut f = PoseFilter::new(4, &pose(0.0, 0.0, 0.0, 0.0));
        for z in [0.004, 0.008, 0.012, 0.016, 0.020] {
            f.push(&pose(0.0, 0.0, z, 0.0), 1.0);
        }
        // The window holds the last four: 8, 12, 16, 20 mm.
        assert!((f.estimate().translation.z - 0.014).abs() < 1e-12);
    }

    #[test]
    fn a_flipped_rotation_is_never_the_medoid() {
        let mut f = PoseFilter::new(5, &pose(0.0, 0.0, 0.0, 0.01));
        f.push(&pose(0.0, 0.0, 0.0, -0.01), 1.0);
        f.push(&pose(0.0, 0.0, 0.0, 0.6), 1.0);
        f.push(&pose(0.0, 0.0, 0.0, 0.02), 1.0);
        let tilt = f.estimate().rotation.angle();
        assert!(tilt < 0.03, "tilt {tilt}");
    }

    #[test]
    fn a_jump_restarts_the_window() {
        let mut f = PoseFilter::new(8, &pose(0.0, 0.0, 0.0, 0.0));
        for _ in 0..8 {
            f.push(&pose(0.0, 0.0, 0.0, 0.0), 0.03);
        }
        f.push(&pose(0.2, 0.0, 0.0, 0.0), 0.03);
        assert!((f.estimate().translation.x - 0.2).abs() < 1e-12);
    }

    #[test]
    fn the_incremental_medoid_equals_the_brute_force_one() {
        let mut f = PoseFilter::new(5, &pose(0.0, 0.0, 0.0, 0.0));
        let mut all = vec![UnitQuaternion::identity()];
        for k in 0..50u32 {
            // A deterministic scatter of tilts with an outlier now and then.
            let tilt = ((k * 37 % 11) as f64 - 5.0) * 0.01 + if k % 7 == 0 { 0.5 } else { 0.0 };
            let p = pose(0.0, 0.0, 0.0, tilt);
            f.push(&p, 1.0);
            all.push(p.rotation);
            let window = &all[all.len().saturating_sub(5)..];
            let cost = |q: &UnitQuaternion<f64>| -> f64 {
                window.iter().map(|r| rotation_distance(q, r)).sum()
            };
            let best = window.iter().map(cost).fold(f64::INFINITY, f64::min);
            assert!(
                (cost(&f.estimate().rotation) - best).abs() < 1e-12,
                "push {k}"
            );
        }
    }

    #[test]
    fn long_runs_do_not_drift() {
        let mut f = PoseFilter::new(3, &pose(0.0, 0.0, 0.0, 0.0));
        for k in 0..10_000 {
            let z = if k % 2 == 0 { 1e-3 } else { -1e-3 };
            f.push(&pose(0.3, 0.1, 0.025 + z, 0.0), 1.0);
        }
        assert!((f.estimate().translation.x - 0.3).abs() < 1e-12);
    }
}
