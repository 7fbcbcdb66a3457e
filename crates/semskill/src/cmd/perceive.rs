//! `semskill perceive`: a real cell's teaching run (images with their times, a marker map, the
//! robot's log, the button presses) to a `semskill-demo` v1 recording (docs/perceive.md). The
//! files are read here; the alignment is the `perceive` crate's.

use crate::exit::{bad_input, CmdResult, Code, OrBadInput};
use crate::fsutil;
use perceive::align::Sources;
use perceive::{MarkerMap, Options, SeenImage};
use std::path::{Path, PathBuf};

/// The command line of `semskill perceive`.
pub struct Args {
    pub camera: PathBuf,
    pub markers: PathBuf,
    pub images: PathBuf,
    pub robot: PathBuf,
    pub events: PathBuf,
    pub out: PathBuf,
    pub detections: Option<PathBuf>,
    pub tolerance: f64,
}

fn name(path: &Path) -> String {
    path.display().to_string()
}

pub fn run(args: &Args) -> CmdResult {
    if !(args.tolerance.is_finite() && args.tolerance > 0.0) {
        return Err(bad_input(format!(
            "--tolerance {}: seconds, more than 0",
            args.tolerance
        )));
    }
    fsutil::check_output_file(&args.out)?;
    let map = MarkerMap::from_toml_str(&super::read_text(&args.markers)?, &name(&args.markers))
        .or_bad_input()?;
    let camera_text = super::read_text(&args.camera)?;
    // The camera must have intrinsics even when the detections come from a file.
    vision::Camera::from_yaml(&camera_text, &name(&args.camera)).or_bad_input()?;
    let times = image_times(&args.images)?;
    let robot = perceive::parse_robot_log(&super::read_text(&args.robot)?, &name(&args.robot))
        .or_bad_input()?;
    let presses = perceive::parse_events(&super::read_text(&args.events)?, &name(&args.events))
        .or_bad_input()?;
    let images = match &args.detections {
        Some(path) => from_detections(path, &times)?,
        None => detect(&args.images, &camera_text, &args.camera, &map, &times)?,
    };
    let sources = Sources {
        images: name(&args.images),
        robot: name(&args.robot),
        events: name(&args.events),
    };
    let options = Options {
        tolerance_s: args.tolerance,
    };
    let perceived =
        perceive::perceive(&map, &images, &robot, &presses, &sources, &options).or_bad_input()?;
    for report in &perceived.reports {
        eprintln!("semskill: perceive: {report}");
    }
    fsutil::write_file_atomically(&args.out, &perceived.to_jsonl())?;
    let seen: usize = perceived.frames.iter().map(|f| f.objects.len()).sum();
    fsutil::print(&format!(
        "wrote {}: {} frame(s) from {} image(s) ({} left out) and {} press(es), {seen} object pose(s)\n",
        args.out.display(),
        perceived.frames.len(),
        images.len() - perceived.images_left_out,
        perceived.images_left_out,
        presses.len()
    ))?;
    Ok(Code::Success)
}

/// Each image's time: from `DIR/times.csv`, which must list every image of the folder and only
/// those, or, without it, from the images' names (docs/perceive.md).
fn image_times(dir: &Path) -> CmdResult<Vec<perceive::ImageTime>> {
    let files = image_files(dir)?;
    let times_path = dir.join("times.csv");
    if !times_path.exists() {
        let files: Vec<String> = files.into_iter().collect();
        return perceive::times_from_names(&files, &name(dir)).or_bad_input();
    }
    let times = perceive::parse_times(&super::read_text(&times_path)?, &name(&times_path))
        .or_bad_input()?;
    for file in &files {
        if !times.iter().any(|t| &t.file == file) {
            return Err(bad_input(format!(
                "{}: no timestamp: the image is not listed in {}",
                dir.join(file).display(),
                times_path.display()
            )));
        }
    }
    for t in &times {
        if !files.contains(&t.file) {
            return Err(bad_input(format!(
                "{}:{}: file: {} is not an image in {}",
                times_path.display(),
                t.line,
                t.file,
                dir.display()
            )));
        }
    }
    Ok(times)
}

/// The PNG and JPEG files of a folder, by name.
fn image_files(dir: &Path) -> CmdResult<std::collections::BTreeSet<String>> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| bad_input(format!("{}: cannot read the folder: {e}", dir.display())))?;
    let mut files = std::collections::BTreeSet::new();
    for entry in entries {
        let entry = entry
            .map_err(|e| bad_input(format!("{}: cannot read the folder: {e}", dir.display())))?;
        let file = entry.file_name().to_string_lossy().to_string();
        let lower = file.to_ascii_lowercase();
        if [".png", ".jpg", ".jpeg"].iter().any(|x| lower.ends_with(x)) {
            files.insert(file);
        }
    }
    Ok(files)
}

/// The images' markers from a detections file: one line per image.
fn from_detections(path: &Path, times: &[perceive::ImageTime]) -> CmdResult<Vec<SeenImage>> {
    let mut by_name =
        perceive::parse_detections(&super::read_text(path)?, &name(path)).or_bad_input()?;
    times
        .iter()
        .map(|t| {
            let (_, markers) = by_name.remove(&t.file).ok_or_else(|| {
                bad_input(format!(
                    "{}: no line for the image {}",
                    path.display(),
                    t.file
                ))
            })?;
            Ok(SeenImage {
                file: t.file.clone(),
                t: t.t,
                markers,
            })
        })
        .collect()
}

/// The images' markers, detected in each image.
fn detect(
    dir: &Path,
    camera_text: &str,
    camera_path: &Path,
    map: &MarkerMap,
    times: &[perceive::ImageTime],
) -> CmdResult<Vec<SeenImage>> {
    let camera = vision::Camera::from_yaml(camera_text, &name(camera_path)).or_bad_input()?;
    times
        .iter()
        .map(|t| {
            let path = dir.join(&t.file);
            let bytes = super::read_bytes(&path)?;
            let markers = perceive::see_image(&bytes, &name(&path), &camera, map).or_bad_input()?;
            Ok(SeenImage {
                file: t.file.clone(),
                t: t.t,
                markers,
            })
        })
        .collect()
}
