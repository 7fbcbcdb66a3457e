//! The semantic network G_k and its update G_{k+1} = h(G_k, y_k) (docs/method.md §1–2).
//!
//! Nodes: the gripper, the header's spots, every object ever seen. The predicates of Table 3
//! are grounded in `predicates.rs` (hysteresis automata, one per candidate), their candidates
//! come from the grid index in `grid.rs`, and the tabletop priors that shape a snapshot's poses
//! are in `priors.rs`; this file holds the nodes, the update and the snapshot.
//!
//! Perception: each object's pose is filtered over its last observations (see `filter.rs`).
//! An object missing from a frame keeps its last pose, so its predicates keep their state. A held
//! object is filtered in the gripper's frame and follows the gripper, seen or not; an object held
//! is neither occupying a spot nor stacked (its automata are cleared at the grasp).

use crate::config::NetworkConfig;
use crate::filter::PoseFilter;
use crate::geometry::Shape;
use crate::grid::{self, ObjectGrid, SpotGrid};
use crate::hysteresis::Automaton;
use crate::predicates::Grasp;
pub use crate::predicates::{
    IS_CLEAR_FROM_TOP, IS_GRIPPER_EMPTY, IS_HOLDING, IS_OCCUPYING_SPOT, IS_SPOT_EMPTY,
    IS_STACKED_ON,
};
use crate::priors;
use crate::triplet::{NodeInfo, NodeKind, Snapshot, Triplet};
use crate::vocab::{class_predicate, Vocabulary};
use geom::Pose;
use rustc_hash::FxBuildHasher;
use sensing::{Frame, Header};
use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};

/// rustc's FxHash: several times faster than SipHash on the short keys used here (ids), and
/// fixed, so nothing depends on per-process randomness. Not DoS-resistant, which a perception
/// stream on a robot cell does not need. No map here is ever iterated: lookups only.
type FixedMap<K, V> = HashMap<K, V, FxBuildHasher>;

/// One object node.
#[derive(Debug, Clone)]
pub(crate) struct ObjectState {
    pub id: String,
    pub class: String,
    pub size_m: [f64; 3],
    /// In the world while free, in the gripper frame while held.
    pub filter: PoseFilter,
    /// The current world estimate.
    pub shape: Shape,
    pub first_seen_frame: u64,
    /// Last frame in which this object was observed (to skip duplicates within a frame).
    pub seen_in_frame: Option<u64>,
    /// `is_occupying_spot(self, spot)` automata that are true or pending, by spot index.
    pub on_spots: Vec<(usize, Automaton)>,
    /// `is_stacked_on(self, lower)` automata that are true or pending, by object index.
    pub on_objects: Vec<(usize, Automaton)>,
}

/// A spot of the header, as the network uses it.
#[derive(Debug, Clone)]
pub(crate) struct Spot {
    pub id: String,
    pub world_from_spot: Pose,
    pub half_m: [f64; 2],
}

/// The semantic network of one recording: update it frame by frame, read snapshots.
#[derive(Debug, Clone)]
pub struct SemanticNetwork {
    pub(crate) config: NetworkConfig,
    pub(crate) gripper_id: String,
    pub(crate) classes: BTreeMap<String, [f64; 3]>,
    pub(crate) spots: Vec<Spot>,
    /// The spots by the grid cells their footprint, grown by the leave margin, may reach.
    pub(crate) spot_grid: SpotGrid,
    /// Ids that objects may not take (the gripper's and the spots').
    pub(crate) reserved_ids: HashSet<String, FxBuildHasher>,
    /// The header's fixtures: object ids declared fixed, and classes declared fixed.
    pub(crate) fixed_objects: BTreeSet<String>,
    pub(crate) fixed_classes: BTreeSet<String>,

    pub(crate) objects: Vec<ObjectState>,
    pub(crate) object_index: FixedMap<String, usize>,
    pub(crate) world_from_gripper: Pose,
    pub(crate) gripper_closed: bool,
    pub(crate) time_s: f64,
    pub(crate) frames: u64,
    pub(crate) ignored_observations: u64,

    pub(crate) grasp: Grasp,

    pub(crate) cell_m: f64,
    pub(crate) grid: ObjectGrid,
}

impl SemanticNetwork {
    /// An empty network for a recording's header: the gripper and the spots, no objects yet.
    /// A spot whose id repeats the gripper's or an earlier spot's is left out (the reader rejects
    /// such headers; here it must simply not break the node map).
    pub fn new(header: &Header, config: &NetworkConfig) -> Self {
        let classes: BTreeMap<String, [f64; 3]> = header
            .classes
            .iter()
            .map(|(name, decl)| (name.clone(), decl.size_m))
            .collect();
        let mut reserved_ids = HashSet::default();
        reserved_ids.insert(header.gripper_id.clone());
        let mut spots = Vec::new();
        for decl in &header.spots {
            let finite = decl
                .world_from_spot
                .translation
                .vector
                .iter()
                .all(|v| v.is_finite())
                && decl
                    .world_from_spot
                    .rotation
                    .coords
                    .iter()
                    .all(|v| v.is_finite());
            if !finite || !reserved_ids.insert(decl.id.clone()) {
                continue;
            }
            let half_m = decl
                .size_m
                .map(|s| if s.is_finite() { s.abs() / 2.0 } else { 0.0 });
            spots.push(Spot {
                id: decl.id.clone(),
                world_from_spot: decl.world_from_spot,
                half_m,
            });
        }

        // The cell must hold every candidate pair within the 3 × 3 neighbourhood: two boxes
        let cell_m = grid::cell_size_m(&classes, config);

        let mut network = SemanticNetwork {
            config: config.clone(),
            gripper_id: header.gripper_id.clone(),
            classes,
            spots,
            spot_grid: SpotGrid::default(),
            reserved_ids,
            fixed_objects: header.fixed_objects.clone(),
            fixed_classes: header
                .classes
                .iter()
                .filter(|(_, c)| c.fixed)
                .map(|(name, _)| name.clone())
                .collect(),
            objects: Vec::new(),
            object_index: FixedMap::default(),
            world_from_gripper: Pose::identity(),
            gripper_closed: false,
            time_s: 0.0,
            frames: 0,
            ignored_observations: 0,
            grasp: Grasp::default(),
            cell_m,
            grid: ObjectGrid::default(),
        };
        network.index_spots();
        network
    }

    /// Puts each spot in every cell its footprint, grown by the leave margin, touches.
    fn index_spots(&mut self) {
        let margin = (-self.config.is_occupying_spot.inside_leave_m).max(0.0);
        for (index, spot) in self.spots.iter().enumerate() {
            let radius = (spot.half_m[0].powi(2) + spot.half_m[1].powi(2)).sqrt() + margin;
            let c = spot.world_from_spot.translation.vector;
            self.spot_grid.insert(self.cell_m, index, &c, radius);
        }
    }

    /// The configuration in use.
    pub fn config(&self) -> &NetworkConfig {
        &self.config
    }

    /// Number of frames applied so far.
    pub fn frame_count(&self) -> u64 {
        self.frames
    }

    /// Time of the last frame applied, seconds.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Observations skipped so far: non-finite poses, ids of the gripper or a spot, and
    /// repeated ids within a frame (the first one counts).
    pub fn ignored_observations(&self) -> u64 {
        self.ignored_observations
    }

    /// The predicate vocabulary this network grounds (Table 3).
    pub fn vocabulary(&self) -> Vocabulary {
        Vocabulary::table3()
    }

    /// h(G_k, y_k): applies one sensing frame.
    pub fn update(&mut self, frame: &Frame) {
        let now = self.frames;
        // Time never goes backwards here, whatever the frame says: the dwell stays meaningful.
        if frame.t.is_finite() && (now == 0 || frame.t >= self.time_s) {
            self.time_s = frame.t;
        }
        let t = self.time_s;
        if is_finite_pose(&frame.world_from_gripper) {
            self.world_from_gripper = frame.world_from_gripper;
        }
        self.gripper_closed = frame.gripper_closed;

        self.absorb_observations(frame, now);
        self.refresh_held_shape();
        self.grid
            .rebuild(self.cell_m, self.objects.iter().map(|o| o.shape.centre()));
        self.update_grasp(t, now);
        self.update_occupying(t, now);
        self.update_stacked(t, now);
        self.frames += 1;
    }

    /// Feeds each observation to its object's filter (creating objects seen for the first time).
    fn absorb_observations(&mut self, frame: &Frame, now: u64) {
        let window = self.config.filter.window;
        let jump = self.config.filter.reset_jump_m;
        let upright = self.config.filter.upright_prior;
        for obs in &frame.objects {
            if !is_finite_pose(&obs.world_from_object) {
                self.ignored_observations += 1;
                continue;
            }
            let index = match self.object_index.get(obs.id.as_str()) {
                Some(&index) => index,
                // Reserved ids never enter the index, so only new ids need the check.
                None if self.reserved_ids.contains(&obs.id) => {
                    self.ignored_observations += 1;
                    continue;
                }
                None => {
                    let size_m = self.class_size(&obs.class);
                    let pose = priors::upright_prior(upright, obs.world_from_object);
                    let index = self.objects.len();
                    self.objects.push(ObjectState {
                        id: obs.id.clone(),
                        class: obs.class.clone(),
                        size_m,
                        filter: PoseFilter::new(window, &obs.world_from_object),
                        shape: Shape::new(pose, size_m),
                        first_seen_frame: now,
                        seen_in_frame: Some(now),
                        on_spots: Vec::new(),
                        on_objects: Vec::new(),
                    });
                    self.object_index.insert(obs.id.clone(), index);
                    continue;
                }
            };
            let held = self.grasp.held == Some(index);
            let size_m = if self.objects[index].class == obs.class {
                None
            } else {
                Some(self.class_size(&obs.class))
            };
            let world_from_gripper = self.world_from_gripper;
            let object = &mut self.objects[index];
            if object.seen_in_frame == Some(now) {
                self.ignored_observations += 1;
                continue;
            }
            object.seen_in_frame = Some(now);
            if let Some(size_m) = size_m {
                object.class = obs.class.clone();
                object.size_m = size_m;
            }
            if held {
                let gripper_from_object = world_from_gripper.inverse() * obs.world_from_object;
                object.filter.push(&gripper_from_object, jump);
            } else {
                object.filter.push(&obs.world_from_object, jump);
                let pose = priors::upright_prior(upright, *object.filter.estimate());
                object.shape = Shape::new(pose, object.size_m);
            }
        }
    }

    /// A held object follows the gripper every frame, seen or not.
    fn refresh_held_shape(&mut self) {
        if let Some(index) = self.grasp.held {
            let world_from_gripper = self.world_from_gripper;
            let object = &mut self.objects[index];
            let pose = world_from_gripper * object.filter.estimate();
            object.shape = Shape::new(pose, object.size_m);
        }
    }

    fn class_size(&self, class: &str) -> [f64; 3] {
        // An undeclared class (the reader rejects it; code may not) is a point: it can be held
        // and placed, but offers no footprint to stack on.
        self.classes.get(class).copied().unwrap_or([0.0; 3])
    }

    /// G_k as a value: every node with its class and pose, every triplet true now (class
    /// predicates included).
    pub fn snapshot(&self) -> Snapshot {
        let mut nodes = BTreeMap::new();
        let mut triplets = BTreeSet::new();
        let g = self.gripper_id.as_str();
        nodes.insert(
            g.to_string(),
            NodeInfo {
                kind: NodeKind::Gripper,
                class: "gripper".to_string(),
                world_from_node: self.world_from_gripper,
            },
        );
        triplets.insert(Triplet::unary(&class_predicate("gripper"), g));
        for spot in &self.spots {
            nodes.insert(
                spot.id.clone(),
                NodeInfo {
                    kind: NodeKind::Spot,
                    class: "spot".to_string(),
                    world_from_node: spot.world_from_spot,
                },
            );
            triplets.insert(Triplet::unary(&class_predicate("spot"), &spot.id));
        }
        let stacked = self.directly_stacked();
        let resting_z = self.support_heights(&stacked);
        for (object, z) in self.objects.iter().zip(&resting_z) {
            let mut world_from_node = object.shape.world_from_object;
            if let Some(z) = z {
                world_from_node.translation.z = *z;
            }
            nodes.insert(
                object.id.clone(),
                NodeInfo {
                    kind: NodeKind::Object,
                    class: object.class.clone(),
                    world_from_node,
                },
            );
            triplets.insert(Triplet::unary(&class_predicate("object"), &object.id));
            triplets.insert(Triplet::unary(&class_predicate(&object.class), &object.id));
        }

        self.holding_triplets(&mut triplets);
        self.occupying_triplets(&mut triplets);
        self.stacked_triplets(&stacked, &mut triplets);
        let fixed = self
            .objects
            .iter()
            .filter(|o| self.fixed_objects.contains(&o.id) || self.fixed_classes.contains(&o.class))
            .map(|o| o.id.clone())
            .collect();
        Snapshot {
            nodes,
            triplets,
            fixed,
        }
    }
}

fn is_finite_pose(pose: &Pose) -> bool {
    pose.translation.vector.iter().all(|v| v.is_finite())
        && pose.rotation.coords.iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests;
