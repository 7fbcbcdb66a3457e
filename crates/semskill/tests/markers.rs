//! `semskill markers` end to end: OpenCV's ArUco detector and `solvePnP(SOLVEPNP_IPPE_SQUARE)`
//! from the test venv as the reference on real photographs and a rendered frame, the JSON line
//! format, the table, and bad input (exit 2, the file and field named, no partial output).

mod common;

use common::{semskill, stderr, stdout, tools};
use geom::Pose;
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// OpenCV's detection and pose of the same image: sub-pixel corners (its CORNER_REFINE_SUBPIX)
/// and IPPE_SQUARE with the same camera, one JSON list of {id, corners, p, R} on stdout.
const OPENCV_SCRIPT: &str = r#"
import sys, json, cv2, numpy as np
image, dictionary, size, k, d = sys.argv[1], sys.argv[2], float(sys.argv[3]), json.loads(sys.argv[4]), json.loads(sys.argv[5])
names = {"4x4_50": cv2.aruco.DICT_4X4_50, "5x5_100": cv2.aruco.DICT_5X5_100,
         "6x6_250": cv2.aruco.DICT_6X6_250, "36h11": cv2.aruco.DICT_APRILTAG_36h11}
grey = cv2.imread(image, cv2.IMREAD_GRAYSCALE)
parameters = cv2.aruco.DetectorParameters()
parameters.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
detector = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(names[dictionary]), parameters)
corners, ids, _ = detector.detectMarkers(grey)
h = size / 2
model = np.array([[-h, h, 0], [h, h, 0], [h, -h, 0], [-h, -h, 0]], dtype=np.float64)
K = np.array(k, dtype=np.float64).reshape(3, 3)
D = np.array(d, dtype=np.float64)
out = []
for c, i in zip(corners if ids is not None else [], ids.ravel() if ids is not None else []):
    c = c.reshape(4, 2).astype(np.float64)
    ok, rvec, tvec = cv2.solvePnP(model, c, K, D, flags=cv2.SOLVEPNP_IPPE_SQUARE)
    R, _ = cv2.Rodrigues(rvec)
    out.append({"id": int(i), "corners": c.tolist(), "p": tvec.ravel().tolist(), "R": R.tolist()})
print(json.dumps(out))
"#;

struct Reference {
    id: u32,
    corners: Vec<[f64; 2]>,
    camera_from_marker: Pose,
}

fn opencv(image: &Path, dictionary: &str, size: f64, k: [f64; 9], d: [f64; 5]) -> Vec<Reference> {
    let output = tools::run_python(
        OPENCV_SCRIPT,
        &[
            image.to_str().unwrap(),
            dictionary,
            &size.to_string(),
            &serde_json::to_string(&k).unwrap(),
            &serde_json::to_string(&d).unwrap(),
        ],
    );
    assert!(
        output.status.success(),
        "OpenCV reference failed: {}",
        stderr(&output)
    );
    let list: Vec<Value> = serde_json::from_str(&stdout(&output)).unwrap();
    list.iter()
        .map(|m| {
            let r: Vec<Vec<f64>> = serde_json::from_value(m["R"].clone()).unwrap();
            let rotation =
                nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_fn(|i, j| {
                    r[i][j]
                }));
            let p: Vec<f64> = serde_json::from_value(m["p"].clone()).unwrap();
            Reference {
                id: m["id"].as_u64().unwrap() as u32,
                corners: serde_json::from_value(m["corners"].clone()).unwrap(),
                camera_from_marker: Pose::from_parts(
                    Translation3::new(p[0], p[1], p[2]),
                    UnitQuaternion::from_rotation_matrix(&rotation),
                ),
            }
        })
        .collect()
}

struct Ours {
    id: u32,
    corners: Vec<[f64; 2]>,
    camera_from_marker: Pose,
    reprojection_px: f64,
    ambiguity_ratio: f64,
}

/// Runs `semskill markers --json` on one image; its one line parsed.
fn ours(dir: &Path, image: &Path, camera: &Path, dictionary: &str, size: f64) -> Vec<Ours> {
    let output = semskill(
        dir,
        &[
            "markers",
            image.to_str().unwrap(),
            "--camera",
            camera.to_str().unwrap(),
            "--dictionary",
            dictionary,
            "--size-m",
            &size.to_string(),
            "--json",
        ],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let text = stdout(&output);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1, "one line per image: {text}");
    let line: Value = serde_json::from_str(lines[0]).unwrap();
    assert_eq!(line["image"], image.to_str().unwrap());
    line["markers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            let p: Vec<f64> = serde_json::from_value(m["camera_from_marker"]["p"].clone()).unwrap();
            let q: Vec<f64> = serde_json::from_value(m["camera_from_marker"]["q"].clone()).unwrap();
            Ours {
                id: m["id"].as_u64().unwrap() as u32,
                corners: serde_json::from_value(m["corners"].clone()).unwrap(),
                camera_from_marker: geom::pose_from_pq(
                    [p[0], p[1], p[2]],
                    [q[0], q[1], q[2], q[3]],
                ),
                reprojection_px: m["reprojection_px"].as_f64().unwrap(),
                ambiguity_ratio: m["ambiguity_ratio"].as_f64().unwrap(),
            }
        })
        .collect()
}

fn data(name: &str) -> PathBuf {
    common::root().join("crates/vision/tests/data").join(name)
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Our markers against OpenCV's on one image: the same ids; corners within `median_px` of
/// OpenCV's at the median and within `p90_px` for nine in ten (OpenCV's own sub-pixel corners
/// are off by a pixel or more on small markers, where ours are nearer the truth: see
/// docs/markers.md); positions within `position_rate` of the distance and rotations within
/// `angle_deg` for markers whose pose is not ambiguous.
fn agree(
    ours: &[Ours],
    reference: &[Reference],
    median_px: f64,
    p90_px: f64,
    position_rate: f64,
    angle_deg: f64,
) {
    let mut our_ids: Vec<u32> = ours.iter().map(|m| m.id).collect();
    let mut their_ids: Vec<u32> = reference.iter().map(|m| m.id).collect();
    our_ids.sort_unstable();
    their_ids.sort_unstable();
    assert_eq!(our_ids, their_ids, "the same markers as OpenCV");
    let centre = |c: &[[f64; 2]]| {
        [
            c.iter().map(|p| p[0]).sum::<f64>() / 4.0,
            c.iter().map(|p| p[1]).sum::<f64>() / 4.0,
        ]
    };
    let mut gaps = Vec::new();
    for theirs in reference {
        let mine = ours
            .iter()
            .filter(|m| m.id == theirs.id)
            .min_by(|a, b| {
                distance(centre(&a.corners), centre(&theirs.corners))
                    .total_cmp(&distance(centre(&b.corners), centre(&theirs.corners)))
            })
            .unwrap();
        for (a, b) in mine.corners.iter().zip(&theirs.corners) {
            gaps.push(distance(*a, *b));
        }
        assert!(
            mine.reprojection_px < 1.0,
            "marker {}: {}",
            theirs.id,
            mine.reprojection_px
        );
        if mine.ambiguity_ratio < 3.0 {
            continue;
        }
        let error = mine.camera_from_marker.inverse() * theirs.camera_from_marker;
        let range = theirs.camera_from_marker.translation.vector.norm();
        assert!(
            error.translation.vector.norm() < position_rate * range,
            "marker {}: position {:?}, OpenCV {:?}",
            theirs.id,
            mine.camera_from_marker.translation.vector,
            theirs.camera_from_marker.translation.vector
        );
        assert!(
            error.rotation.angle().to_degrees() < angle_deg,
            "marker {}: rotation differs from OpenCV's by {:.2}°",
            theirs.id,
            error.rotation.angle().to_degrees()
        );
    }
    gaps.sort_by(f64::total_cmp);
    let median = gaps[gaps.len() / 2];
    let p90 = gaps[gaps.len() * 9 / 10];
    assert!(
        median < median_px && p90 < p90_px,
        "corner gaps to OpenCV: median {median} px, 90th percentile {p90} px, max {} px",
        gaps[gaps.len() - 1]
    );
}

#[test]
fn opencv_tutorial_photo_agrees_with_opencv() {
    let dir = tempfile::tempdir().unwrap();
    let image = data("singlemarkersoriginal.jpg");
    let camera = data("opencv_tutorial_camera.yml");
    let k = [628.158, 0.0, 324.099, 0.0, 628.156, 260.908, 0.0, 0.0, 1.0];
    let d = [0.0995485, -0.206384, 0.00754589, 0.00336531, 0.0];
    for (dictionary, count) in [("6x6_250", 6), ("4x4_50", 1)] {
        let mine = ours(dir.path(), &image, &camera, dictionary, 0.05);
        assert_eq!(mine.len(), count, "{dictionary}");
        let reference = opencv(&image, dictionary, 0.05, k, d);
        // Small, hand-held markers: a tenth of a pixel moves the pose, so poses agree loosely.
        agree(&mine, &reference, 0.5, 1.5, 0.02, 3.0);
    }
}

/// The AprilTag library's corners of a photo (tests/data/SOURCES.md), in OpenCV's order and
/// pixel convention (its corners 1, 0, 3, 2; its pixel centres at half-integers).
fn apriltag_library(name: &str) -> Vec<[[f64; 2]; 4]> {
    let text = std::fs::read_to_string(data(name)).unwrap();
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|line| {
            let n: Vec<f64> = line
                .replace(['(', ')', ','], " ")
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect();
            [1, 0, 3, 2].map(|i| [n[1 + 2 * i] - 0.5, n[2 + 2 * i] - 0.5])
        })
        .collect()
}

fn centre_of(c: &[[f64; 2]]) -> [f64; 2] {
    [
        c.iter().map(|p| p[0]).sum::<f64>() / 4.0,
        c.iter().map(|p| p[1]).sum::<f64>() / 4.0,
    ]
}

#[test]
fn apriltag_photos_agree_with_opencv_and_the_apriltag_library() {
    let dir = tempfile::tempdir().unwrap();
    let camera = dir.path().join("camera.yaml");
    // The photos come without a calibration: a nominal 799x533 camera, the same for both.
    std::fs::write(
        &camera,
        "image_width: 799\nimage_height: 533\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [700, 0, 399, 0, 700, 266, 0, 0, 1]\n",
    )
    .unwrap();
    let k = [700.0, 0.0, 399.0, 0.0, 700.0, 266.0, 0.0, 0.0, 1.0];
    for name in ["33369213973_9d9bb4cc96_c", "34139872896_defdb2f8d9_c"] {
        let image = data(&format!("{name}.jpg"));
        let mine = ours(dir.path(), &image, &camera, "36h11", 0.05);
        let reference = opencv(&image, "36h11", 0.05, k, [0.0; 5]);
        let library = apriltag_library(&format!("{name}.txt"));
        // Every tag is id 0 here: tags are matched by position.
        let near = |a: &[[f64; 2]], b: &[[f64; 2]]| distance(centre_of(a), centre_of(b)) < 3.0;
        for theirs in &reference {
            let in_library = library.iter().any(|l| near(l, &theirs.corners));
            let found = mine.iter().any(|m| near(&m.corners, &theirs.corners));
            assert!(
                found || !in_library,
                "{name}: OpenCV and the AprilTag library find a tag at {:?} that we miss",
                centre_of(&theirs.corners)
            );
        }
        // We may find more: the front face of the middle cube in 34139872896 is a tag that
        // neither OpenCV nor the library reports.
        // On these 20-45 px tags OpenCV's corners are 0.8-0.9 px (median) from the AprilTag
        // library's and ours 0.25 px: the gap to OpenCV is mostly OpenCV's scatter, so ours must
        // be nearer the library than OpenCV's are.
        let median_gap = |corners: &mut dyn Iterator<Item = Vec<[f64; 2]>>| {
            let mut gaps: Vec<f64> = Vec::new();
            for c in corners {
                if let Some(l) = library.iter().find(|l| near(*l, &c)) {
                    gaps.extend(c.iter().zip(l).map(|(a, b)| distance(*a, *b)));
                }
            }
            gaps.sort_by(f64::total_cmp);
            gaps[gaps.len() / 2]
        };
        let our_gap = median_gap(&mut mine.iter().map(|m| m.corners.clone()));
        let their_gap = median_gap(&mut reference.iter().map(|r| r.corners.clone()));
        assert!(
            our_gap < 0.35 && our_gap < their_gap,
            "{name}: median corner gap to the library: ours {our_gap} px, OpenCV's {their_gap} px"
        );
        let common: Vec<&Reference> = reference
            .iter()
            .filter(|r| mine.iter().any(|m| near(&m.corners, &r.corners)))
            .collect();
        let mut gaps: Vec<f64> = Vec::new();
        for r in &common {
            let m = mine.iter().find(|m| near(&m.corners, &r.corners)).unwrap();
            gaps.extend(
                m.corners
                    .iter()
                    .zip(&r.corners)
                    .map(|(a, b)| distance(*a, *b)),
            );
        }
        gaps.sort_by(f64::total_cmp);
        assert!(
            gaps[gaps.len() / 2] < 1.0,
            "{name}: median corner gap to OpenCV {} px",
            gaps[gaps.len() / 2]
        );
    }
}

fn facing(x: f64, y: f64, z: f64, axis: Vector3<f64>, angle: f64) -> Pose {
    let face = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let tilt = UnitQuaternion::from_scaled_axis(axis.normalize() * angle);
    Pose::from_parts(Translation3::new(x, y, z), tilt * face)
}

const LENS_YAML: &str = "image_width: 1280
image_height: 720
camera_name: cell
camera_matrix:
  rows: 3
  cols: 3
  data: [910, 0, 641, 0, 905, 359, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.08, -0.15, 0.001, -0.0005, 0.05]
";

#[test]
fn rendered_frame_gives_the_true_poses_as_opencv_does() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("cell.yaml"), LENS_YAML).unwrap();
    let camera = vision::Camera::from_yaml(LENS_YAML, "cell.yaml").unwrap();
    let size = 0.04;
    let poses = [
        (
            3,
            facing(-0.25, -0.1, 0.6, Vector3::new(1.0, 0.2, 0.0), 0.5),
        ),
        (11, facing(0.0, 0.05, 0.9, Vector3::new(0.2, 1.0, 0.1), 0.7)),
        (
            27,
            facing(0.3, 0.12, 1.2, Vector3::new(1.0, -1.0, 0.0), 0.4),
        ),
    ];
    let printed: Vec<vision::render::Printed> = poses
        .iter()
        .map(|(id, pose)| {
            vision::render::Printed::marker(vision::Dictionary::Aruco4x4_50, *id, *pose)
        })
        .collect();
    let scene = vision::render::Scene::new(camera, size);
    let mut image = vision::render::blur(&scene.render(&printed), 0.7);
    vision::render::add_noise(&mut image, 2.0, 7);
    let path = dir.path().join("frame.png");
    std::fs::write(&path, image.to_png()).unwrap();
    let mine = ours(
        dir.path(),
        &path,
        &dir.path().join("cell.yaml"),
        "4x4_50",
        size,
    );
    let k = [910.0, 0.0, 641.0, 0.0, 905.0, 359.0, 0.0, 0.0, 1.0];
    let d = [0.08, -0.15, 0.001, -0.0005, 0.05];
    let reference = opencv(&path, "4x4_50", size, k, d);
    // OpenCV's poses carry its corners' error (centimetres at 1.2 m); the truth below is the
    // strict measure.
    agree(&mine, &reference, 0.5, 1.5, 0.05, 5.0);
    for (id, truth) in &poses {
        let found = mine.iter().find(|m| m.id == *id as u32).unwrap();
        let corners = scene.corners(truth);
        for (a, b) in found.corners.iter().zip(&corners) {
            assert!(
                distance(*a, *b) < 0.3,
                "marker {id}: corner {a:?}, truth {b:?}"
            );
        }
        let error = found.camera_from_marker.inverse() * truth;
        let range = truth.translation.vector.norm();
        assert!(
            error.translation.vector.norm() < 0.01 * range,
            "marker {id}: {error:?}"
        );
        assert!(
            error.rotation.angle().to_degrees() < 2.0,
            "marker {id}: {error:?}"
        );
    }
}

/// Writes a colour PNG (the grey image tinted, blue-green) and a grey JPEG (quality 95) of a
/// grey PNG with OpenCV, beside it.
const CONVERT_SCRIPT: &str = r#"
import sys, cv2, numpy as np
for path in sys.argv[1:]:
    grey = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
    colour = cv2.cvtColor(grey, cv2.COLOR_GRAY2BGR).astype(np.float64)
    colour *= np.array([1.0, 0.9, 0.6])
    cv2.imwrite(path.replace(".png", "-colour.png"), colour.clip(0, 255).astype(np.uint8))
    cv2.imwrite(path.replace(".png", ".jpg"), grey, [cv2.IMWRITE_JPEG_QUALITY, 95])
"#;

#[test]
fn every_dictionary_in_grey_and_colour_png_and_jpeg_gives_one_line_per_image_in_order() {
    let dir = tempfile::tempdir().unwrap();
    // Neither the photos' sizes nor 1280x720, with a lens.
    let yaml = "image_width: 1000\nimage_height: 600\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [820, 0, 498.5, 0, 818, 301.2, 0, 0, 1]\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [-0.1, 0.04, 0.0004, -0.0002, 0]\n";
    std::fs::write(dir.path().join("cam.yaml"), yaml).unwrap();
    let camera = vision::Camera::from_yaml(yaml, "cam.yaml").unwrap();
    let size = 0.05;
    let scene = vision::render::Scene::new(camera, size);
    let mut truths = Vec::new();
    let mut greys = Vec::new();
    for (k, dictionary) in vision::Dictionary::ALL.into_iter().enumerate() {
        let count = dictionary.codes().len();
        // Two markers of the dictionary, its first and one high in its table.
        let poses = [
            (
                k % count,
                facing(-0.12, -0.04, 0.55, Vector3::new(1.0, 0.3, 0.0), 0.4),
            ),
            (
                (count - 1 - 3 * k) % count,
                facing(0.1, 0.06, 0.8, Vector3::new(0.2, 1.0, 0.0), 0.6),
            ),
        ];
        let printed: Vec<vision::render::Printed> = poses
            .iter()
            .map(|(id, pose)| vision::render::Printed::marker(dictionary, *id, *pose))
            .collect();
        let mut image = vision::render::blur(&scene.render(&printed), 0.6);
        vision::render::add_noise(&mut image, 1.5, k as u64);
        let path = dir.path().join(format!("{}.png", dictionary.name()));
        std::fs::write(&path, image.to_png()).unwrap();
        greys.push(path);
        truths.push((dictionary, poses));
    }
    let paths: Vec<&str> = greys.iter().map(|p| p.to_str().unwrap()).collect();
    let converted = tools::run_python(CONVERT_SCRIPT, &paths);
    assert!(converted.status.success(), "{}", stderr(&converted));
    for (grey, (dictionary, poses)) in greys.iter().zip(&truths) {
        let images = [
            grey.clone(),
            grey.with_file_name(format!("{}-colour.png", dictionary.name())),
            grey.with_extension("jpg"),
        ];
        let mut args = vec!["markers".to_string()];
        args.extend(images.iter().map(|p| p.display().to_string()));
        args.extend(
            [
                "--camera",
                "cam.yaml",
                "--dictionary",
                dictionary.name(),
                "--size-m",
                "0.05",
                "--json",
            ]
            .map(String::from),
        );
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let output = semskill(dir.path(), &args);
        assert!(output.status.success(), "{}", stderr(&output));
        let text = stdout(&output);
        let lines: Vec<Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(lines.len(), 3, "one line per image: {text}");
        for (line, image) in lines.iter().zip(&images) {
            let what = format!("{} in {}", dictionary.name(), image.display());
            assert_eq!(
                line["image"],
                image.to_str().unwrap(),
                "{what}: in the order given"
            );
            let markers = line["markers"].as_array().unwrap();
            assert_eq!(markers.len(), 2, "{what}: {line}");
            for (id, truth) in poses {
                let found = markers
                    .iter()
                    .find(|m| m["id"] == *id)
                    .unwrap_or_else(|| panic!("{what}: marker {id} in {line}"));
                let corners: Vec<[f64; 2]> =
                    serde_json::from_value(found["corners"].clone()).unwrap();
                for (a, b) in corners.iter().zip(&scene.corners(truth)) {
                    assert!(
                        distance(*a, *b) < 0.5,
                        "{what}: marker {id}: corner {a:?}, truth {b:?}"
                    );
                }
                let p: Vec<f64> =
                    serde_json::from_value(found["camera_from_marker"]["p"].clone()).unwrap();
                let error = (Vector3::new(p[0], p[1], p[2]) - truth.translation.vector).norm();
                assert!(
                    error < 0.01 * truth.translation.vector.norm(),
                    "{what}: marker {id}: {error} m"
                );
            }
        }
    }
}

#[test]
fn the_table_lists_each_marker_with_its_position() {
    let dir = tempfile::tempdir().unwrap();
    let output = semskill(
        dir.path(),
        &[
            "markers",
            data("singlemarkersoriginal.jpg").to_str().unwrap(),
            "--camera",
            data("opencv_tutorial_camera.yml").to_str().unwrap(),
            "--dictionary",
            "4x4_50",
            "--size-m",
            "0.05",
        ],
    );
    assert!(output.status.success(), "{}", stderr(&output));
    let text = stdout(&output);
    assert!(
        text.contains("singlemarkersoriginal.jpg: 1 marker (4x4_50, 0.05 m)"),
        "{text}"
    );
    assert!(
        text.lines().any(|l| l.trim_start().starts_with("17 ")),
        "{text}"
    );
}

#[test]
fn bad_input_exits_2_naming_the_file_and_field_with_no_output() {
    let dir = tempfile::tempdir().unwrap();
    let good = data("singlemarkersoriginal.jpg");
    let camera = data("opencv_tutorial_camera.yml");
    let other_size = data("34139872896_defdb2f8d9_c.jpg");
    std::fs::write(
        dir.path().join("broken.png"),
        b"\x89PNG\r\n\x1a\nnot really",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("no_k.yaml"),
        "image_width: 640\nimage_height: 480\n",
    )
    .unwrap();
    let run = |args: &[&str]| {
        let mut all = vec!["markers"];
        all.extend_from_slice(args);
        semskill(dir.path(), &all)
    };
    let cases: [(Vec<&str>, &str); 6] = [
        (
            vec![good.to_str().unwrap(), "--camera", "no_k.yaml", "--dictionary", "4x4_50", "--size-m", "0.05"],
            "no_k.yaml: camera_matrix: missing",
        ),
        (
            vec![good.to_str().unwrap(), "--camera", camera.to_str().unwrap(), "--dictionary", "7x7_1000", "--size-m", "0.05"],
            "--dictionary: unknown dictionary \"7x7_1000\" (known: 4x4_50, 5x5_100, 6x6_250, 36h11)",
        ),
        (
            vec![good.to_str().unwrap(), "--camera", camera.to_str().unwrap(), "--dictionary", "4x4_50", "--size-m=-1"],
            "--size-m: -1 is not a marker side",
        ),
        (
            vec![good.to_str().unwrap(), "broken.png", "--camera", camera.to_str().unwrap(), "--dictionary", "4x4_50", "--size-m", "0.05", "--json"],
            "broken.png: not a readable PNG or JPEG image",
        ),
        (
            vec![good.to_str().unwrap(), "missing.png", "--camera", camera.to_str().unwrap(), "--dictionary", "4x4_50", "--size-m", "0.05"],
            "missing.png: cannot read",
        ),
        (
            vec![other_size.to_str().unwrap(), "--camera", camera.to_str().unwrap(), "--dictionary", "36h11", "--size-m", "0.05"],
            "34139872896_defdb2f8d9_c.jpg: the image is 799x533 but",
        ),
    ];
    for (args, message) in cases {
        let output = run(&args);
        assert_eq!(
            output.status.code(),
            Some(2),
            "{args:?}: {}",
            stderr(&output)
        );
        assert!(
            stderr(&output).contains(message),
            "{args:?}: {}",
            stderr(&output)
        );
        assert_eq!(stdout(&output), "", "no partial output for {args:?}");
    }
}
