//! The cell's configuration (TOML, strict): table, robot, gripper, spots, objects, camera, physics.
//!
//! The paper's cell is embedded as the default (`config/paper-cell.toml`). Every other layout
//! is a file of the same shape; unknown fields are refused so that a typo is an error rather
//! than a silently ignored setting.

use crate::Error;
use geom::Pose;
use robotcode::GripperWiring;
use sensing::noise::{Camera, CameraNoise};
use sensing::{ClassDecl, Header, SpotDecl};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The paper's cell, as shipped.
pub const PAPER_CELL_TOML: &str = include_str!("../config/paper-cell.toml");

/// A pose in a configuration file: position in metres, quaternion `[x, y, z, w]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PoseConfig {
    pub p: [f64; 3],
    #[serde(default = "identity_q")]
    pub q: [f64; 4],
}

fn identity_q() -> [f64; 4] {
    [0.0, 0.0, 0.0, 1.0]
}

impl PoseConfig {
    /// The pose (quaternion normalised; validation has refused far-from-unit ones).
    pub fn pose(&self) -> Pose {
        geom::pose_from_pq(self.p, self.q)
    }
}

/// The whole cell.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CellConfig {
    pub name: String,
    pub table: TableConfig,
    pub robot: RobotConfig,
    pub gripper: GripperConfig,
    pub spots: Vec<SpotConfig>,
    pub classes: BTreeMap<String, ClassConfig>,
    pub objects: Vec<ObjectConfig>,
    /// The arrangement the cell starts in.
    pub initial: Vec<Placement>,
    pub camera: CameraConfig,
    pub physics: PhysicsConfig,
}

/// A horizontal table top; world z up.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TableConfig {
    /// Height of the table surface in the world frame.
    pub surface_z_m: f64,
    /// Centre of the table top (x, y).
    pub center_m: [f64; 2],
    /// Extent of the table top along world x and y.
    pub size_m: [f64; 2],
    pub friction: f64,
}

/// The arm: only what the simulator needs (base, reach, a rest pose).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    pub model: String,
    /// `world_from_base`.
    pub base: PoseConfig,
    /// Maximum distance from the base origin to the TCP.
    pub reach_m: f64,
    /// `world_from_tcp` at rest (start of every program and recording).
    pub home: PoseConfig,
    /// `world_from_tcp` out of the camera's view of the spots: where teachers take the arm
    /// before pressing start and stop, and where the study's task programs park it between
    /// skills (`[drl] park`), so that the gripper hides no marker when the scene is read.
    pub park: PoseConfig,
}

/// A parallel-finger gripper. Tool frame: origin at the TCP between the fingertips, z along the
/// approach direction, fingers closing along y, pads `finger_depth_m` wide along x.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GripperConfig {
    pub id: String,
    /// Gap between the pads when open.
    pub opening_m: f64,
    /// The widest object the closed fingers can hold.
    pub max_grasp_width_m: f64,
    /// Pad length from the fingertips back toward the flange (along −tool z).
    pub finger_length_m: f64,
    /// Pad width along tool x.
    pub finger_depth_m: f64,
    /// Pad thickness along tool y.
    pub finger_thickness_m: f64,
    /// Minimum overlap of pads and object along tool z for a grasp to hold.
    pub min_grip_depth_m: f64,
    /// The gripper's housing above the fingers as a box in the tool frame: extent along tool
    /// x, y and back along −tool z from the pads' end. With the fingers it hides from the
    /// camera the markers it hovers over (docs/robot-conventions.md §8: "systematic occlusion while
    /// the gripper holds the object or the arm passes in front").
    pub housing_m: [f64; 3],
    /// Which digital output(s) drive the valve: robotcode's gripper wiring, so that the
    /// simulator and the code generator read the same section (default: flange output 1,
    /// ON = close, monostable). Its outputs are a Doosan controller's (flange 1…6, control
    /// box 1…16).
    #[serde(default)]
    pub wiring: GripperWiring,
}

/// A spot: a place on the table with a rectangular footprint.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SpotConfig {
    pub id: String,
    /// `world_from_spot`, z up, on the table surface.
    pub pose: PoseConfig,
    pub size_m: [f64; 2],
}

/// An object class: its bounding box, the solid's shape inside it, and whether it is a
/// container (a tray whose floor parts rest on).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ClassConfig {
    /// Along the object's x, y, z; a cylinder's is `[diameter, diameter, height]`.
    pub size_m: [f64; 3],
    /// `"box"` (the default) or `"cylinder"` (upright: its axis along the object's z).
    #[serde(default, skip_serializing_if = "ShapeConfig::is_box")]
    pub shape: ShapeConfig,
    /// Set for a tray: an open box with this cavity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub container: Option<ContainerConfig>,
}

/// A class's solid shape in a cell file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeConfig {
    #[default]
    Box,
    Cylinder,
}

impl ShapeConfig {
    fn is_box(&self) -> bool {
        *self == ShapeConfig::Box
    }

    /// The recording header's shape.
    pub fn shape(self) -> sensing::Shape {
        match self {
            ShapeConfig::Box => sensing::Shape::Box,
            ShapeConfig::Cylinder => sensing::Shape::Cylinder,
        }
    }
}

/// A container's cavity (`[classes.NAME.container]`): the inner footprint along the object's
/// x and y, the depth from the rim down to the floor, and how many parts it holds.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ContainerConfig {
    pub inner_m: [f64; 2],
    pub depth_m: f64,
    pub capacity: u32,
}

impl ContainerConfig {
    /// The recording header's declaration.
    pub fn decl(&self) -> sensing::ContainerDecl {
        sensing::ContainerDecl {
            inner_m: self.inner_m,
            depth_m: self.depth_m,
            capacity: self.capacity,
        }
    }
}

/// One object in the cell.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectConfig {
    pub id: String,
    pub class: String,
    pub mass_kg: f64,
    pub friction: f64,
    /// A fixture: declared `"fixed": true` in the cell's recording header, so that no plan
    /// moves it or puts anything on it. Default false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub fixed: bool,
}

/// The camera: where it is, its frame rate and the noise of docs/robot-conventions.md §8 (the fields
/// of [`sensing::noise::CameraNoise`]).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CameraConfig {
    pub frame_rate_hz: f64,
    /// `world_from_camera`, OpenCV optical frame (z along the optical axis).
    pub pose: PoseConfig,
    /// Seeds the camera's static errors (per-object bias): a property of the cell's one camera,
    /// shared by every session in it; per-frame noise is seeded per session.
    pub calibration_seed: u64,
    pub sigma_lateral_m: f64,
    pub sigma_depth_m: f64,
    pub sigma_yaw_rad: f64,
    pub sigma_tilt_rad: f64,
    pub flip_probability: f64,
    pub dropout_probability: f64,
    pub bias_depth_max_m: f64,
    pub bias_lateral_max_m: f64,
}

impl CameraConfig {
    /// The noise model of this camera.
    pub fn noise(&self) -> CameraNoise {
        CameraNoise {
            sigma_lateral_m: self.sigma_lateral_m,
            sigma_depth_m: self.sigma_depth_m,
            sigma_yaw_rad: self.sigma_yaw_rad,
            sigma_tilt_rad: self.sigma_tilt_rad,
            flip_probability: self.flip_probability,
            dropout_probability: self.dropout_probability,
            bias_depth_max_m: self.bias_depth_max_m,
            bias_lateral_max_m: self.bias_lateral_max_m,
        }
    }

    /// The camera, deterministic for `seed`.
    pub fn camera(&self, seed: u64) -> Camera {
        Camera::new(self.noise(), self.pose.pose(), seed)
    }
}

/// The rigid-body integration.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicsConfig {
    /// The fixed step; every advance of time is a whole number of these.
    pub time_step_s: f64,
    pub solver_iterations: usize,
    pub gravity_m_per_s2: f64,
    /// Rapier's `length_unit`: its tolerances scale with it.
    pub length_unit_m: f64,
    /// Longest time settling may take before the world reports objects still moving.
    pub settle_max_s: f64,
}

/// Where one object rests: on a spot (directly on the table) or on another object.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    pub object: String,
    /// A spot id or an object id.
    pub on: String,
}

/// An arrangement of objects on spots and on each other (a scene, in symbolic terms).
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Deserialize, Serialize)]
pub struct Arrangement {
    /// Sorted by object id (see [`Arrangement::new`]).
    pub placements: Vec<Placement>,
}

impl Arrangement {
    /// An arrangement from placements, sorted by object id so equal arrangements compare equal.
    pub fn new(mut placements: Vec<Placement>) -> Arrangement {
        placements.sort();
        Arrangement { placements }
    }

    /// From stacks: `(spot, [bottom, …, top])`.
    pub fn from_stacks(stacks: &[(&str, &[&str])]) -> Arrangement {
        let mut placements = Vec::new();
        for (spot, objects) in stacks {
            let mut below = (*spot).to_string();
            for object in *objects {
                placements.push(Placement {
                    object: (*object).to_string(),
                    on: below.clone(),
                });
                below = (*object).to_string();
            }
        }
        Arrangement::new(placements)
    }

    /// What `object` rests on.
    pub fn support_of(&self, object: &str) -> Option<&str> {
        self.placements
            .iter()
            .find(|p| p.object == object)
            .map(|p| p.on.as_str())
    }

    /// What rests on `support`, if anything.
    pub fn on_top_of(&self, support: &str) -> Option<&str> {
        self.placements
            .iter()
            .find(|p| p.on == support)
            .map(|p| p.object.as_str())
    }

    /// The stack standing on `spot`, bottom first.
    pub fn stack_on(&self, spot: &str) -> Vec<String> {
        let mut stack = Vec::new();
        let mut below = spot.to_string();
        while let Some(above) = self.on_top_of(&below) {
            if stack.iter().any(|s: &String| s == above) || stack.len() > self.placements.len() {
                break; // a cycle: validation refuses these, never loop
            }
            stack.push(above.to_string());
            below = above.to_string();
        }
        stack
    }

    /// A compact description, `spot_a:[cube_red,cube_yellow] spot_b:[] …`, spots in the order given.
    pub fn describe(&self, spot_ids: &[String]) -> String {
        spot_ids
            .iter()
            .map(|s| format!("{s}:[{}]", self.stack_on(s).join(",")))
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// A validated cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    config: CellConfig,
}

impl Cell {
    /// The paper's cell (embedded).
    pub fn paper() -> Result<Cell, Error> {
        Cell::from_toml_str(PAPER_CELL_TOML, "paper-cell.toml (embedded)")
    }

    /// Parses and validates a cell file's text; `source` names it in errors, which read
    /// `FILE:LINE: field: message`.
    pub fn from_toml_str(text: &str, source: &str) -> Result<Cell, Error> {
        let config: CellConfig = toml::from_str(text).map_err(|e| {
            diag::FieldError::at_offset(text, source, e.span().map(|s| s.start), e.message().trim())
        })?;
        validate(&config).map_err(|(field, message)| {
            diag::FieldError::new(field, message).located(text, source)
        })?;
        Ok(Cell { config })
    }

    /// Reads a cell file.
    pub fn from_path(path: &Path) -> Result<Cell, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Config {
            source_name: path.display().to_string(),
            message: e.to_string(),
        })?;
        Cell::from_toml_str(&text, &path.display().to_string())
    }

    /// Validates a configuration built in code; `source` names it in errors.
    pub fn from_config(config: CellConfig, source: &str) -> Result<Cell, Error> {
        validate(&config).map_err(|(field, message)| diag::FieldError {
            source: Some(source.to_string()),
            ..diag::FieldError::new(field, message)
        })?;
        Ok(Cell { config })
    }

    pub fn config(&self) -> &CellConfig {
        &self.config
    }

    /// The recording header for this cell (gripper, spots in file order, classes, robot).
    pub fn header(&self) -> Header {
        let c = &self.config;
        Header {
            gripper_id: c.gripper.id.clone(),
            spots: c
                .spots
                .iter()
                .map(|s| SpotDecl {
                    id: s.id.clone(),
                    world_from_spot: s.pose.pose(),
                    size_m: s.size_m,
                })
                .collect(),
            classes: c
                .classes
                .iter()
                .map(|(name, class)| {
                    (
                        name.clone(),
                        ClassDecl {
                            shape: class.shape.shape(),
                            container: class.container.as_ref().map(ContainerConfig::decl),
                            ..ClassDecl::solid(class.size_m)
                        },
                    )
                })
                .collect(),
            robot: Some(c.robot.model.clone()),
            fixed_objects: c
                .objects
                .iter()
                .filter(|o| o.fixed)
                .map(|o| o.id.clone())
                .collect(),
        }
    }

    /// The arrangement the cell starts in.
    pub fn initial_arrangement(&self) -> Arrangement {
        Arrangement::new(self.config.initial.clone())
    }

    pub fn spot_ids(&self) -> Vec<String> {
        self.config.spots.iter().map(|s| s.id.clone()).collect()
    }

    pub fn object_ids(&self) -> Vec<String> {
        self.config.objects.iter().map(|o| o.id.clone()).collect()
    }

    pub fn spot(&self, id: &str) -> Option<&SpotConfig> {
        self.config.spots.iter().find(|s| s.id == id)
    }

    pub fn object(&self, id: &str) -> Option<&ObjectConfig> {
        self.config.objects.iter().find(|o| o.id == id)
    }

    /// Bounding-box size of an object (from its class).
    pub fn object_size(&self, id: &str) -> Option<[f64; 3]> {
        let object = self.object(id)?;
        self.config.classes.get(&object.class).map(|c| c.size_m)
    }

    /// The class of an object.
    pub fn class_of(&self, id: &str) -> Option<&ClassConfig> {
        let object = self.object(id)?;
        self.config.classes.get(&object.class)
    }

    /// The cavity of an object when it is a container.
    pub fn container(&self, id: &str) -> Option<&ContainerConfig> {
        self.class_of(id)?.container.as_ref()
    }

    /// Height above an object's centre of the surface what rests on it stands on: its top for
    /// a part, its floor for a container (what rests "on" a container is inside it).
    pub fn support_height_m(&self, id: &str) -> Option<f64> {
        let class = self.class_of(id)?;
        let height = class.size_m[2];
        Some(match &class.container {
            Some(c) => c.decl().floor_m(height) - height / 2.0,
            None => height / 2.0,
        })
    }

    /// A compact description like [`Arrangement::describe`], with each container's contents in
    /// braces after it: `bay_1:[tray_1{cylinder_1}] spot_a:[cube_1,cube_2]`.
    pub fn describe(&self, arrangement: &Arrangement) -> String {
        self.config
            .spots
            .iter()
            .map(|s| {
                let mut items = Vec::new();
                let mut below = s.id.clone();
                let mut seen = 0;
                while let Some(above) = arrangement.on_top_of(&below) {
                    seen += 1;
                    if seen > arrangement.placements.len() {
                        break; // a cycle: validation refuses these, never loop
                    }
                    if self.container(above).is_some() {
                        let inside: Vec<&str> = arrangement
                            .placements
                            .iter()
                            .filter(|p| p.on == above)
                            .map(|p| p.object.as_str())
                            .collect();
                        items.push(format!("{above}{{{}}}", inside.join(",")));
                        break;
                    }
                    items.push(above.to_string());
                    below = above.to_string();
                }
                format!("{}:[{}]", s.id, items.join(","))
            })
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Checks an arrangement against this cell: every object placed exactly once, supports
    /// exist, no cycles, at most one thing directly on each support, containers on spots
    /// holding parts up to their capacity.
    pub fn check_arrangement(&self, arrangement: &Arrangement) -> Result<(), Error> {
        check_arrangement(&self.config, &arrangement.placements).map_err(|message| {
            Error::Arrangement {
                arrangement: format!("{:?}", arrangement.placements),
                message,
            }
        })
    }

    /// World pose of every object's centre when `arrangement` is built exactly (objects upright,
    /// centred, yaw of the spot), sorted by object id.
    pub fn arrangement_poses(
        &self,
        arrangement: &Arrangement,
    ) -> Result<Vec<(String, Pose)>, Error> {
        self.check_arrangement(arrangement)?;
        let mut poses: BTreeMap<String, Pose> = BTreeMap::new();
        let lift = |height: f64| geom::nalgebra::Translation3::new(0.0, 0.0, height / 2.0);
        for spot in &self.config.spots {
            // Bottom surface pose of the next object in the stack.
            let mut world_from_base = spot.pose.pose();
            for object in arrangement.stack_on(&spot.id) {
                let height = self.object_size(&object).map_or(0.0, |s| s[2]);
                let world_from_object = world_from_base * lift(height);
                poses.insert(object.clone(), world_from_object);
                if self.container(&object).is_some() {
                    // Its parts stand on its floor, one per slot in object id order; nothing
                    // stands on them (check_arrangement).
                    let inside = arrangement.placements.iter().filter(|p| p.on == object);
                    for (slot, part) in inside.enumerate() {
                        let Some(world_from_slot) =
                            self.slot_pose(&object, world_from_object, slot)
                        else {
                            continue;
                        };
                        let part_height = self.object_size(&part.object).map_or(0.0, |s| s[2]);
                        poses.insert(part.object.clone(), world_from_slot * lift(part_height));
                    }
                    break;
                }
                let up = self.support_height_m(&object).unwrap_or(height / 2.0);
                world_from_base =
                    world_from_object * geom::nalgebra::Translation3::new(0.0, 0.0, up);
            }
        }
        Ok(poses.into_iter().collect())
    }

    /// Where slot `slot` of container `id` (its centre at `world_from_container`) is: on its
    /// floor, the inner footprint's x cut into `capacity` equal lengths, each slot at the middle
    /// of one, first at −x (docs/simulator.md). `None` for a part or a slot past the capacity.
    pub fn slot_pose(&self, id: &str, world_from_container: Pose, slot: usize) -> Option<Pose> {
        let class = self.class_of(id)?;
        let cavity = class.container.as_ref()?;
        let n = cavity.capacity as usize;
        if slot >= n {
            return None;
        }
        let pitch = cavity.inner_m[0] / n as f64;
        let x = -cavity.inner_m[0] / 2.0 + (slot as f64 + 0.5) * pitch;
        let z = cavity.decl().floor_m(class.size_m[2]) - class.size_m[2] / 2.0;
        Some(world_from_container * geom::nalgebra::Translation3::new(x, 0.0, z))
    }

    /// The first slot of container `id` (at `world_from_container`) with no part's centre over
    /// it among `parts` (world poses): where the next part goes.
    pub fn free_slot(
        &self,
        id: &str,
        world_from_container: Pose,
        parts: &[Pose],
    ) -> Option<(usize, Pose)> {
        let cavity = self.container(id)?;
        let half = cavity.inner_m[0] / cavity.capacity as f64 / 2.0;
        (0..cavity.capacity as usize).find_map(|slot| {
            let at = self.slot_pose(id, world_from_container, slot)?;
            let taken = parts.iter().any(|p| {
                let local = at.inverse_transform_point(&p.translation.vector.into());
                local.x.abs() < half && local.y.abs() < cavity.inner_m[1] / 2.0
            });
            (!taken).then_some((slot, at))
        })
    }
}

fn finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

fn check_pose(field: &str, pose: &PoseConfig) -> Result<(), (String, String)> {
    if !finite(&pose.p) || !finite(&pose.q) {
        return Err((field.to_string(), "non-finite number".to_string()));
    }
    let norm = pose.q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if (norm - 1.0).abs() > 1e-3 {
        return Err((
            format!("{field}.q"),
            format!("quaternion norm {norm} is not 1"),
        ));
    }
    Ok(())
}

fn positive(field: &str, value: f64) -> Result<(), (String, String)> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err((
            field.to_string(),
            format!("must be a positive number, got {value}"),
        ))
    }
}

fn unit_interval(field: &str, value: f64) -> Result<(), (String, String)> {
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err((field.to_string(), format!("must be in [0, 1], got {value}")))
    }
}

fn non_negative(field: &str, value: f64) -> Result<(), (String, String)> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err((field.to_string(), format!("must be ≥ 0, got {value}")))
    }
}

fn validate(c: &CellConfig) -> Result<(), (String, String)> {
    if !c.table.surface_z_m.is_finite() || !finite(&c.table.center_m) {
        return Err(("table".into(), "non-finite number".into()));
    }
    positive("table.size_m[0]", c.table.size_m[0])?;
    positive("table.size_m[1]", c.table.size_m[1])?;
    non_negative("table.friction", c.table.friction)?;

    check_pose("robot.base", &c.robot.base)?;
    check_pose("robot.home", &c.robot.home)?;
    positive("robot.reach_m", c.robot.reach_m)?;
    let base = geom::nalgebra::Vector3::from(c.robot.base.p);
    let out_of_reach =
        |p: &[f64; 3]| (geom::nalgebra::Vector3::from(*p) - base).norm() > c.robot.reach_m;
    check_pose("robot.park", &c.robot.park)?;
    for (field, pose) in [("robot.home", &c.robot.home), ("robot.park", &c.robot.park)] {
        if out_of_reach(&pose.p) || pose.p[2] <= c.table.surface_z_m {
            return Err((
                field.into(),
                "must be within robot.reach_m of the base and above the table".into(),
            ));
        }
    }

    let g = &c.gripper;
    if g.id.is_empty() {
        return Err(("gripper.id".into(), "empty id".into()));
    }
    positive("gripper.opening_m", g.opening_m)?;
    positive("gripper.max_grasp_width_m", g.max_grasp_width_m)?;
    if g.max_grasp_width_m > g.opening_m {
        return Err((
            "gripper.max_grasp_width_m".into(),
            "larger than the opening".into(),
        ));
    }
    positive("gripper.finger_length_m", g.finger_length_m)?;
    positive("gripper.finger_depth_m", g.finger_depth_m)?;
    positive("gripper.finger_thickness_m", g.finger_thickness_m)?;
    non_negative("gripper.min_grip_depth_m", g.min_grip_depth_m)?;
    for (k, v) in g.housing_m.iter().enumerate() {
        non_negative(&format!("gripper.housing_m[{k}]"), *v)?;
    }
    if g.min_grip_depth_m > g.finger_length_m {
        return Err((
            "gripper.min_grip_depth_m".into(),
            "longer than the fingers".into(),
        ));
    }
    g.wiring
        .validate_within(&robotcode::drl::DRL_BANKS)
        .map_err(|e| ("gripper.wiring".to_string(), e.to_string()))?;
    let mut ids = BTreeSet::new();
    ids.insert(g.id.clone());
    for (i, s) in c.spots.iter().enumerate() {
        let field = format!("spots[{i}]");
        if s.id.is_empty() || !ids.insert(s.id.clone()) {
            return Err((
                format!("{field}.id"),
                format!("empty or duplicate id {:?}", s.id),
            ));
        }
        check_pose(&format!("{field}.pose"), &s.pose)?;
        positive(&format!("{field}.size_m[0]"), s.size_m[0])?;
        positive(&format!("{field}.size_m[1]"), s.size_m[1])?;
        // A spot off the table or out of reach would only fail later, in the physics or at the
        // first move, without naming the field.
        let [x, y, z] = s.pose.p;
        if (z - c.table.surface_z_m).abs() > 1e-6 {
            return Err((
                format!("{field}.pose.p"),
                format!(
                    "z = {z} is not on the table surface (table.surface_z_m = {})",
                    c.table.surface_z_m
                ),
            ));
        }
        let inside = (x - c.table.center_m[0]).abs() <= c.table.size_m[0] / 2.0
            && (y - c.table.center_m[1]).abs() <= c.table.size_m[1] / 2.0;
        if !inside {
            return Err((format!("{field}.pose.p"), "outside the table".into()));
        }
        if out_of_reach(&s.pose.p) {
            return Err((
                format!("{field}.pose.p"),
                format!(
                    "farther than robot.reach_m = {} m from the robot base",
                    c.robot.reach_m
                ),
            ));
        }
    }
    for (name, class) in &c.classes {
        for (k, v) in class.size_m.iter().enumerate() {
            positive(&format!("classes.{name}.size_m[{k}]"), *v)?;
        }
        if class.shape == ShapeConfig::Cylinder && (class.size_m[0] - class.size_m[1]).abs() > 1e-9
        {
            return Err((
                format!("classes.{name}.size_m"),
                format!(
                    "a cylinder's size is [diameter, diameter, height]: {} ≠ {}",
                    class.size_m[0], class.size_m[1]
                ),
            ));
        }
        if let Some(container) = &class.container {
            let field = format!("classes.{name}.container");
            if class.shape != ShapeConfig::Box {
                return Err((
                    format!("classes.{name}.shape"),
                    "a container is an open box: its shape must be \"box\"".into(),
                ));
            }
            for k in 0..2 {
                let inner = container.inner_m[k];
                positive(&format!("{field}.inner_m[{k}]"), inner)?;
                if inner >= class.size_m[k] {
                    return Err((
                        format!("{field}.inner_m[{k}]"),
                        format!(
                            "the inner footprint must be smaller than the outer size: {inner} ≥ {}",
                            class.size_m[k]
                        ),
                    ));
                }
            }
            positive(&format!("{field}.depth_m"), container.depth_m)?;
            if container.depth_m >= class.size_m[2] {
                return Err((
                    format!("{field}.depth_m"),
                    format!(
                        "must be less than the outer height {} (the rest is the floor)",
                        class.size_m[2]
                    ),
                ));
            }
            // Parts stand in slots along the cavity's x (docs/simulator.md): every part class
            // must fit one slot, whichever way it is turned about z.
            if container.capacity == 0 {
                return Err((format!("{field}.capacity"), "must be at least 1".into()));
            }
            let widest = c
                .classes
                .iter()
                .filter(|(_, k)| k.container.is_none())
                .map(|(part, k)| (part, k.size_m[0].max(k.size_m[1])))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((part, width)) = widest {
                let pitch = container.inner_m[0] / container.capacity as f64;
                if width > pitch + 1e-9 || width > container.inner_m[1] + 1e-9 {
                    let fits = (container.inner_m[0] / width + 1e-9).floor() as u32;
                    return Err((
                        format!("{field}.capacity"),
                        format!(
                            "{} parts do not fit: slots along inner_m[0] = {} m are {pitch:.4} m wide, a {part} is {width} m across ({})",
                            container.capacity,
                            container.inner_m[0],
                            if width > container.inner_m[1] + 1e-9 {
                                format!("wider than inner_m[1] = {} m", container.inner_m[1])
                            } else {
                                format!("at most {fits} fit")
                            }
                        ),
                    ));
                }
            }
        }
    }
    if c.objects.is_empty() {
        return Err(("objects".into(), "the cell has no objects".into()));
    }
    for (i, o) in c.objects.iter().enumerate() {
        let field = format!("objects[{i}]");
        if o.id.is_empty() || !ids.insert(o.id.clone()) {
            return Err((
                format!("{field}.id"),
                format!("empty or duplicate id {:?}", o.id),
            ));
        }
        if !c.classes.contains_key(&o.class) {
            return Err((
                format!("{field}.class"),
                format!("undeclared class {:?}", o.class),
            ));
        }
        positive(&format!("{field}.mass_kg"), o.mass_kg)?;
        non_negative(&format!("{field}.friction"), o.friction)?;
    }
    check_arrangement(c, &c.initial).map_err(|m| ("initial".to_string(), m))?;

    let cam = &c.camera;
    positive("camera.frame_rate_hz", cam.frame_rate_hz)?;
    check_pose("camera.pose", &cam.pose)?;
    non_negative("camera.sigma_lateral_m", cam.sigma_lateral_m)?;
    non_negative("camera.sigma_depth_m", cam.sigma_depth_m)?;
    non_negative("camera.sigma_yaw_rad", cam.sigma_yaw_rad)?;
    non_negative("camera.sigma_tilt_rad", cam.sigma_tilt_rad)?;
    unit_interval("camera.flip_probability", cam.flip_probability)?;
    unit_interval("camera.dropout_probability", cam.dropout_probability)?;
    non_negative("camera.bias_depth_max_m", cam.bias_depth_max_m)?;
    non_negative("camera.bias_lateral_max_m", cam.bias_lateral_max_m)?;

    let ph = &c.physics;
    positive("physics.time_step_s", ph.time_step_s)?;
    if ph.time_step_s > 0.05 {
        return Err(("physics.time_step_s".into(), "larger than 50 ms".into()));
    }
    if ph.solver_iterations == 0 || ph.solver_iterations > 64 {
        return Err(("physics.solver_iterations".into(), "must be 1…64".into()));
    }
    non_negative("physics.gravity_m_per_s2", ph.gravity_m_per_s2)?;
    positive("physics.length_unit_m", ph.length_unit_m)?;
    positive("physics.settle_max_s", ph.settle_max_s)?;
    if cam.frame_rate_hz * ph.time_step_s > 1.0 {
        return Err((
            "camera.frame_rate_hz".into(),
            "faster than the physics step".into(),
        ));
    }
    Ok(())
}

fn check_arrangement(c: &CellConfig, placements: &[Placement]) -> Result<(), String> {
    let capacity_of = |id: &str| {
        c.objects
            .iter()
            .find(|o| o.id == id)
            .and_then(|o| c.classes.get(&o.class))
            .and_then(|class| class.container.as_ref())
            .map(|k| k.capacity)
    };
    let objects: BTreeSet<&str> = c.objects.iter().map(|o| o.id.as_str()).collect();
    let spots: BTreeSet<&str> = c.spots.iter().map(|s| s.id.as_str()).collect();
    let mut placed = BTreeSet::new();
    let mut supports = BTreeSet::new();
    for p in placements {
        if !objects.contains(p.object.as_str()) {
            return Err(format!("unknown object {:?}", p.object));
        }
        if !placed.insert(p.object.as_str()) {
            return Err(format!("{} is placed twice", p.object));
        }
        if !objects.contains(p.on.as_str()) && !spots.contains(p.on.as_str()) {
            return Err(format!(
                "{} is on {:?}, which is neither a spot nor an object",
                p.object, p.on
            ));
        }
        if p.on == p.object {
            return Err(format!("{} is on itself", p.object));
        }
        // A container holds up to its capacity, side by side in its slots.
        if !supports.insert(p.on.as_str()) && capacity_of(p.on.as_str()).is_none() {
            return Err(format!("two objects rest directly on {}", p.on));
        }
    }
    for (container, capacity) in c.objects.iter().filter_map(|o| {
        let class = c.classes.get(&o.class)?;
        Some((o.id.as_str(), class.container.as_ref()?.capacity))
    }) {
        let inside = placements.iter().filter(|p| p.on == container).count();
        if inside > capacity as usize {
            return Err(format!(
                "{container} holds {inside} parts, more than its capacity {capacity}"
            ));
        }
    }
    let is_container = |id: &str| capacity_of(id).is_some();
    for p in placements {
        // A container stands on a spot; what is inside one holds nothing up.
        if is_container(&p.object) && !spots.contains(p.on.as_str()) {
            return Err(format!(
                "{} is a container: it stands on a spot, not on {}",
                p.object, p.on
            ));
        }
        let below = placements.iter().find(|q| q.object == p.on);
        if let Some(below) = below.filter(|q| is_container(&q.on)) {
            return Err(format!(
                "{} rests on {}, which is inside {}: nothing is stacked on a part in a container",
                p.object, p.on, below.on
            ));
        }
    }
    for o in &objects {
        if !placed.contains(o) {
            return Err(format!("{o} is not placed"));
        }
    }
    // Every chain must end on a spot (no cycles).
    for p in placements {
        let mut on = p.on.as_str();
        let mut hops = 0;
        while !spots.contains(on) {
            hops += 1;
            if hops > placements.len() {
                return Err(format!(
                    "{} is in a cycle of objects resting on each other",
                    p.object
                ));
            }
            on = placements
                .iter()
                .find(|q| q.object == on)
                .map(|q| q.on.as_str())
                .ok_or_else(|| format!("{on} is not placed"))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
