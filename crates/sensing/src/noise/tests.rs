//! Unit tests of `noise`, beside the code they test.

use super::*;

const DRAWS: usize = 20_000;

fn cube_at(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

fn std_dev(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
}

fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

/// Relative difference of an empirical figure from its configured value.
fn rel_err(empirical: f64, configured: f64) -> f64 {
    (empirical - configured).abs() / configured
}

#[test]
fn default_is_the_section_8_recommendation() {
    let noise = CameraNoise::default();
    assert!(noise.is_valid());
    assert!((noise.sigma_lateral_m - 0.0003).abs() < 1e-12);
    assert!((noise.sigma_depth_m - 0.005).abs() < 1e-12);
    assert!((noise.sigma_yaw_rad.to_degrees() - 0.5).abs() < 1e-9);
    let tilt_deg = noise.sigma_tilt_rad.to_degrees();
    assert!((2.0..=8.0).contains(&tilt_deg));
    assert!((noise.flip_probability - 0.03).abs() < 1e-12);
    assert!((noise.dropout_probability - 0.03).abs() < 1e-12);
    assert!((noise.bias_depth_max_m - 0.010).abs() < 1e-12);
    assert!((noise.bias_lateral_max_m - 0.001).abs() < 1e-12);
    assert!(CameraNoise::none().is_valid());
}

#[test]
fn no_noise_reports_the_true_pose() {
    let mut camera = Camera::overhead(CameraNoise::none(), 7);
    let truth = cube_at(0.45, 0.15, 0.025, 0.3);
    for _ in 0..100 {
        let obs = camera.observe("c", "cube", &truth, false).expect("visible");
        assert_eq!(obs.id, "c");
        assert_eq!(obs.class, "cube");
        assert!(
            (obs.world_from_object.translation.vector - truth.translation.vector).norm() < 1e-12
        );
        assert!(obs.world_from_object.rotation.angle_to(&truth.rotation) < 1e-9);
    }
}

#[test]
fn position_sigmas_match_configuration() {
    let noise = CameraNoise {
        dropout_probability: 0.0,
        ..CameraNoise::default()
    };
    let mut camera = Camera::overhead(noise.clone(), 11);
    // Straight under the camera the ray is world −z: lateral = world x, y; depth = world z.
    let truth = cube_at(0.45, 0.0, 0.025, 0.0);
    let (mut xs, mut ys, mut zs) = (vec![], vec![], vec![]);
    for _ in 0..DRAWS {
        let obs = camera
            .observe("c", "cube", &truth, false)
            .expect("no dropouts");
        let p = obs.world_from_object.translation.vector;
        xs.push(p.x);
        ys.push(p.y);
        zs.push(p.z);
    }
    assert!(
        rel_err(std_dev(&xs), noise.sigma_lateral_m) < 0.04,
        "σx {}",
        std_dev(&xs)
    );
    assert!(
        rel_err(std_dev(&ys), noise.sigma_lateral_m) < 0.04,
        "σy {}",
        std_dev(&ys)
    );
    assert!(
        rel_err(std_dev(&zs), noise.sigma_depth_m) < 0.04,
        "σz {}",
        std_dev(&zs)
    );
    // The static bias shows as a mean offset within its bounds, and equals the drawn bias.
    let (bias_depth, bias_lateral) = camera.object_bias_m("c");
    assert!(bias_depth.abs() <= noise.bias_depth_max_m);
    assert!(bias_lateral
        .iter()
        .all(|b| b.abs() <= noise.bias_lateral_max_m));
    // Depth along the ray (−z) increases with a positive bias: the point moves away.
    let standard_error = noise.sigma_depth_m / (DRAWS as f64).sqrt();
    assert!((mean(&zs) - (0.025 - bias_depth)).abs() < 5.0 * standard_error);
}

#[test]
fn depth_noise_lies_along_the_viewing_ray() {
    let noise = CameraNoise {
        dropout_probability: 0.0,
        bias_depth_max_m: 0.0,
        bias_lateral_max_m: 0.0,
        ..CameraNoise::default()
    };
    let mut camera = Camera::overhead(noise.clone(), 3);
    let truth = cube_at(0.75, 0.35, 0.025, 0.0);
    let camera_position = camera.world_from_camera().translation.vector;
    let ray = (truth.translation.vector - camera_position).normalize();
    let (mut along, mut across) = (vec![], vec![]);
    for _ in 0..DRAWS {
        let obs = camera.observe("c", "cube", &truth, false).expect("visible");
        let d = obs.world_from_object.translation.vector - truth.translation.vector;
        along.push(d.dot(&ray));
        across.push((d - ray * d.dot(&ray)).norm());
    }
    assert!(rel_err(std_dev(&along), noise.sigma_depth_m) < 0.04);
    // The norm of a 2-D Gaussian with σ per axis has mean σ·√(π/2).
    let expected_across = noise.sigma_lateral_m * (std::f64::consts::PI / 2.0).sqrt();
    assert!(rel_err(mean(&across), expected_across) < 0.04);
}

#[test]
fn rotation_sigmas_match_configuration() {
    let noise = CameraNoise {
        dropout_probability: 0.0,
        flip_probability: 0.0,
        ..CameraNoise::default()
    };
    let mut camera = Camera::overhead(noise.clone(), 5);
    let truth = cube_at(0.45, 0.0, 0.025, 0.4);
    let (mut yaw_errors, mut tilt_x, mut tilt_y) = (vec![], vec![], vec![]);
    for _ in 0..DRAWS {
        let obs = camera.observe("c", "cube", &truth, false).expect("visible");
        let error = obs.world_from_object.rotation * truth.rotation.inverse();
        let v = error.scaled_axis();
        // Small-angle split: tilt about world x and y, yaw about world z (the normal).
        tilt_x.push(v.x);
        tilt_y.push(v.y);
        yaw_errors.push(v.z);
    }
    assert!(rel_err(std_dev(&tilt_x), noise.sigma_tilt_rad) < 0.05);
    assert!(rel_err(std_dev(&tilt_y), noise.sigma_tilt_rad) < 0.05);
    // Yaw is small but mixes slightly with tilt at second order; a few % still holds.
    assert!(
        rel_err(std_dev(&yaw_errors), noise.sigma_yaw_rad) < 0.08,
        "σyaw {}",
        std_dev(&yaw_errors)
    );
}

#[test]
fn dropout_rate_matches_configuration() {
    let noise = CameraNoise {
        dropout_probability: 0.05,
        ..CameraNoise::default()
    };
    let mut camera = Camera::overhead(noise, 13);
    let truth = cube_at(0.45, -0.15, 0.025, 0.0);
    let missing = (0..DRAWS)
        .filter(|_| camera.observe("c", "cube", &truth, false).is_none())
        .count();
    let rate = missing as f64 / DRAWS as f64;
    // Binomial σ at p = 0.05, n = 20 000 is 0.0015.
    assert!((rate - 0.05).abs() < 0.005, "dropout rate {rate}");
}

#[test]
fn occluded_objects_are_never_seen_and_leave_the_stream_unchanged() {
    let truth = cube_at(0.45, 0.0, 0.025, 0.0);
    let mut a = Camera::overhead(CameraNoise::default(), 1);
    let mut b = Camera::overhead(CameraNoise::default(), 1);
    for _ in 0..10 {
        assert!(a.observe("c", "cube", &truth, true).is_none());
    }
    for _ in 0..50 {
        assert_eq!(
            a.observe("c", "cube", &truth, false),
            b.observe("c", "cube", &truth, false)
        );
    }
}

#[test]
fn flip_rate_and_size_match_configuration() {
    let noise = CameraNoise {
        sigma_tilt_rad: 0.0,
        sigma_yaw_rad: 0.0,
        dropout_probability: 0.0,
        flip_probability: 0.04,
        ..CameraNoise::default()
    };
    let mut camera = Camera::overhead(noise, 17);
    // Off-centre, so the viewing ray is tilted from the cube's top normal.
    let truth = cube_at(0.45, 0.3, 0.025, 0.2);
    let camera_position = camera.world_from_camera().translation.vector;
    let ray = (truth.translation.vector - camera_position).normalize();
    let true_tilt = (-ray).dot(&Vector3::z()).acos();
    assert!(true_tilt > 0.2);
    let mut flips = 0usize;
    for _ in 0..DRAWS {
        let obs = camera.observe("c", "cube", &truth, false).expect("visible");
        let normal = obs.world_from_object.rotation * Vector3::z();
        let error = normal.angle(&Vector3::z());
        if error > 1e-6 {
            // A flip doubles the apparent tilt: the normal error is twice the true tilt.
            assert!((error - 2.0 * true_tilt).abs() < 1e-9, "flip error {error}");
            flips += 1;
        }
    }
    let rate = flips as f64 / DRAWS as f64;
    assert!((rate - 0.04).abs() < 0.005, "flip rate {rate}");
}

#[test]
fn deterministic_for_a_seed_and_different_across_seeds() {
    let truth = cube_at(0.45, 0.0, 0.025, 0.0);
    let run = |seed: u64| -> Vec<Option<ObjectObs>> {
        let mut camera = Camera::overhead(CameraNoise::default(), seed);
        (0..200)
            .flat_map(|_| {
                [
                    camera.observe("a", "cube", &truth, false),
                    camera.observe("b", "cube", &truth, false),
                ]
            })
            .collect()
    };
    assert_eq!(run(42), run(42));
    assert_ne!(run(42), run(43));
}

#[test]
fn an_objects_stream_is_independent_of_other_objects() {
    let truth = cube_at(0.45, 0.0, 0.025, 0.0);
    let mut alone = Camera::overhead(CameraNoise::default(), 9);
    let mut crowded = Camera::overhead(CameraNoise::default(), 9);
    for _ in 0..100 {
        crowded.observe("other", "cube", &truth, false);
        assert_eq!(
            alone.observe("a", "cube", &truth, false),
            crowded.observe("a", "cube", &truth, false)
        );
    }
}

#[test]
fn biases_differ_between_objects_and_stay_within_bounds() {
    let noise = CameraNoise::default();
    let mut camera = Camera::overhead(noise.clone(), 21);
    let biases: Vec<f64> = (0..200)
        .map(|i| camera.object_bias_m(&format!("cube_{i}")).0)
        .collect();
    assert!(biases.iter().all(|b| b.abs() <= noise.bias_depth_max_m));
    // Uniform on [−10, 10] mm: σ = 10/√3 ≈ 5.8 mm; the sample must spread, not collapse.
    let spread = std_dev(&biases);
    assert!(spread > 0.004 && spread < 0.0075, "bias spread {spread}");
}

#[test]
fn invalid_models_are_sanitized_not_panicking() {
    let noise = CameraNoise {
        sigma_lateral_m: f64::NAN,
        sigma_depth_m: -0.005,
        flip_probability: 3.0,
        dropout_probability: f64::INFINITY,
        ..CameraNoise::default()
    };
    assert!(!noise.is_valid());
    let mut camera = Camera::overhead(noise, 0);
    assert!(camera.noise().is_valid());
    let truth = cube_at(0.45, 0.0, 0.025, 0.0);
    let obs = camera
        .observe("c", "cube", &truth, false)
        .expect("no dropout");
    let p = obs.world_from_object.translation.vector;
    assert!(p.iter().all(|v| v.is_finite()));
    // Objects behind the camera are not seen.
    assert!(camera
        .observe("c", "cube", &cube_at(0.45, 0.0, 2.0, 0.0), false)
        .is_none());
}
