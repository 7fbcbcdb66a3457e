//! The grounded predicates of Table 3: for each, its candidates, measure, band and automata.
//!
//! The geometric predicates (`is_holding`, `is_occupying_spot`, `is_stacked_on`) are hysteresis
//! automata, one per grounded candidate; the unary ones are derived from them so that they
//! inherit the hysteresis: `is_gripper_empty(g)` ⇔ no `is_holding(g, _)`, `is_spot_empty(s)` ⇔
//! no `is_occupying_spot(_, s)`, `is_clear_from_top(o)` ⇔ no `is_stacked_on(_, o)`. Candidates
//! come from the grid index (`grid.rs`), measures and bands from `geometry.rs`, the dwell from
//! `hysteresis.rs`. Automata exist only for candidates that are true or about to switch; the
//! scratch buffers are reused across frames.

use crate::geometry::{self, Shape};
use crate::grid::cell_key;
use crate::hysteresis::Automaton;
use crate::network::SemanticNetwork;
use crate::priors;
use crate::triplet::Triplet;
use std::collections::BTreeSet;

/// Predicate names of Table 3 as grounded here.
pub const IS_OCCUPYING_SPOT: &str = "is_occupying_spot";
pub const IS_SPOT_EMPTY: &str = "is_spot_empty";
pub const IS_HOLDING: &str = "is_holding";
pub const IS_GRIPPER_EMPTY: &str = "is_gripper_empty";
pub const IS_STACKED_ON: &str = "is_stacked_on";
pub const IS_CLEAR_FROM_TOP: &str = "is_clear_from_top";

// ---- is_holding(g, o) and is_gripper_empty(g) ----

/// The gripper's `is_holding` automaton. At most one object is held: while one is, no other is
/// a candidate; while none is, only the best candidate (deepest inside its box) dwells.
#[derive(Debug, Clone, Default)]
pub(crate) struct Grasp {
    pub held: Option<usize>,
    /// The candidate being grasped (or the held object being released) and since when.
    pub pending: Option<(usize, f64)>,
}

impl SemanticNetwork {
    fn is_immediate(&self, now: u64, object: usize) -> bool {
        now == 0 || self.objects[object].first_seen_frame == now
    }

    pub(crate) fn update_grasp(&mut self, t: f64, now: u64) {
        let hysteresis = self.config.hysteresis;
        let config = self.config.is_holding.clone();
        let tcp = self.world_from_gripper.translation.vector;
        let closed = self.gripper_closed;

        if let Some(held) = self.grasp.held {
            let excess = geometry::box_excess(&self.objects[held].shape, &tcp);
            let level = geometry::grasp_level(excess, closed, &config);
            let releasing = if hysteresis {
                level.leave
            } else {
                !level.midpoint
            };
            if !releasing {
                self.grasp.pending = None;
                return;
            }
            let since = match self.grasp.pending {
                Some((object, since)) if object == held => since,
                _ => t,
            };
            if hysteresis && t - since < config.dwell_s - 1e-9 {
                self.grasp.pending = Some((held, since));
                return;
            }
            self.release(held);
            // The gripper may close on another object in the same frame only after opening.
            return;
        }

        // The best candidate: deepest inside its box (smallest excess), ties by id.
        let key = cell_key(self.cell_m, tcp.x, tcp.y);
        let mut best: Option<(f64, usize)> = None;
        for index in self.grid.near(key) {
            let excess = geometry::box_excess(&self.objects[index].shape, &tcp);
            let level = geometry::grasp_level(excess, closed, &config);
            let eligible = if !hysteresis || self.is_immediate(now, index) {
                level.midpoint
            } else {
                level.enter
            };
            if !eligible {
                continue;
            }
            let better = match best {
                None => true,
                Some((best_excess, best_index)) => {
                    excess < best_excess
                        || (excess == best_excess
                            && self.objects[index].id < self.objects[best_index].id)
                }
            };
            if better {
                best = Some((excess, index));
            }
        }
        let Some((_, candidate)) = best else {
            self.grasp.pending = None;
            return;
        };
        let immediate = !hysteresis || self.is_immediate(now, candidate);
        let since = match self.grasp.pending {
            Some((object, since)) if object == candidate => since,
            _ => t,
        };
        if !immediate && t - since < config.dwell_s - 1e-9 {
            self.grasp.pending = Some((candidate, since));
            return;
        }
        self.grab(candidate);
    }

    /// The grasp became true: capture gripper_from_object, and clear the object's spatial
    /// predicates (a held object neither occupies a spot nor is stacked).
    fn grab(&mut self, index: usize) {
        self.grasp = Grasp {
            held: Some(index),
            pending: None,
        };
        let gripper_from_object =
            self.world_from_gripper.inverse() * self.objects[index].shape.world_from_object;
        let object = &mut self.objects[index];
        object.filter.reset(&gripper_from_object);
        object.on_spots.clear();
        object.on_objects.clear();
    }

    /// The grasp became false: the object stays where the gripper left it until seen again.
    fn release(&mut self, index: usize) {
        self.grasp = Grasp::default();
        let object = &mut self.objects[index];
        let pose = object.shape.world_from_object;
        object.filter.reset(&pose);
        let pose = priors::upright_prior(self.config.filter.upright_prior, pose);
        object.shape = Shape::new(pose, object.size_m);
    }

    /// `is_holding(g, o)` for the held object, else `is_gripper_empty(g)`.
    pub(crate) fn holding_triplets(&self, triplets: &mut BTreeSet<Triplet>) {
        let g = self.gripper_id.as_str();
        match self.grasp.held {
            Some(index) => {
                triplets.insert(Triplet::binary(IS_HOLDING, g, &self.objects[index].id));
            }
            None => {
                triplets.insert(Triplet::unary(IS_GRIPPER_EMPTY, g));
            }
        }
    }
}

// ---- is_occupying_spot(o, s) and is_spot_empty(s) ----

impl SemanticNetwork {
    pub(crate) fn update_occupying(&mut self, t: f64, now: u64) {
        let hysteresis = self.config.hysteresis;
        let config = &self.config.is_occupying_spot;
        let dwell = config.dwell_s;
        let held = self.grasp.held;
        for (index, object) in self.objects.iter_mut().enumerate() {
            if held == Some(index) {
                continue;
            }
            let shape = &object.shape;
            for (spot, automaton) in &mut object.on_spots {
                let s = &self.spots[*spot];
                let level = geometry::spot_level(shape, &s.world_from_spot, s.half_m, config);
                automaton.step(t, level, hysteresis, dwell);
            }
            let c = shape.centre();
            let key = cell_key(self.cell_m, c.x, c.y);
            let immediate = now == 0 || object.first_seen_frame == now;
            for spot in self.spot_grid.near(key) {
                if object.on_spots.iter().any(|(known, _)| *known == spot) {
                    continue;
                }
                let s = &self.spots[spot];
                let level = geometry::spot_level(shape, &s.world_from_spot, s.half_m, config);
                let automaton = Automaton::first(t, level, immediate, hysteresis, dwell);
                if automaton.is_live() {
                    object.on_spots.push((spot, automaton));
                }
            }
            object.on_spots.retain(|(_, a)| a.is_live());
        }
    }

    /// `is_occupying_spot(o, s)` where its automaton is true; `is_spot_empty(s)` where none is.
    pub(crate) fn occupying_triplets(&self, triplets: &mut BTreeSet<Triplet>) {
        let mut occupied = vec![false; self.spots.len()];
        for object in &self.objects {
            for (spot, automaton) in &object.on_spots {
                if automaton.value {
                    occupied[*spot] = true;
                    triplets.insert(Triplet::binary(
                        IS_OCCUPYING_SPOT,
                        &object.id,
                        &self.spots[*spot].id,
                    ));
                }
            }
        }
        for (spot, occupied) in self.spots.iter().zip(&occupied) {
            if !occupied {
                triplets.insert(Triplet::unary(IS_SPOT_EMPTY, &spot.id));
            }
        }
    }
}

// ---- is_stacked_on(a, b) and is_clear_from_top(o) ----

impl SemanticNetwork {
    pub(crate) fn update_stacked(&mut self, t: f64, now: u64) {
        let hysteresis = self.config.hysteresis;
        let config = self.config.is_stacked_on.clone();
        let dwell = config.dwell_s;
        let held = self.grasp.held;
        let objects = &mut self.objects;
        self.grid.for_each_cell(|members, rows| {
            for &(_, upper) in members {
                if held == Some(upper) {
                    continue;
                }
                // Taken out and put back so the other objects can be read meanwhile; the
                // vector keeps its capacity, so nothing is allocated in a steady scene.
                let mut automata = std::mem::take(&mut objects[upper].on_objects);
                let a = &objects[upper].shape;
                for (lower, automaton) in &mut automata {
                    let level = geometry::stack_level(a, &objects[*lower].shape, &config);
                    automaton.step(t, level, hysteresis, dwell);
                }
                let c = a.centre();
                for &(_, lower) in rows.iter().flat_map(|row| row.iter()) {
                    let b = &objects[lower].shape;
                    // Resting on top means the centre is higher; this halves the pairs.
                    if lower == upper || c.z <= b.centre().z {
                        continue;
                    }
                    if automata.iter().any(|(known, _)| *known == lower) {
                        continue;
                    }
                    let level = geometry::stack_level(a, b, &config);
                    let immediate = now == 0
                        || objects[upper].first_seen_frame == now
                        || objects[lower].first_seen_frame == now;
                    let automaton = Automaton::first(t, level, immediate, hysteresis, dwell);
                    if automaton.is_live() {
                        automata.push((lower, automaton));
                    }
                }
                automata.retain(|(_, a)| a.is_live());
                objects[upper].on_objects = automata;
            }
        });
    }

    /// `is_stacked_on(a, b)` for the pairs directly on one another (see `priors.rs`);
    /// `is_clear_from_top(o)` for the objects none of them covers.
    pub(crate) fn stacked_triplets(
        &self,
        stacked: &BTreeSet<(usize, usize)>,
        triplets: &mut BTreeSet<Triplet>,
    ) {
        let mut covered = vec![false; self.objects.len()];
        for &(upper, lower) in stacked {
            covered[lower] = true;
            triplets.insert(Triplet::binary(
                IS_STACKED_ON,
                &self.objects[upper].id,
                &self.objects[lower].id,
            ));
        }
        for (object, covered) in self.objects.iter().zip(&covered) {
            if !covered {
                triplets.insert(Triplet::unary(IS_CLEAR_FROM_TOP, &object.id));
            }
        }
    }
}
