//! The priors of a tabletop that shape the reported poses: resting objects lie flat (upright
//! prior), at the height their support implies (support prior), and `is_stacked_on` means
//! *directly* on.
//!
//! The predicates are computed from the measurements; the priors only shape the poses and drop
//! the pairs that pass through a third object (docs/method.md §2, §12: the marker's static depth
//! bias would otherwise carry from the cube a skill was taught with to the cube it is applied to).

use crate::geometry;
use crate::network::SemanticNetwork;
use geom::Pose;
use std::collections::BTreeSet;

/// The upright prior (when `on`): the pose turned so that its most vertical axis is exactly
/// vertical, yaw kept.
pub(crate) fn upright_prior(on: bool, mut pose: Pose) -> Pose {
    if on {
        pose.rotation = geometry::upright(&pose.rotation);
    }
    pose
}

impl SemanticNetwork {
    /// The true `is_stacked_on(upper, lower)` pairs, by object index, without those that pass
    /// through a third object: a on c on b means a is not directly on b, whatever the heights
    /// say (up to ±10 mm of static bias per marker can bring a cube two levels up into the
    /// hysteresis band of the one below its support, and keep it there).
    pub(crate) fn directly_stacked(&self) -> BTreeSet<(usize, usize)> {
        let all: BTreeSet<(usize, usize)> = self
            .objects
            .iter()
            .enumerate()
            .flat_map(|(upper, o)| {
                o.on_objects
                    .iter()
                    .filter(|(_, automaton)| automaton.value)
                    .map(move |(lower, _)| (upper, *lower))
            })
            .collect();
        all.iter()
            .copied()
            .filter(|&(upper, lower)| {
                !all.range((upper, 0)..(upper + 1, 0))
                    .any(|&(_, middle)| middle != lower && all.contains(&(middle, lower)))
            })
            .collect()
    }

    /// The support prior: for each free object resting on a spot or on another object (by the
    /// predicates' current values), the height of its centre that its support implies, built
    /// from the spot surface up. `None` for held objects, objects resting on nothing the network
    /// knows, and cycles (which the predicates never produce, but measurements could).
    /// The support prior's heights by object index when it is configured, else none.
    pub(crate) fn support_heights(&self, stacked: &BTreeSet<(usize, usize)>) -> Vec<Option<f64>> {
        if self.config.filter.support_prior {
            self.resting_heights(stacked)
        } else {
            vec![None; self.objects.len()]
        }
    }

    fn resting_heights(&self, stacked: &BTreeSet<(usize, usize)>) -> Vec<Option<f64>> {
        #[derive(Clone, Copy, PartialEq)]
        enum Mark {
            Unvisited,
            Visiting,
            Done(Option<f64>),
        }
        fn visit(
            net: &SemanticNetwork,
            stacked: &BTreeSet<(usize, usize)>,
            i: usize,
            marks: &mut [Mark],
        ) -> Option<f64> {
            match marks[i] {
                Mark::Done(z) => return z,
                Mark::Visiting => return None,
                Mark::Unvisited => {}
            }
            marks[i] = Mark::Visiting;
            let object = &net.objects[i];
            let measured = object.shape.world_from_object.translation.z;
            let half = object.shape.half_height;
            let mut candidates: Vec<f64> = Vec::new();
            if net.grasp.held != Some(i) {
                for (spot, automaton) in &object.on_spots {
                    if automaton.value {
                        candidates.push(net.spots[*spot].world_from_spot.translation.z + half);
                    }
                }
                for &(_, lower) in stacked.range((i, 0)..(i + 1, 0)) {
                    if let Some(z) = visit(net, stacked, lower, marks) {
                        candidates.push(z + net.objects[lower].shape.half_height + half);
                    }
                }
            }
            // Both predicates may hold for a moment (hysteresis): the support nearest to what
            // the camera measured wins.
            let z = candidates
                .into_iter()
                .min_by(|a, b| (a - measured).abs().total_cmp(&(b - measured).abs()));
            marks[i] = Mark::Done(z);
            z
        }
        let mut marks = vec![Mark::Unvisited; self.objects.len()];
        (0..self.objects.len())
            .map(|i| visit(self, stacked, i, &mut marks))
            .collect()
    }
}
