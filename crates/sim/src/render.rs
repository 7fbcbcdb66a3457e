//! Camera images of the simulated cell (docs/rendering.md): a 1280×720 pinhole or plumb-bob
//! camera at the cell camera's pose sees the table with its spots painted, a printed marker on
//! each object's top face and one world marker on the table, lit by one light (Lambert), blurred
//! by the motion during the exposure, partly hidden by the gripper, with sensor noise; each image
//! comes with its ground truth (marker corners in pixels, `camera_from_marker`, how much of each
//! marker is visible). Also the text files `semskill perceive` reads (camera YAML, marker map,
//! robot log, button events), so that a rendered session is exactly what a real cell gives.
//!
//! Nothing here touches files: images and texts are returned as bytes and strings.

mod raster;

use crate::cell::Cell;
use crate::world::World;
use crate::Error;
use geom::nalgebra::{Point3, Translation3, Vector3};
use geom::Pose;
use rand::SeedableRng;
use rand_distr::Distribution;
use raster::{Canvas, Material, Pinhole, Quad};
use sensing::Event;
use std::fmt::Write as _;
use vision::Dictionary;

/// The ground truth of one camera frame, kept by the teacher's session for the renderer.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneState {
    /// Seconds since the recording began (the frame's time).
    pub t: f64,
    pub world_from_tcp: Pose,
    pub gripper_closed: bool,
    /// The gap between the finger pads, metres.
    pub finger_gap_m: f64,
    /// Every object: id, class, true pose.
    pub objects: Vec<(String, String, Pose)>,
    /// The button pressed in this frame.
    pub event: Option<Event>,
}

impl SceneState {
    pub(crate) fn of(world: &World, t: f64, event: Option<Event>) -> SceneState {
        let cell = world.cell();
        let g = &cell.config().gripper;
        let finger_gap_m = match world.held_object() {
            Some(held) => cell.object_size(held).map_or(0.0, |s| s[1]),
            None if world.gripper_closed() => 0.0,
            None => g.opening_m,
        };
        SceneState {
            t,
            world_from_tcp: world.world_from_tcp(),
            gripper_closed: world.gripper_closed(),
            finger_gap_m,
            objects: world.object_poses(),
            event,
        }
    }

    /// This state moved back toward `earlier` by `back` (0: this state, 1: `earlier`); objects
    /// only in one of the two stay where this state has them.
    fn toward(&self, earlier: &SceneState, back: f64) -> SceneState {
        let blend = |a: &Pose, b: &Pose| -> Pose {
            let p = a.translation.vector.lerp(&b.translation.vector, back);
            let q = a
                .rotation
                .try_slerp(&b.rotation, back, 1e-9)
                .unwrap_or(a.rotation);
            Pose::from_parts(Translation3::from(p), q)
        };
        let objects = self
            .objects
            .iter()
            .map(|(id, class, pose)| {
                let before = earlier.objects.iter().find(|(e, _, _)| e == id);
                let pose = before.map_or(*pose, |(_, _, b)| blend(pose, b));
                (id.clone(), class.clone(), pose)
            })
            .collect();
        SceneState {
            world_from_tcp: blend(&self.world_from_tcp, &earlier.world_from_tcp),
            objects,
            ..self.clone()
        }
    }
}

/// The camera's lens.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lens {
    /// Distortion-free (the paper's camera).
    Pinhole,
    /// ROS `plumb_bob` / OpenCV's model: k1, k2, p1, p2, k3.
    PlumbBob([f64; 5]),
}

impl Lens {
    /// A webcam-like barrel distortion.
    pub const WEBCAM: Lens = Lens::PlumbBob([-0.12, 0.05, 0.0005, -0.0003, 0.0]);

    fn coefficients(&self) -> [f64; 5] {
        match self {
            Lens::Pinhole => [0.0; 5],
            Lens::PlumbBob(k) => *k,
        }
    }

    /// Normalised image coordinates after distortion.
    fn distort(&self, x: f64, y: f64) -> (f64, f64) {
        let [k1, k2, p1, p2, k3] = self.coefficients();
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
        (
            x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
            y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y,
        )
    }

    /// The inverse of [`Lens::distort`] (fixed-point iteration, as OpenCV's `undistortPoints`).
    fn undistort(&self, xd: f64, yd: f64) -> (f64, f64) {
        let [k1, k2, p1, p2, k3] = self.coefficients();
        let (mut x, mut y) = (xd, yd);
        for _ in 0..30 {
            let r2 = x * x + y * y;
            let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
            let dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
            let dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
            x = (xd - dx) / radial;
            y = (yd - dy) / radial;
        }
        (x, y)
    }
}

/// The world marker: flat on the table, its pose known, so that `perceive` can find the camera.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldMarker {
    pub id: usize,
    /// Printed side, black border included, metres.
    pub size_m: f64,
    pub world_from_marker: Pose,
}

/// How the cell is rendered (docs/rendering.md). The camera's pose is the cell's camera pose.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderConfig {
    pub width: usize,
    pub height: usize,
    /// Focal lengths and principal point, pixels.
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    pub lens: Lens,
    pub dictionary: Dictionary,
    /// Printed side of each object's marker (black border included), centred on its top face.
    pub marker_size_m: f64,
    /// The cell's objects, in file order, carry markers `first_object_marker`, +1, …
    pub first_object_marker: usize,
    pub world_marker: WorldMarker,
    /// Samples per pixel, each at its own sub-pixel offset and instant of the exposure
    /// (anti-aliasing and motion blur at once).
    pub samples: usize,
    /// Fraction of the frame period the shutter is open (motion blur from the motion between
    /// the previous frame and this one).
    pub exposure: f64,
    /// Standard deviation of the sensor noise, grey levels (of 255).
    pub noise_sigma: f64,
    /// Direction toward the light, world frame.
    pub light: [f64; 3],
    pub ambient: f64,
    /// Seeds the sensor noise (with each image's index).
    pub seed: u64,
}

impl Default for RenderConfig {
    fn default() -> RenderConfig {
        RenderConfig {
            width: 1280,
            height: 720,
            fx: 1000.0,
            fy: 1000.0,
            cx: 639.5,
            cy: 359.5,
            lens: Lens::Pinhole,
            dictionary: Dictionary::Aruco4x4_50,
            marker_size_m: 0.04,
            first_object_marker: 1,
            world_marker: WorldMarker {
                id: 0,
                size_m: 0.08,
                world_from_marker: Pose::translation(0.75, 0.22, 0.0),
            },
            samples: 4,
            exposure: 0.5,
            noise_sigma: 1.5,
            light: [0.3, 0.2, 1.0],
            ambient: 0.35,
            seed: 1,
        }
    }
}

/// A marker in an image, as it truly is.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerTruth {
    pub id: usize,
    /// The object it is printed on (`None`: the world marker).
    pub object: Option<String>,
    /// Corners in pixels, OpenCV's order: top-left, top-right, bottom-right, bottom-left as
    /// printed (through the lens).
    pub corners: [[f64; 2]; 4],
    pub camera_from_marker: Pose,
    /// Fraction of the marker's area visible in the image (0: hidden, 1: all of it).
    pub visible: f64,
}

/// One rendered image: grey pixels, row-major, and its ground truth.
#[derive(Debug, Clone)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub pixels: Vec<u8>,
    pub markers: Vec<MarkerTruth>,
}

impl Image {
    /// The image as an 8-bit grey PNG.
    pub fn png(&self) -> Result<Vec<u8>, Error> {
        use image::ImageEncoder;
        let mut out = Vec::new();
        let encoder = image::codecs::png::PngEncoder::new_with_quality(
            &mut out,
            image::codecs::png::CompressionType::Fast,
            image::codecs::png::FilterType::Adaptive,
        );
        encoder
            .write_image(
                &self.pixels,
                self.width as u32,
                self.height as u32,
                image::ExtendedColorType::L8,
            )
            .map_err(|e| Error::Recording(format!("png: {e}")))?;
        Ok(out)
    }

    /// The ground truth as one JSON line: `semskill markers --json`'s shape (`image`,
    /// `markers[]` with `id`, `corners`, `camera_from_marker`) plus the time `t` and, per
    /// marker, `object` and `visible`.
    pub fn truth_json(&self, image: &str, t: f64) -> String {
        let mut s = format!(
            "{{\"image\": {}, \"t\": {}, \"markers\": [",
            quote(image),
            t
        );
        for (i, m) in self.markers.iter().enumerate() {
            if i > 0 {
                s.push_str(", ");
            }
            let corners: Vec<String> = m
                .corners
                .iter()
                .map(|c| format!("[{}, {}]", c[0], c[1]))
                .collect();
            let object = m.object.as_deref().map_or("null".to_string(), quote);
            let _ = write!(
                s,
                "{{\"id\": {}, \"object\": {object}, \"corners\": [{}], \"camera_from_marker\": {}, \"visible\": {}}}",
                m.id,
                corners.join(", "),
                pose_json(&m.camera_from_marker),
                m.visible
            );
        }
        s.push_str("]}");
        s
    }
}

fn quote(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// `{"p": [x, y, z], "q": [x, y, z, w]}`, the recording format's pose.
fn pose_json(pose: &Pose) -> String {
    let p = pose.translation.vector;
    let q = pose.rotation.coords;
    format!(
        "{{\"p\": [{}, {}, {}], \"q\": [{}, {}, {}, {}]}}",
        p.x, p.y, p.z, q.x, q.y, q.z, q.w
    )
}

fn pose_toml(pose: &Pose) -> String {
    let p = pose.translation.vector;
    let q = pose.rotation.coords;
    format!(
        "{{ p = [{}, {}, {}], q = [{}, {}, {}, {}] }}",
        p.x, p.y, p.z, q.x, q.y, q.z, q.w
    )
}

/// What is drawn for one marker, and where its truth comes from.
struct MarkerPlacement {
    id: usize,
    object: Option<String>,
    size_m: f64,
    /// The white label it is printed on (the top face, or one cell of quiet zone around it).
    label_m: f64,
    /// The label's outline: a square of `label_m`, a cylinder's top disc, a tray's floor.
    outline: Outline,
    world_from_marker: Pose,
}

/// The outline of a marker's white label, centred on the marker.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Outline {
    /// A square of side `label_m` (a box's top face, the world marker's quiet zone).
    Square,
    /// A disc of diameter `label_m` (a cylinder's top face).
    Disc,
    /// A rectangle along the marker's x and y (a container's floor), `label_m` its longer side.
    Rect([f64; 2]),
}

/// Segments around a cylinder: at 40 mm and 1 m, each chord is within 0.1 px of the circle.
const CYLINDER_SEGMENTS: usize = 48;

/// The marker an object carries (docs/rendering.md): its printed side, its label and
/// `object_from_marker`. A box's lies on its top face, a cylinder's on its top disc (small
/// enough for its corners to stay on the disc), a container's on the floor of its cavity.
fn object_marker(cell: &Cell, config: &RenderConfig, id: &str) -> (f64, f64, Outline, Pose) {
    let Some(class) = cell.class_of(id) else {
        let side = config.marker_size_m;
        return (side, side, Outline::Square, Pose::identity());
    };
    let [x, y, z] = class.size_m;
    if let Some(cavity) = &class.container {
        let [ix, iy] = cavity.inner_m;
        let floor = cavity.decl().floor_m(z) - z / 2.0;
        let side = config.marker_size_m.min(ix.min(iy));
        return (
            side,
            ix.max(iy),
            Outline::Rect([ix, iy]),
            Pose::translation(0.0, 0.0, floor),
        );
    }
    let top = Pose::translation(0.0, 0.0, z / 2.0);
    match class.shape {
        crate::cell::ShapeConfig::Cylinder => {
            // The marker's diagonal within 92 % of the diameter (a white rim around its corners),
            // its side rounded down to 0.1 mm as a printed size.
            let side = config.marker_size_m.min((6500.0 * x).floor() / 10_000.0);
            (side, x, Outline::Disc, top)
        }
        crate::cell::ShapeConfig::Box => (config.marker_size_m, x.min(y), Outline::Square, top),
    }
}

/// A cell's renderer: the camera, the materials, and the lens remap (plumb-bob only).
pub struct Renderer {
    cell: Cell,
    config: RenderConfig,
    world_from_camera: Pose,
    /// The undistorted canvas is larger by this many pixels on every side.
    margin: usize,
    /// Per output pixel, where it samples the undistorted canvas (plumb-bob only).
    remap: Option<Vec<[f32; 2]>>,
    /// Marker cells (bordered) per object, in cell order, then the world marker's.
    object_markers: Vec<(String, usize, Vec<bool>)>,
    world_cells: Vec<bool>,
}

impl Renderer {
    pub fn new(cell: &Cell, config: RenderConfig) -> Result<Renderer, Error> {
        let invalid = |field: &str, message: String| Error::Invalid {
            source_name: "render".into(),
            field: field.into(),
            message,
        };
        if config.width == 0 || config.height == 0 || config.width > 8192 || config.height > 8192 {
            return Err(invalid("size", "1 to 8192 pixels a side".into()));
        }
        if !(1..=64).contains(&config.samples) {
            return Err(invalid("samples", "1 to 64 per pixel".into()));
        }
        let n = config.dictionary.size();
        let cells_of = |id: usize, what: &str| {
            config
                .dictionary
                .cells(id)
                .map(|c| raster::bordered(&c, n))
                .ok_or_else(|| {
                    invalid(
                        "markers",
                        format!(
                            "{what}: dictionary {} has no marker {id}",
                            config.dictionary.name()
                        ),
                    )
                })
        };
        let mut object_markers = Vec::new();
        for (i, id) in cell.object_ids().into_iter().enumerate() {
            let marker = config.first_object_marker + i;
            if marker == config.world_marker.id {
                return Err(invalid(
                    "markers",
                    format!("{id}'s marker {marker} is the world marker"),
                ));
            }
            let cells = cells_of(marker, &id)?;
            object_markers.push((id, marker, cells));
        }
        let world_cells = cells_of(config.world_marker.id, "the world marker")?;
        let world_from_camera = cell.config().camera.pose.pose();
        let (margin, remap) = match config.lens {
            Lens::Pinhole => (0, None),
            lens @ Lens::PlumbBob(_) => {
                let mut map = Vec::with_capacity(config.width * config.height);
                let mut reach = 0.0_f64;
                for v in 0..config.height {
                    for u in 0..config.width {
                        let xd = (u as f64 - config.cx) / config.fx;
                        let yd = (v as f64 - config.cy) / config.fy;
                        let (x, y) = lens.undistort(xd, yd);
                        let (su, sv) = (x * config.fx + config.cx, y * config.fy + config.cy);
                        reach = reach
                            .max(-su)
                            .max(-sv)
                            .max(su - config.width as f64)
                            .max(sv - config.height as f64);
                        map.push([su as f32, sv as f32]);
                    }
                }
                let margin = (reach.max(0.0).ceil() as usize + 2).min(1024);
                for m in &mut map {
                    m[0] += margin as f32;
                    m[1] += margin as f32;
                }
                (margin, Some(map))
            }
        };
        Ok(Renderer {
            cell: cell.clone(),
            config,
            world_from_camera,
            margin,
            remap,
            object_markers,
            world_cells,
        })
    }

    pub fn config(&self) -> &RenderConfig {
        &self.config
    }

    /// Renders `now` (blurred by the motion since `previous`, the frame before it) as image
    /// number `index` (which seeds its noise).
    pub fn render(&self, previous: Option<&SceneState>, now: &SceneState, index: u64) -> Image {
        let c = &self.config;
        let (w, h) = (c.width + 2 * self.margin, c.height + 2 * self.margin);
        let lens = Pinhole {
            fx: c.fx,
            fy: c.fy,
            cx: c.cx + self.margin as f64,
            cy: c.cy + self.margin as f64,
        };
        let mut sum = vec![0.0_f32; w * h];
        let mut tags = Vec::new();
        let mut own = Vec::new();
        let mut quads = Vec::new();
        let mut materials = Vec::new();
        for k in 0..c.samples {
            // Each sample its own instant in the exposure and its own sub-pixel position.
            let back = c.exposure * (k as f64 + 0.5) / c.samples as f64;
            let state = match previous {
                Some(p) if k > 0 || c.samples == 1 => now.toward(p, back),
                // The first sample sees the frame's instant, so the id buffer matches the truth.
                _ => now.clone(),
            };
            quads.clear();
            materials.clear();
            self.scene(&state, &mut quads, &mut materials);
            let offset = if k == 0 {
                [0.0, 0.0]
            } else {
                [halton(k as u32, 2) - 0.5, halton(k as u32, 3) - 0.5]
            };
            let mut canvas = Canvas::new(w, h, 0.18);
            for q in &quads {
                canvas.draw(q, &materials, &lens, offset);
            }
            for (s, v) in sum.iter_mut().zip(&canvas.value) {
                *s += *v;
            }
            if k == 0 {
                // Each marker's label alone: how many pixels it would tag unhidden.
                // A disc label is several quads: their union.
                own = (1..=u16::MAX)
                    .map_while(|tag| {
                        let label: Vec<&Quad> = quads.iter().filter(|q| q.tag == tag).collect();
                        (!label.is_empty()).then(|| canvas.coverage(&label, &lens))
                    })
                    .collect();
                tags = canvas.tag;
            }
        }
        let scale = 255.0 / c.samples as f32;
        let ideal: Vec<f32> = sum.iter().map(|s| s * scale).collect();
        let mut pixels: Vec<f32> = match &self.remap {
            None => ideal,
            Some(map) => map
                .iter()
                .map(|&[u, v]| bilinear(&ideal, w, h, u, v))
                .collect(),
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(
            c.seed ^ index.wrapping_mul(0x9e37_79b9_7f4a_7c15),
        );
        if c.noise_sigma > 0.0 {
            if let Ok(normal) = rand_distr::Normal::new(0.0, c.noise_sigma) {
                for p in &mut pixels {
                    *p += normal.sample(&mut rng) as f32;
                }
            }
        }
        let pixels = pixels
            .iter()
            .map(|p| p.round().clamp(0.0, 255.0) as u8)
            .collect();
        Image {
            width: c.width,
            height: c.height,
            pixels,
            markers: self.truth(now, &tags, &own),
        }
    }

    /// Where every marker is in `state`: objects' in cell order, then the world marker.
    fn placements(&self, state: &SceneState) -> Vec<MarkerPlacement> {
        let mut out = Vec::new();
        for (object, id, _) in &self.object_markers {
            let Some((_, _, pose)) = state.objects.iter().find(|(o, _, _)| o == object) else {
                continue;
            };
            let (size_m, label_m, outline, object_from_marker) =
                object_marker(&self.cell, &self.config, object);
            out.push(MarkerPlacement {
                id: *id,
                object: Some(object.clone()),
                size_m,
                label_m,
                outline,
                world_from_marker: pose * object_from_marker,
            });
        }
        let wm = &self.config.world_marker;
        let n = self.config.dictionary.size() as f64 + 2.0;
        out.push(MarkerPlacement {
            id: wm.id,
            object: None,
            size_m: wm.size_m,
            label_m: wm.size_m * (n + 2.0) / n,
            outline: Outline::Square,
            world_from_marker: wm.world_from_marker,
        });
        out
    }

    /// The markers of `state` in view, `tags` the id buffer of the frame's instant and `own`
    /// each tag's pixels unhidden (0 when culled).
    fn truth(&self, state: &SceneState, tags: &[u16], own: &[usize]) -> Vec<MarkerTruth> {
        let c = &self.config;
        let camera_from_world = self.world_from_camera.inverse();
        let placements = self.placements(state);
        let mut counts = vec![0usize; placements.len() + 1];
        for &t in tags {
            if let Some(n) = counts.get_mut(t as usize) {
                *n += 1;
            }
        }
        placements
            .iter()
            .enumerate()
            .filter_map(|(i, m)| {
                let camera_from_marker = camera_from_world * m.world_from_marker;
                let half = m.size_m / 2.0;
                let local = [(-half, half), (half, half), (half, -half), (-half, -half)];
                let mut corners = [[0.0; 2]; 4];
                for (k, (x, y)) in local.iter().enumerate() {
                    let p = camera_from_marker * Point3::new(*x, *y, 0.0);
                    if p.z <= 0.0 {
                        return None;
                    }
                    let (xn, yn) = (p.x / p.z, p.y / p.z);
                    let (xd, yd) = c.lens.distort(xn, yn);
                    corners[k] = [c.fx * xd + c.cx, c.fy * yd + c.cy];
                }
                let in_view = corners.iter().all(|[u, v]| {
                    (-0.5..c.width as f64 - 0.5).contains(u)
                        && (-0.5..c.height as f64 - 0.5).contains(v)
                });
                if !in_view {
                    return None;
                }
                let seen = counts[i + 1] as f64;
                let unhidden = own.get(i).copied().unwrap_or(0) as f64;
                let visible = if unhidden > 0.0 {
                    (seen / unhidden).min(1.0)
                } else {
                    0.0
                };
                Some(MarkerTruth {
                    id: m.id,
                    object: m.object.clone(),
                    corners,
                    camera_from_marker,
                    visible: (visible * 1000.0).round() / 1000.0,
                })
            })
            .collect()
    }

    /// The quads of `state` in the camera frame, with their materials.
    fn scene(&self, state: &SceneState, quads: &mut Vec<Quad>, materials: &mut Vec<Material>) {
        let cell = self.cell.config();
        let camera_from_world = self.world_from_camera.inverse();
        let eye = self.world_from_camera.translation.vector;
        let light = Vector3::from(self.config.light)
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::z);
        let ambient = self.config.ambient;
        let lambert =
            |normal: &Vector3<f64>| ambient + (1.0 - ambient) * normal.dot(&light).max(0.0);
        // A world-frame quad; culled when it faces away from the camera.
        let push = |corners: [Vector3<f64>; 4],
                    st: [[f64; 2]; 4],
                    material: usize,
                    tag: u16,
                    quads: &mut Vec<Quad>| {
            let normal = (corners[1] - corners[0]).cross(&(corners[3] - corners[0]));
            let Some(normal) = normal.try_normalize(1e-12) else {
                return;
            };
            if normal.dot(&(eye - corners[0])) <= 0.0 {
                return;
            }
            quads.push(Quad {
                corners: corners
                    .map(|p| camera_from_world * Point3::from(p))
                    .map(|p| p.coords),
                st,
                material,
                light: lambert(&normal),
                tag,
            });
        };
        const UNIT: [[f64; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];

        // The table, its spots painted as square outlines.
        let t = &cell.table;
        let z = t.surface_z_m;
        let squares = cell
            .spots
            .iter()
            .map(|s| {
                let pose = s.pose.pose();
                let x = pose.rotation * Vector3::x();
                let yaw = x.y.atan2(x.x);
                [
                    pose.translation.x,
                    pose.translation.y,
                    yaw.cos(),
                    yaw.sin(),
                    s.size_m[0] / 2.0,
                    s.size_m[1] / 2.0,
                    0.006,
                ]
            })
            .collect();
        materials.push(Material::Table {
            albedo: 0.45,
            paint: 0.12,
            squares,
        });
        let (x0, x1) = (
            t.center_m[0] - t.size_m[0] / 2.0,
            t.center_m[0] + t.size_m[0] / 2.0,
        );
        let (y0, y1) = (
            t.center_m[1] - t.size_m[1] / 2.0,
            t.center_m[1] + t.size_m[1] / 2.0,
        );
        // Counter-clockwise seen from above (normal up), (s, t) = world x, y.
        push(
            [
                Vector3::new(x0, y0, z),
                Vector3::new(x1, y0, z),
                Vector3::new(x1, y1, z),
                Vector3::new(x0, y1, z),
            ],
            [[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
            0,
            0,
            quads,
        );

        let placements = self.placements(state);
        // Markers: a label (marker plus one cell of white quiet zone, or the face) drawn as its
        // face; the world marker lies just above the table.
        let n = self.config.dictionary.size() + 2;
        for (i, m) in placements.iter().enumerate() {
            let tag = (i + 1) as u16;
            let label = m.label_m;
            let lift = if m.object.is_some() { 0.0 } else { 0.0004 };
            let margin = ((label - m.size_m) / 2.0 / label).max(0.0);
            let cells = match &m.object {
                Some(object) => self
                    .object_markers
                    .iter()
                    .find(|(o, _, _)| o == object)
                    .map(|(_, _, c)| c.clone())
                    .unwrap_or_default(),
                None => self.world_cells.clone(),
            };
            materials.push(Material::Marker {
                cells,
                side: n,
                margin,
            });
            let material = materials.len() - 1;
            let h = label / 2.0;
            // Face coordinates of a point of the marker plane: s right, t down as printed.
            let st_of = |x: f64, y: f64| [(x + h) / label, (h - y) / label];
            let at = |x: f64, y: f64| (m.world_from_marker * Point3::new(x, y, lift)).coords;
            match m.outline {
                Outline::Square => {
                    // Top-left, top-right, bottom-right, bottom-left as printed (marker y up).
                    let corners = [(-h, h), (h, h), (h, -h), (-h, -h)].map(|(x, y)| at(x, y));
                    // Printed order runs clockwise seen from above: reverse for an upward normal.
                    let rev = [corners[3], corners[2], corners[1], corners[0]];
                    let st = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
                    push(rev, st, material, tag, quads);
                }
                Outline::Rect([ix, iy]) => {
                    // The marker with one cell of quiet zone is the tagged label (what
                    // `visible` measures: the walls hide the floor's edges, not the marker);
                    // the rest of the floor is four white strips around it.
                    let (hx, hy) = (ix / 2.0, iy / 2.0);
                    let q = (m.size_m * (n + 2) as f64 / n as f64 / 2.0).min(hx).min(hy);
                    let pieces = [
                        (-q, -q, q, q, tag),
                        (-hx, -hy, -q, hy, 0),
                        (q, -hy, hx, hy, 0),
                        (-q, -hy, q, -q, 0),
                        (-q, q, q, hy, 0),
                    ];
                    for (x0, y0, x1, y1, piece_tag) in pieces {
                        let local = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)];
                        push(
                            local.map(|(x, y)| at(x, y)),
                            local.map(|(x, y)| st_of(x, y)),
                            material,
                            piece_tag,
                            quads,
                        );
                    }
                }
                Outline::Disc => {
                    // A fan of quads from the centre, two segments each, counter-clockwise.
                    let rim = disc(h, CYLINDER_SEGMENTS);
                    for pair in (0..CYLINDER_SEGMENTS).step_by(2) {
                        let local = [
                            (0.0, 0.0),
                            rim[pair],
                            rim[pair + 1],
                            rim[(pair + 2) % CYLINDER_SEGMENTS],
                        ];
                        push(
                            local.map(|(x, y)| at(x, y)),
                            local.map(|(x, y)| st_of(x, y)),
                            material,
                            tag,
                            quads,
                        );
                    }
                }
            }
        }

        // The objects' other faces, grey by object.
        for (k, (id, _, pose)) in state.objects.iter().enumerate() {
            let size = self.cell.object_size(id).unwrap_or([0.05; 3]);
            materials.push(Material::Flat(0.55 + 0.1 * (k % 3) as f64));
            let material = materials.len() - 1;
            let class = self.cell.class_of(id);
            let cavity = class.and_then(|c| c.container.as_ref());
            let shape = class.map_or(crate::cell::ShapeConfig::Box, |c| c.shape);
            if cavity.is_none() && shape == crate::cell::ShapeConfig::Cylinder {
                // The side and the bottom (the top is the marker's label).
                cylinder(pose, size, CYLINDER_SEGMENTS, |corners| {
                    push(corners, UNIT, material, 0, quads);
                });
            } else {
                // A box's sides and bottom (its top is the marker's label); a container's are
                // its outer ones, with its rim and inner walls (its floor is the label).
                boxed(pose, size, |face, corners| {
                    if face != 4 {
                        push(corners, UNIT, material, 0, quads);
                    }
                });
                if let Some(cavity) = cavity {
                    tray(pose, size, cavity, |corners| {
                        push(corners, UNIT, material, 0, quads);
                    });
                }
            }
        }

        // The gripper: housing above the pads, and the two pads at their gap.
        let g = &cell.gripper;
        let tcp = state.world_from_tcp;
        materials.push(Material::Flat(0.22));
        let housing = materials.len() - 1;
        let housing_pose =
            tcp * Translation3::new(0.0, 0.0, -(g.finger_length_m + g.housing_m[2] / 2.0));
        boxed(&housing_pose, g.housing_m, |_, corners| {
            push(corners, UNIT, housing, 0, quads);
        });
        materials.push(Material::Flat(0.32));
        let pad = materials.len() - 1;
        for side in [-1.0, 1.0] {
            let y = side * (state.finger_gap_m + g.finger_thickness_m) / 2.0;
            let pad_pose = tcp * Translation3::new(0.0, y, -g.finger_length_m / 2.0);
            let size = [g.finger_depth_m, g.finger_thickness_m, g.finger_length_m];
            boxed(&pad_pose, size, |_, corners| {
                push(corners, UNIT, pad, 0, quads);
            });
        }
    }
}

/// Calls `face(index, corners)` for the six faces of a box of `size` centred at `pose`,
/// corners counter-clockwise seen from outside; face 4 is the +z (top) face.
fn boxed(pose: &Pose, size: [f64; 3], mut face: impl FnMut(usize, [Vector3<f64>; 4])) {
    let [hx, hy, hz] = size.map(|s| s / 2.0);
    let p = |x: f64, y: f64, z: f64| (pose * Point3::new(x * hx, y * hy, z * hz)).coords;
    let faces = [
        [
            p(1., -1., -1.),
            p(1., 1., -1.),
            p(1., 1., 1.),
            p(1., -1., 1.),
        ],
        [
            p(-1., 1., -1.),
            p(-1., -1., -1.),
            p(-1., -1., 1.),
            p(-1., 1., 1.),
        ],
        [
            p(1., 1., -1.),
            p(-1., 1., -1.),
            p(-1., 1., 1.),
            p(1., 1., 1.),
        ],
        [
            p(-1., -1., -1.),
            p(1., -1., -1.),
            p(1., -1., 1.),
            p(-1., -1., 1.),
        ],
        [
            p(-1., -1., 1.),
            p(1., -1., 1.),
            p(1., 1., 1.),
            p(-1., 1., 1.),
        ],
        [
            p(-1., 1., -1.),
            p(1., 1., -1.),
            p(1., -1., -1.),
            p(-1., -1., -1.),
        ],
    ];
    for (i, corners) in faces.into_iter().enumerate() {
        face(i, corners);
    }
}

/// `n` points on a circle of `radius` about the origin, counter-clockwise from +x.
fn disc(radius: f64, n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            (radius * a.cos(), radius * a.sin())
        })
        .collect()
}

/// `corners` in the order whose normal, `(c1 − c0) × (c3 − c0)`, points along `outward`.
fn facing(corners: [Vector3<f64>; 4], outward: Vector3<f64>) -> [Vector3<f64>; 4] {
    let normal = (corners[1] - corners[0]).cross(&(corners[3] - corners[0]));
    if normal.dot(&outward) >= 0.0 {
        corners
    } else {
        [corners[3], corners[2], corners[1], corners[0]]
    }
}

/// Calls `face(corners)` for the side facets and the bottom of an upright cylinder of `size`
/// (`[diameter, diameter, height]`) centred at `pose`, corners counter-clockwise seen from
/// outside; its top is left to the marker's label.
fn cylinder(pose: &Pose, size: [f64; 3], n: usize, mut face: impl FnMut([Vector3<f64>; 4])) {
    let (r, hz) = (size[0] / 2.0, size[2] / 2.0);
    let rim = disc(r, n);
    let p = |(x, y): (f64, f64), z: f64| (pose * Point3::new(x, y, z)).coords;
    let down = pose.rotation * -Vector3::z();
    for i in 0..n {
        let (a, b) = (rim[i], rim[(i + 1) % n]);
        let out = pose.rotation * Vector3::new(a.0 + b.0, a.1 + b.1, 0.0);
        face(facing([p(a, -hz), p(b, -hz), p(b, hz), p(a, hz)], out));
    }
    for pair in (0..n).step_by(2) {
        let fan = [(0.0, 0.0), rim[pair], rim[pair + 1], rim[(pair + 2) % n]];
        face(facing(fan.map(|q| p(q, -hz)), down));
    }
}

/// Calls `face(corners)` for the rim and the four inner walls of a container of outer `size`
/// centred at `pose` (its outer faces are [`boxed`]'s), corners counter-clockwise seen from
/// where they face: the rim up, each inner wall toward the cavity's centre.
fn tray(
    pose: &Pose,
    size: [f64; 3],
    cavity: &crate::cell::ContainerConfig,
    mut face: impl FnMut([Vector3<f64>; 4]),
) {
    let [hx, hy, hz] = size.map(|s| s / 2.0);
    let [ix, iy] = cavity.inner_m.map(|s| s / 2.0);
    let floor = cavity.decl().floor_m(size[2]) - hz;
    let p = |x: f64, y: f64, z: f64| (pose * Point3::new(x, y, z)).coords;
    let up = pose.rotation * Vector3::z();
    // The rim: four strips between the outer and the inner outline.
    let strips = [
        [(ix, -hy), (hx, -hy), (hx, hy), (ix, hy)],
        [(-hx, -hy), (-ix, -hy), (-ix, hy), (-hx, hy)],
        [(-ix, iy), (ix, iy), (ix, hy), (-ix, hy)],
        [(-ix, -hy), (ix, -hy), (ix, -iy), (-ix, -iy)],
    ];
    for strip in strips {
        face(facing(strip.map(|(x, y)| p(x, y, hz)), up));
    }
    // The inner walls, from the floor to the rim, facing inward.
    let walls = [
        ((ix, -iy), (ix, iy), -Vector3::x()),
        ((-ix, -iy), (-ix, iy), Vector3::x()),
        ((-ix, iy), (ix, iy), -Vector3::y()),
        ((-ix, -iy), (ix, -iy), Vector3::y()),
    ];
    for ((ax, ay), (bx, by), inward) in walls {
        let corners = [
            p(ax, ay, floor),
            p(bx, by, floor),
            p(bx, by, hz),
            p(ax, ay, hz),
        ];
        face(facing(corners, pose.rotation * inward));
    }
}

fn bilinear(image: &[f32], w: usize, h: usize, u: f32, v: f32) -> f32 {
    let u = u.clamp(0.0, (w - 1) as f32);
    let v = v.clamp(0.0, (h - 1) as f32);
    let (x0, y0) = (u.floor() as usize, v.floor() as usize);
    let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
    let (fx, fy) = (u - x0 as f32, v - y0 as f32);
    let at = |x: usize, y: usize| image[y * w + x];
    let top = at(x0, y0) * (1.0 - fx) + at(x1, y0) * fx;
    let bottom = at(x0, y1) * (1.0 - fx) + at(x1, y1) * fx;
    top * (1.0 - fy) + bottom * fy
}

/// The radical inverse of `i` in `base` (a low-discrepancy sequence for sample positions).
fn halton(mut i: u32, base: u32) -> f64 {
    let mut f = 1.0;
    let mut r = 0.0;
    while i > 0 {
        f /= base as f64;
        r += f * (i % base) as f64;
        i /= base;
    }
    r
}

/// The ROS `camera_info` YAML of the renderer's camera (as `camera_calibration` writes it).
pub fn camera_yaml(config: &RenderConfig) -> String {
    let c = config;
    let (model, d) = match c.lens {
        Lens::Pinhole => ("plumb_bob", [0.0; 5]),
        Lens::PlumbBob(k) => ("plumb_bob", k),
    };
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "image_width: {}\nimage_height: {}\ncamera_name: semskill_sim\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [{}]\ndistortion_model: {model}\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [{}]\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\nprojection_matrix:\n  rows: 3\n  cols: 4\n  data: [{}]\n",
        c.width,
        c.height,
        list(&[c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0]),
        list(&d),
        list(&[c.fx, 0.0, c.cx, 0.0, 0.0, c.fy, c.cy, 0.0, 0.0, 0.0, 1.0, 0.0]),
    )
}

/// The marker map (docs/perceive.md) of the rendered cell: the world marker, the header's
/// gripper, spots and classes, and each object's marker with its `object_from_marker`.
pub fn marker_map_toml(cell: &Cell, config: &RenderConfig) -> String {
    let c = cell.config();
    let mut s = String::from(
        "# Marker map of the simulated cell, written by `semskill render` (docs/perceive.md).\n",
    );
    let _ = writeln!(s, "dictionary = {}", quote(config.dictionary.name()));
    let _ = writeln!(s, "gripper = {}", quote(&c.gripper.id));
    let _ = writeln!(s, "robot = {}", quote(&c.robot.model));
    let wm = &config.world_marker;
    let _ = write!(
        s,
        "\n[world]\n# The camera is found from this marker, whose world pose is known.\nmarker = {}\nsize_m = {}\nworld_from_marker = {}\n",
        wm.id,
        wm.size_m,
        pose_toml(&wm.world_from_marker)
    );
    for (name, class) in &c.classes {
        let [x, y, z] = class.size_m;
        let _ = write!(s, "\n[classes.{}]\nsize_m = [{x}, {y}, {z}]\n", quote(name));
    }
    for spot in &c.spots {
        let _ = write!(
            s,
            "\n[[spots]]\nid = {}\npose = {}\nsize_m = [{}, {}]\n",
            quote(&spot.id),
            pose_toml(&spot.pose.pose()),
            spot.size_m[0],
            spot.size_m[1]
        );
    }
    for (i, object) in c.objects.iter().enumerate() {
        let (size_m, _, _, object_from_marker) = object_marker(cell, config, &object.id);
        let _ = write!(
            s,
            "\n[[markers]]\nid = {}\nobject = {}\nclass = {}\nsize_m = {}\nobject_from_marker = {}\n",
            config.first_object_marker + i,
            quote(&object.id),
            quote(&object.class),
            size_m,
            pose_toml(&object_from_marker)
        );
    }
    s
}

/// One line of the robot log (docs/perceive.md): time, TCP pose, commanded gripper state.
pub fn robot_line(state: &SceneState) -> String {
    format!(
        "{{\"t\": {}, \"tcp\": {}, \"gripper_closed\": {}}}",
        state.t,
        pose_json(&state.world_from_tcp),
        state.gripper_closed
    )
}

/// One line of the button log (docs/perceive.md), when the frame holds a press.
pub fn event_line(state: &SceneState) -> Option<String> {
    let event = match state.event? {
        Event::Start => "start",
        Event::Stop => "stop",
        Event::Waypoint => "waypoint",
        Event::Gripper => "gripper",
    };
    Some(format!("{{\"t\": {}, \"event\": \"{event}\"}}", state.t))
}

#[cfg(test)]
mod tests;
