//! Scenes in space through the binary: each of the six runs by name, its recording verifies and
//! reads back with every particle inside Ω, the energy falling, the walls drawn and the slab
//! holding exactly the particles within it; the recorded positions are the library's own run;
//! `--track`, `--arrows`, `--table`, `--compare` and the octree through the binary; the
//! planar-only flags, and scene files wrong in space, are one clear error each.

use crate::common::*;
use confine::output::Slab;
use confine::physics::geometry::BoundaryQuery;
use confine::physics::observer::{Frame, Observer, ObserverError};
use confine::physics::simulation;
use confine::physics::vectors::Vec3;
use confine::scene::{catalog, AnySceneFile, Overrides, SpaceScene};

/// Positions are recorded in f32: at |x| ≤ 10 their rounding is below 1e-6.
const F32_SLACK: f64 = 1e-6;

fn space_scene(name: &str, overrides: &Overrides) -> SpaceScene {
    match catalog::load_any(name).unwrap() {
        AnySceneFile::Space(file) => file.into_space_scene(overrides).unwrap(),
        AnySceneFile::Plane(_) => panic!("{name} is planar"),
    }
}

const SHORT: [&str; 6] = ["--quiet", "--n", "200", "--log-every", "5", "--t-end"];

#[test]
fn every_scene_in_space_runs_by_name_inside_its_walls_with_falling_energy_and_its_slab() {
    let dir = scratch("space-scenes");
    for (name, _) in catalog::BUILTIN_IN_SPACE {
        let scene = space_scene(
            name,
            &Overrides {
                n: Some(200),
                ..Default::default()
            },
        );
        let t_end = (40.0 * scene.setup.run.dt).to_string();
        let file = dir.join(format!("{name}.rrd"));
        let mut args = SHORT.to_vec();
        args.extend([
            t_end.as_str(),
            "--scene",
            name,
            "--save",
            file.to_str().unwrap(),
        ]);
        let out = confine_ok(&args, &dir);
        assert!(
            out.contains("40 rk4 steps") && out.contains("E rose in no step"),
            "{name}: {out}"
        );
        assert_verifies(&file);
        let recording = read_recording(&file);
        let frames = logged_points(&recording, "frames3d", 3);
        let logged: Vec<u64> = frames.iter().map(|f| f.0).collect();
        assert_eq!(logged, (0..=40).step_by(5).collect::<Vec<u64>>(), "{name}");
        let slab = Slab::for_scene(&scene);
        let slab_frames = logged_points(&recording, "slab", 2);
        assert_eq!(slab_frames.len(), frames.len(), "{name}");
        for ((step, points), (_, flat)) in frames.iter().zip(&slab_frames) {
            assert_eq!(points.len(), 200, "{name} step {step}");
            let mut within = 0;
            for p in points {
                let p = Vec3::new(p[0], p[1], p[2]);
                let outside = scene.setup.domain.signed_distance(p);
                assert!(
                    outside <= F32_SLACK,
                    "{name} step {step}: {p} is {outside:e} outside Ω"
                );
                within += usize::from(slab.coordinates(p).is_some());
            }
            // The slab view holds the particles within the slab, none else (up to the few
            // whose distance to its plane f32 rounding moves across its faces).
            assert!(
                within.abs_diff(flat.len()) <= 2,
                "{name} step {step}: {within} vs {}",
                flat.len()
            );
            assert!(!flat.is_empty(), "{name} step {step}: an empty slab");
        }
        let energy = series(&recording, "/energy");
        assert_eq!(energy.len(), 41, "{name}");
        assert!(
            energy
                .windows(2)
                .all(|w| w[1].1 <= w[0].1 + 1e-12 * w[0].1.abs()),
            "{name}: E rose"
        );
        assert!(energy[40].1 < energy[0].1, "{name}: E did not fall");
        // The walls as a wireframe in space and as their cut in the slab, x₃ up in space.
        let statics = &recording["static"];
        assert!(
            statics["/space/walls"]["LineStrips3D:strips"]
                .as_array()
                .is_some_and(|s| s.len() >= 16),
            "{name}: {}",
            statics["/space/walls"]
        );
        assert!(
            statics["/slab/plane/walls"]["LineStrips2D:strips"]
                .as_array()
                .is_some_and(|s| !s.is_empty()),
            "{name}"
        );
        assert!(
            statics["/space"].to_string().contains("ViewCoordinates"),
            "{name}: {}",
            statics["/space"]
        );
    }
}

/// Records the library's own run, frame by frame.
#[derive(Default)]
struct Positions3(Vec<(u64, Vec<Vec3>)>);

impl Observer<3> for &mut Positions3 {
    fn frame(&mut self, frame: &Frame<'_, 3>) -> Result<(), ObserverError> {
        if let Some(pos) = frame.positions {
            self.0.push((frame.step, pos.iter().collect()));
        }
        Ok(())
    }
}

#[test]
fn a_recorded_run_in_space_is_the_library_run_of_its_scene() {
    let dir = scratch("space-library");
    let file = dir.join("pipe-cup.rrd");
    let mut args = SHORT.to_vec();
    args.extend([
        "10",
        "--scene",
        "pipe-cup",
        "--save",
        file.to_str().unwrap(),
    ]);
    confine_ok(&args, &dir);
    let recorded = logged_points(&read_recording(&file), "frames3d", 3);
    let scene = space_scene(
        "pipe-cup",
        &Overrides {
            n: Some(200),
            t_end: Some(10.0),
            log_every: Some(5),
            ..Default::default()
        },
    );
    let mut library = Positions3::default();
    simulation::run(&scene.setup, &mut library).unwrap();
    assert_eq!(recorded.len(), library.0.len());
    for ((step, points), (own_step, own)) in recorded.iter().zip(&library.0) {
        assert_eq!(step, own_step);
        for (p, q) in points.iter().zip(own) {
            // The f32 of the recording, read back through JSON: within its rounding.
            for k in 0..3 {
                let rounding = 1e-7 * q[k].abs().max(1e-3);
                assert!((p[k] - q[k]).abs() <= rounding, "step {step}: {p:?} vs {q}");
            }
        }
    }
}

/// `--track` and `--arrows` in space: every step the tracked particles' distance to ∂Ω (that of
/// their recorded positions) and F·ν, their trajectories and the arrows with every frame.
#[test]
fn track_and_arrows_record_in_space() {
    let dir = scratch("space-track");
    let file = dir.join("tracked.rrd");
    let mut args = SHORT.to_vec();
    args.extend([
        "10",
        "--scene",
        "ball-case2",
        "--track",
        "0,5",
        "--arrows",
        "--save",
        file.to_str().unwrap(),
    ]);
    confine_ok(&args, &dir);
    let recording = read_recording(&file);
    let scene = space_scene(
        "ball-case2",
        &Overrides {
            n: Some(200),
            ..Default::default()
        },
    );
    let frames = logged_points(&recording, "frames3d", 3);
    assert_eq!(frames.len(), 5);
    for id in [0usize, 5] {
        let distance = series(&recording, &format!("/tracks/{id}/distance_to_wall"));
        let push = series(&recording, &format!("/tracks/{id}/f_dot_nu"));
        assert_eq!((distance.len(), push.len()), (21, 21), "particle {id}");
        assert!(
            distance.iter().all(|d| d.1 >= -1e-12),
            "particle {id}: {distance:?}"
        );
        for (step, points) in &frames {
            let p = &points[id];
            let recorded = -scene
                .setup
                .domain
                .signed_distance(Vec3::new(p[0], p[1], p[2]));
            let logged = distance[*step as usize].1;
            assert!(
                (recorded - logged).abs() < 1e-6,
                "particle {id} step {step}: {logged} logged, {recorded} at its recorded position"
            );
        }
        for entity in [
            format!("/space/tracks/{id}"),
            format!("/space/tracks/{id}/now"),
        ] {
            assert_eq!(
                recording["entities"][&entity]["temporal_rows"],
                serde_json::json!(5),
                "{entity}"
            );
        }
    }
    for entity in ["/space/arrows/force", "/space/arrows/velocity"] {
        assert_eq!(
            recording["entities"][entity]["temporal_rows"],
            serde_json::json!(5),
            "{entity}"
        );
    }
}

/// `--table` in space: pyarrow reads the rows with a third coordinate and force component, every
/// position exactly the library run's and every wall distance that of its position.
#[test]
fn the_table_of_a_run_in_space_holds_the_library_run_exactly() {
    let dir = scratch("space-table");
    let (table, recording) = (dir.join("run.arrow"), dir.join("run.rrd"));
    let mut args = SHORT.to_vec();
    args.extend([
        "10",
        "--scene",
        "pipe-bump",
        "--table",
        table.to_str().unwrap(),
        "--save",
        recording.to_str().unwrap(),
    ]);
    confine_ok(&args, &dir);
    let output = std::process::Command::new(python())
        .arg("-c")
        .arg(
            "import pyarrow.feather as f\nt = f.read_table('run.arrow')\nprint(','.join(t.column_names))\nfor r in t.to_pylist():\n    print(r['step'], r['particle'], repr(r['x']), repr(r['y']), repr(r['z']), repr(r['wall_distance']), repr(r['fz']))",
        )
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", text(&output));
    let printed = String::from_utf8(output.stdout).unwrap();
    let mut lines = printed.lines();
    assert_eq!(
        lines.next(),
        Some("step,time,particle,x,y,z,group,state,on_wall,wall_distance,f_dot_nu,fx,fy,fz,energy")
    );
    let scene = space_scene(
        "pipe-bump",
        &Overrides {
            n: Some(200),
            t_end: Some(10.0),
            log_every: Some(5),
            ..Default::default()
        },
    );
    let mut library = Positions3::default();
    simulation::run(&scene.setup, &mut library).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(' ').collect()).collect();
    assert_eq!(rows.len(), 200 * library.0.len());
    for (row, (step, i)) in rows.iter().zip(
        library
            .0
            .iter()
            .flat_map(|(step, points)| (0..points.len()).map(move |i| (*step, i))),
    ) {
        assert_eq!(
            (
                row[0].parse::<u64>().unwrap(),
                row[1].parse::<usize>().unwrap()
            ),
            (step, i)
        );
        let own = library.0.iter().find(|f| f.0 == step).unwrap().1[i];
        let p = Vec3::new(
            row[2].parse().unwrap(),
            row[3].parse().unwrap(),
            row[4].parse().unwrap(),
        );
        assert_eq!(p, own, "step {step}, particle {i}");
        let distance: f64 = row[5].parse().unwrap();
        assert_eq!(
            distance,
            -scene.setup.domain.signed_distance(p),
            "step {step}, particle {i}"
        );
        assert!(row[6].parse::<f64>().unwrap().is_finite());
    }
}

/// `--compare` in space: one energy curve per value on the simulated time axis, the curve at the
/// scene's own Δt the single run's energies.
#[test]
fn compare_runs_a_scene_in_space_once_per_value() {
    let dir = scratch("space-compare");
    let base = [
        "--quiet",
        "--scene",
        "ball-case1",
        "--n",
        "100",
        "--t-end",
        "5",
    ];
    let run = |file: &str, extra: &[&str]| {
        let path = dir.join(file);
        let mut args = base.to_vec();
        args.extend(extra);
        args.extend(["--save", path.to_str().unwrap()]);
        confine_ok(&args, &dir);
        read_recording(&path)
    };
    let compared = run("compare.rrd", &["--compare", "dt=0.5,0.25"]);
    let single = series(&run("single.rrd", &[]), "/energy");
    let coarse = timed_series(&compared, "/compare/dt_0.5");
    let fine = timed_series(&compared, "/compare/dt_0.25");
    assert_eq!((coarse.len(), fine.len()), (11, 21));
    assert_eq!(
        coarse.iter().map(|e| e.1).collect::<Vec<_>>(),
        single.iter().map(|e| e.1).collect::<Vec<_>>()
    );
    assert_eq!(coarse[10].0, 5.0);
    assert_eq!(fine[20].0, 5.0);
    assert_eq!(coarse[0].1, fine[0].1, "both start from the same X°");
}

/// The octree sums a scene in space to the direct sum's energies within its accuracy (an rms
/// force error of 1e-7 at its defaults, `laws::octree`), and `auto` takes the direct sum below
/// 20 000 particles.
#[test]
fn the_octree_runs_a_scene_in_space_to_the_direct_sums_energies() {
    let dir = scratch("space-octree");
    let energies = |forces: &str| {
        let file = dir.join(format!("{forces}.rrd"));
        let mut args = vec!["--quiet", "--n", "3000", "--log-every", "5", "--t-end"];
        args.extend([
            "10",
            "--scene",
            "ball-case2",
            "--forces",
            forces,
            "--save",
            file.to_str().unwrap(),
        ]);
        confine_ok(&args, &dir);
        series(&read_recording(&file), "/energy")
    };
    let (direct, tree, auto) = (energies("direct"), energies("tree"), energies("auto"));
    assert_eq!(direct.len(), 21);
    for ((step, d), (_, t)) in direct.iter().zip(&tree) {
        assert!(
            (t - d).abs() <= 1e-7 * d.abs(),
            "step {step}: octree {t} vs direct {d}"
        );
    }
    // Far clusters acted through their proxies: more than round-off apart.
    let gap = direct
        .iter()
        .zip(&tree)
        .map(|(d, t)| (t.1 - d.1).abs() / d.1.abs())
        .fold(0.0, f64::max);
    assert!(gap > 1e-13, "the octree was not used: {gap:e}");
    assert_eq!(auto, direct);
}

#[test]
fn planar_only_flags_are_refused_for_a_scene_in_space_by_name() {
    let dir = scratch("space-refused");
    let ball = ["--scene", "ball-case1", "--n", "50", "--t-end", "1"];
    let mut args = ball.to_vec();
    args.extend(["--ensemble", "4"]);
    refused(&dir, &args, &["--ensemble 4", "has no noise"]);
    let mut args = ball.to_vec();
    args.extend(["--forces", "cells"]);
    refused(
        &dir,
        &args,
        &["--forces", "cell list is planar so far", "octree"],
    );
    let mut args = ball.to_vec();
    args.extend(["--track", "50"]);
    refused(&dir, &args, &["--track 50", "particles 0 to 49"]);
}

/// A scene file in space with `walls` for its `[[surface]]`s.
fn ball_with(walls: &str) -> String {
    format!(
        "description = \"test\"\ndimension = 3\n[run]\nn = 20\ndt = 0.1\nt_end = 1.0\n{walls}\n[initial]\nkind = \"uniform\"\nregion = {{ shape = \"ball\", center = [0.0, 0.0, 0.0], radius = 0.3 }}\nseparation = 0.01\n[colour]\nrule = \"above\"\nheight = 0.0\n"
    )
}

const UNIT_SPHERE: &str = "[[surface]]\nsweep = \"revolution\"\n[[surface.section]]\nshape = \"circle\"\ncenter = [0.0, 0.0]\nradius = 1.0\n";

#[test]
fn scene_files_wrong_in_space_are_one_error_naming_the_surface_and_the_problem() {
    let dir = scratch("space-files");
    let cases: Vec<(String, Vec<&str>)> = vec![
        // A section off the axis that reaches it: no mirror image there.
        (
            ball_with(&UNIT_SPHERE.replace("center = [0.0, 0.0]", "center = [0.0, 0.5]")),
            vec!["surface #1", "not symmetric"],
        ),
        (
            ball_with(&UNIT_SPHERE.replace(
                "sweep = \"revolution\"",
                "sweep = \"revolution\"\naxis = [0.0, 0.0, 0.0]",
            )),
            vec!["surface #1.axis", "non-zero"],
        ),
        (
            ball_with(&UNIT_SPHERE.replace("[[surface]]", "[[surface]]\nrole = \"hole\"")),
            vec!["surface #1.role", "outer"],
        ),
        (
            ball_with(&format!(
                "{UNIT_SPHERE}{}",
                UNIT_SPHERE.replace("radius = 1.0", "radius = 0.2")
            )),
            vec!["surface #2.role", "hole"],
        ),
        (
            ball_with(&format!(
                "{UNIT_SPHERE}{}",
                UNIT_SPHERE
                    .replace("[[surface]]", "[[surface]]\nrole = \"hole\"")
                    .replace("radius = 1.0", "radius = 0.2")
                    .replace("center = [0.0, 0.0]", "center = [0.9, 0.0]")
            )),
            vec!["surface #2 comes within", "of surface #1"],
        ),
        (
            ball_with("[[boundary]]\nshape = \"circle\"\ncenter = [0.0, 0.0]\nradius = 1.0\n"),
            vec!["boundary", "[[surface]]"],
        ),
        (
            ball_with(UNIT_SPHERE).replace("dimension = 3", "dimension = 4"),
            vec!["dimension", "2 (the plane) or 3 (space)"],
        ),
        (
            ball_with(UNIT_SPHERE).replace("center = [0.0, 0.0, 0.0]", "center = [0.0, 0.0]"),
            vec!["invalid length 2", "3 elements"],
        ),
    ];
    for (k, (text, expected)) in cases.iter().enumerate() {
        let path = dir.join(format!("case{k}.toml"));
        std::fs::write(&path, text).unwrap();
        refused(&dir, &["--scene", path.to_str().unwrap()], expected);
    }
}
