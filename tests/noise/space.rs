//! Reflected Brownian motion in space: free particles released at one point fill a ball and a
//! torus uniformly, with the schemes whose wall rule has no atom on the wall; every particle stays
//! in Ω̄ after every step.

use super::stochastic;
use crate::common::statistics::{kolmogorov_smirnov, ks_critical};
use confine::physics::energy::Energy;
use confine::physics::geometry::{BoundaryQuery, Contour, Domain, Domain3, Role, Solid, Sweep};
use confine::physics::integrator::Integrator;
use confine::physics::interaction::Interaction;
use confine::physics::{Positions, Vec2, Vec3};

fn revolved(centre: Vec2, radius: f64) -> Domain3 {
    let section = Domain::new(vec![(Contour::circle(centre, radius), Role::Outer)]).unwrap();
    Domain3::new(
        Solid::new(1, section, Sweep::about_x_axis()).unwrap(),
        Vec::new(),
    )
    .unwrap()
}

/// `n` free particles from `start` at temperature `temperature`, stepped to `time`.
fn diffuse(
    domain: &Domain3,
    start: Vec3,
    name: &str,
    n: usize,
    dt: f64,
    time: f64,
) -> Positions<3> {
    let energy = Energy::<3> {
        interaction: Interaction::without_pairs(),
        ..Default::default()
    };
    let mut pos = Positions::new(&vec![start; n]);
    let mut stepper =
        Integrator::<3>::new(stochastic(name), n, dt).with_noise(&vec![0.5; n], 11, 0);
    for k in 0..(time / dt).round() as u64 {
        stepper.advance(&energy, domain, k as f64 * dt, &mut pos, dt);
        for p in pos.iter() {
            assert!(
                domain.signed_distance(p) <= 1e-12,
                "{name}: {p} outside at step {k}"
            );
        }
    }
    pos
}

#[test]
fn free_diffusion_fills_the_ball_and_the_torus_uniformly() {
    let n = 20_000;
    let critical = ks_critical(n);
    let ball = revolved(Vec2::zeros(), 1.0);
    // A torus: the tube of radius a = 0.4 about the circle of radius 1. Uniform in it, the
    // coordinate along the axis has the semicircle law on [−a, a] (the tube's section weighted
    // by the distance from the axis, which is symmetric about 1 there).
    let a = 0.4;
    let torus = revolved(Vec2::new(0.0, 1.0), a);
    let semicircle = |u: f64| {
        let u = u.clamp(-a, a);
        0.5 + (u * (a * a - u * u).sqrt() + a * a * (u / a).asin()) / (std::f64::consts::PI * a * a)
    };
    // The radial law's KS distance at Δt = 4e-3, 2e-3 and 1e-3 measured 0.0098, 0.0059, 0.0072
    // (em-symmetrized) and 0.0109, 0.0089, 0.0079 (em-half-space): the step's bias at the curved
    // wall shows at 4e-3, so the ball is run at 2e-3.
    for name in ["em-symmetrized", "em-half-space"] {
        let in_ball = diffuse(&ball, Vec3::zeros(), name, n, 2e-3, 4.0);
        // Uniform in the ball: the distance from the centre has the law r³.
        let radial = kolmogorov_smirnov(in_ball.iter().map(|p| p.norm()).collect(), |r| r.powi(3));
        // And no direction is preferred: the height x₃ has the ball's marginal density
        // (3/4)(1 − x₃²), which the third component of the noise has to fill.
        let height = kolmogorov_smirnov(in_ball.iter().map(|p| p.z).collect(), |z| {
            let z = z.clamp(-1.0, 1.0);
            0.5 + 0.75 * (z - z * z * z / 3.0)
        });
        let in_torus = diffuse(&torus, Vec3::new(0.0, 1.0, 0.0), name, n, 4e-3, 2.0);
        let axial = kolmogorov_smirnov(in_torus.iter().map(|p| p.x).collect(), semicircle);
        eprintln!("{name}: KS radial {radial:.4}, height {height:.4}, torus {axial:.4}, critical {critical:.4}");
        assert!(radial < critical, "{name}: radial KS {radial}");
        assert!(height < critical, "{name}: x₃ KS {height}");
        assert!(axial < critical, "{name}: torus KS {axial}");
    }
}

/// An ensemble in space bins by what Ω is: shells about the centre of the ball (a bin of the
/// outer shell holds the points just inside the sphere), rings about the axis of a pipe, rings
/// about the centre line of a round duct, and bands across an extruded channel. The ball's
/// centre and radius come from its section's drawn wall, as in the plane: to 1e-4.
#[test]
fn a_domain_in_space_is_profiled_about_its_centre_its_axis_or_across_its_walls() {
    use confine::physics::simulation::{Profile, PROFILE_BINS};
    let ball = Profile::of(&revolved(Vec2::zeros(), 1.0));
    let Profile::Radial { centre, radius } = ball else {
        panic!("a ball is profiled about its centre: {ball:?}");
    };
    assert!(
        centre.norm() < 1e-4 && (radius - 1.0).abs() < 1e-4,
        "{ball:?}"
    );
    assert_eq!(centre.y, 0.0, "the centre is on the axis: {ball:?}");
    assert_eq!(
        ball.bin(Vec3::new(0.0, 0.0, 1.0 - 1e-6)),
        Some(PROFILE_BINS - 1)
    );
    assert_eq!(ball.bin(Vec3::new(0.3, -0.4, 0.1)), Some(20));
    // Shells: 4π/3 (r₂³ − r₁³), together the ball's volume.
    let volume: f64 = (0..PROFILE_BINS).map(|k| ball.bin_measure(k)).sum();
    assert!((volume - 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3)).abs() < 1e-12);
    assert!(
        ball.describe().contains("per unit volume"),
        "{}",
        ball.describe()
    );

    let pipe = space_domain("pipe");
    let Profile::AboutAxis {
        origin,
        axis,
        radius,
    } = Profile::of(&pipe)
    else {
        panic!("a pipe is profiled about its axis");
    };
    assert!(origin.norm() < 1e-12 && (axis - Vec3::x()).norm() < 1e-12);
    assert!((radius - 0.6).abs() < 1e-9, "{radius}");
    let profile = Profile::of(&pipe);
    // Along the axis the bin does not change; 0.31 from it is just past halfway out.
    assert_eq!(profile.bin(Vec3::new(-40.0, 0.0, 0.31)), Some(20));
    assert_eq!(profile.bin(Vec3::new(7.0, 0.18, -0.25)), Some(20));
    let section: f64 = (0..PROFILE_BINS).map(|k| profile.bin_measure(k)).sum();
    assert!((section - std::f64::consts::PI * 0.36).abs() < 1e-9);

    let extruded = |section: Domain| {
        Domain3::new(
            Solid::new(1, section, Sweep::Extrusion).unwrap(),
            Vec::new(),
        )
        .unwrap()
    };
    let round = Domain::new(vec![(
        Contour::circle(Vec2::new(1.0, 2.0), 0.5),
        Role::Outer,
    )])
    .unwrap();
    let duct = Profile::of(&extruded(round));
    let Profile::AboutAxis {
        origin,
        axis,
        radius,
    } = duct
    else {
        panic!("a round duct is profiled about its centre line: {duct:?}");
    };
    assert!((origin - Vec3::new(1.0, 2.0, 0.0)).norm() < 1e-9 && axis == Vec3::z());
    assert!((radius - 0.5).abs() < 1e-9);
    let slot = Profile::of(&extruded(crate::noise::catalogue_domain("channel")));
    let Profile::Across { normal, low, high } = slot else {
        panic!("an extruded channel is profiled across its walls: {slot:?}");
    };
    assert!(normal == Vec3::y() && low.abs() < 1e-12 && (high - 1.2).abs() < 1e-12);
}

fn space_domain(name: &str) -> Domain3 {
    use confine::scene::{catalog, AnySceneFile, Overrides};
    match catalog::load_any(name).unwrap() {
        AnySceneFile::Space(file) => {
            file.into_space_scene(&Overrides::default())
                .unwrap()
                .setup
                .domain
        }
        AnySceneFile::Plane(_) => panic!("{name} is planar"),
    }
}

/// The free particles of `surface` (a scene file's `[[surface]]`s) from the box `start`, at
/// T = 0.5, as a scene file in space.
fn free_in_space(surface: &str, start: &str) -> String {
    format!(
        r#"
name = "free-in-space"
description = "free particles in space"
dimension = 3
[run]
dt = 0.01
t_end = 3.0
seed = 1
log_every = 50
[interaction]
law = "riesz"
s = 1.0
strength = [[0.0]]
{surface}
[[species]]
name = "free"
count = 100
initial = {{ kind = "grid", {start} }}
[noise]
temperature = 0.5
"#
    )
}

/// The density profile of every logged step of an ensemble's recording.
fn densities(recording: &serde_json::Value) -> Vec<Vec<f64>> {
    recording["bars"]["/ensemble/density"]
        .as_array()
        .unwrap()
        .iter()
        .map(|bar| {
            bar[1]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect()
        })
        .collect()
}

/// `--ensemble 8` in space, through the binary: free diffusion from a small cube in the unit
/// ball has a density per unit volume that integrates to 1 over the shells at every logged step
/// and ends flat at 3/(4π); the wall layer (one shell, 1/40 thick) holds 1 − (39/40)³ = 0.0731 of
/// it, and the mirror leaves nobody on ∂Ω. In the pipe of radius 0.6 the density per unit area
/// of the cross-section integrates to 1 over its rings and ends flat at 1/(0.36π).
#[test]
fn an_ensemble_in_space_records_the_density_of_the_ball_and_of_the_pipe() {
    use crate::common::*;
    use std::f64::consts::PI;
    let dir = scratch("noise-ensemble-space");
    let ball = r#"
[[surface]]
sweep = "revolution"
[[surface.section]]
shape = "circle"
center = [0.0, 0.0]
radius = 1.0
"#;
    let pipe = r#"
[[surface]]
sweep = "revolution"
[[surface.section]]
shape = "path"
role = "wall"
interior = "left"
ends = "infinite"
start = [-5.0, -0.6]
edges = [{ line_to = [10.0, -0.6] }]
[[surface.section]]
shape = "path"
role = "wall"
interior = "left"
ends = "infinite"
start = [10.0, 0.6]
edges = [{ line_to = [-5.0, 0.6] }]
"#;
    let cube = "min = [-0.3, -0.3, -0.3], max = [0.3, 0.3, 0.3]";
    let shell =
        |k: usize| 4.0 / 3.0 * PI * (((k + 1) as f64 / 40.0).powi(3) - (k as f64 / 40.0).powi(3));
    let ring = |k: usize| PI * (((k + 1) as f64 * 0.015).powi(2) - (k as f64 * 0.015).powi(2));
    for (name, surface, measure, uniform) in [
        (
            "ball",
            ball,
            &shell as &dyn Fn(usize) -> f64,
            3.0 / (4.0 * PI),
        ),
        ("pipe", pipe, &ring, 1.0 / (0.36 * PI)),
    ] {
        let scene = dir.join(format!("{name}.toml"));
        std::fs::write(&scene, free_in_space(surface, cube)).unwrap();
        let path = dir.join(format!("{name}.rrd"));
        let out = confine_ok(
            &[
                "--scene",
                scene.to_str().unwrap(),
                "--ensemble",
                "8",
                "--quiet",
                "--force",
                "--save",
                path.to_str().unwrap(),
            ],
            &dir,
        );
        assert!(out.contains("ensemble of 8 realisations at t = 3"), "{out}");
        assert_verifies(&path);
        let recording = read_recording(&path);
        let bars = densities(&recording);
        assert_eq!(bars.len(), 300 / 50 + 1, "{name}");
        for density in &bars {
            let mass: f64 = density
                .iter()
                .enumerate()
                .map(|(k, d)| d * measure(k))
                .sum();
            assert!((mass - 1.0).abs() < 1e-3, "{name}: mass {mass}");
        }
        // The outer half of the bins holds most of the 800 particles, a few dozen a bin.
        let last = bars.last().unwrap();
        let outer = (20..40).map(|k| last[k] * measure(k)).sum::<f64>()
            / (20..40).map(measure).sum::<f64>();
        assert!(
            (outer / uniform - 1.0).abs() < 0.3,
            "{name}: outer density {outer}"
        );
        assert_eq!(
            series(&recording, "/ensemble/wall_fraction/high")
                .iter()
                .map(|s| s.1)
                .fold(0.0, f64::max),
            0.0,
            "{name}"
        );
        if name == "ball" {
            let layer = series(&recording, "/ensemble/layer_fraction/mean");
            let spread = series(&recording, "/ensemble/layer_fraction/high");
            let end = layer.last().unwrap().1;
            let band = spread.last().unwrap().1 - end;
            assert!(
                (end - 0.0731).abs() < band + 0.01,
                "layer fraction {end} ± {band}"
            );
        }
    }
}
