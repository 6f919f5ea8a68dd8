use crate::common::*;
use confine::output::{palette, paths};
use confine::physics::geometry::BoundaryQuery;
use confine::scene::catalog;
use confine::scene::{Colouring, Overrides, Scene};

/// Short versions of the scenes: few particles, a few steps of each scene's Δt (the longest is
/// 20), positions every 4 steps.
const SHORT: [&str; 8] = [
    "--n",
    "120",
    "--t-end",
    "40",
    "--log-every",
    "4",
    "--quiet",
    "--seed",
];

fn short_scene(name: &str, seed: u64) -> Scene {
    catalog::load(name)
        .unwrap()
        .into_scene(&Overrides {
            n: Some(120),
            t_end: Some(40.0),
            log_every: Some(4),
            seed: Some(seed),
            ..Default::default()
        })
        .unwrap()
}

fn entity<'a>(recording: &'a serde_json::Value, path: &str) -> &'a serde_json::Value {
    &recording["entities"][format!("/{path}")]
}

/// Checks one short recording against the scene it was made from.
fn check_recording(recording: &serde_json::Value, scene: &Scene) {
    let steps = scene.setup.run.steps();
    let n = scene.setup.run.n;
    // Energy and contacts: one value per step, steps 0..=steps.
    for path in [paths::ENERGY, paths::ON_BOUNDARY] {
        let values = series(recording, &format!("/{path}"));
        let logged: Vec<u64> = values.iter().map(|(s, _)| *s).collect();
        assert_eq!(
            logged,
            (0..=steps).collect::<Vec<_>>(),
            "{}: {path}",
            scene.name
        );
    }
    // The energy at step 0 is E(X°) of the scene's own initial data.
    let initial = confine::physics::Positions::new(&scene.setup.initial_positions().unwrap());
    let e0 = scene.setup.energy.energy(0.0, &initial);
    let logged_e0 = series(recording, &format!("/{}", paths::ENERGY))[0].1;
    assert!(
        (logged_e0 - e0).abs() <= 1e-12 * e0.abs(),
        "{logged_e0} vs {e0}"
    );

    // Particles: every K steps and at the end, all n, every one in Ω (to f32 precision).
    let frames = frames(recording);
    let expected: Vec<u64> = (0..=steps)
        .filter(|s| s % scene.setup.run.log_every == 0 || *s == steps)
        .collect();
    assert_eq!(frames.iter().map(|f| f.0).collect::<Vec<_>>(), expected);
    for (step, points) in &frames {
        assert_eq!(points.len(), n, "{}: step {step}", scene.name);
        for p in points {
            let sd = scene
                .setup
                .domain
                .signed_distance(confine::physics::Vec2::new(p[0], p[1]));
            assert!(
                sd <= 1e-6,
                "{}: step {step}: {p:?} is {sd} outside Ω",
                scene.name
            );
        }
    }
    // Static: class ids for all n (red or blue, or one per species), one radius, the y-up
    // transform, the walls.
    let particles = &recording["static"][format!("/{}", paths::PARTICLES)];
    let classes = particles["Points2D:class_ids"].as_array().unwrap();
    assert_eq!(classes.len(), n);
    let legend =
        recording["static"][format!("/{}", paths::WORLD)]["AnnotationContext:context"].to_string();
    match &scene.colours {
        Colouring::Rule(_) => {
            assert!(classes.iter().all(|c| c == 1 || c == 2));
            assert!(classes.iter().any(|c| c == 1) && classes.iter().any(|c| c == 2));
            assert!(
                legend.contains("red") && legend.contains("blue"),
                "{legend}"
            );
        }
        Colouring::Species(looks) => {
            for (k, look) in looks.iter().enumerate() {
                let class = u64::from(palette::species_class(k));
                assert!(
                    classes[look.particles.clone()]
                        .iter()
                        .all(|c| c.as_u64() == Some(class)),
                    "{}: species {}",
                    scene.name,
                    look.name
                );
                assert!(legend.contains(&look.name), "{legend}");
            }
        }
    }
    assert_eq!(entity(recording, paths::BOUNDARY)["temporal_rows"], 0);
    let strips = recording["static"][format!("/{}", paths::BOUNDARY)]["LineStrips2D:strips"]
        .as_array()
        .unwrap();
    assert_eq!(
        strips.len(),
        scene.setup.domain.contours().len(),
        "{}",
        scene.name
    );
    for strip in strips {
        for p in strip.as_array().unwrap() {
            let q = confine::physics::Vec2::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap());
            assert!(
                scene.setup.domain.signed_distance(q).abs() < 1e-6,
                "wall point {q} is off ∂Ω"
            );
        }
    }
    let scale = &recording["static"][format!("/{}", paths::DOMAIN)]["Transform3D:scale"];
    assert_eq!(scale[0], serde_json::json!([1.0, -1.0, 1.0]));
}

#[test]
fn every_scene_runs_by_name_and_its_recording_verifies_and_reads_back() {
    let dir = scratch("scenes-by-name");
    for (name, _) in catalog::BUILTIN {
        let file = dir.join(format!("{name}.rrd"));
        let mut args = SHORT.to_vec();
        args.extend(["7", "--scene", name, "--save", file.to_str().unwrap()]);
        let out = confine_ok(&args, &dir);
        assert!(
            out.contains("steps") && out.contains(file.to_str().unwrap()),
            "{out}"
        );
        assert_verifies(&file);
        check_recording(&read_recording(&file), &short_scene(name, 7));
    }
}

#[test]
fn every_scene_runs_by_path_with_the_same_data_as_by_name() {
    let dir = scratch("scenes-by-path");
    for (name, _) in catalog::BUILTIN {
        let by_path = dir.join(format!("{name}-path.rrd"));
        let by_name = dir.join(format!("{name}-name.rrd"));
        let scene_file = repo().join(format!("scenes/{name}.toml"));
        let mut args = SHORT.to_vec();
        args.extend([
            "3",
            "--scene",
            scene_file.to_str().unwrap(),
            "--save",
            by_path.to_str().unwrap(),
        ]);
        confine_ok(&args, &dir);
        let mut args = SHORT.to_vec();
        args.extend(["3", "--scene", name, "--save", by_name.to_str().unwrap()]);
        confine_ok(&args, &dir);
        assert_verifies(&by_path);
        let (a, b) = (read_recording(&by_path), read_recording(&by_name));
        check_recording(&a, &short_scene(name, 3));
        // Deterministic: same scene and seed, identical data, and no wall-clock timeline.
        assert_eq!(a["frames"], b["frames"], "{name}");
        assert_eq!(a["series"], b["series"], "{name}");
        assert_eq!(a["timelines"], serde_json::json!(["sim_time", "step"]));
    }
}

#[test]
fn different_seeds_give_different_initial_data() {
    let dir = scratch("seeds");
    let mut recordings = Vec::new();
    for seed in ["1", "2"] {
        let file = dir.join(format!("{seed}.rrd"));
        confine_ok(
            &[
                "--scene",
                "circle-case2",
                "--n",
                "50",
                "--t-end",
                "1",
                "--seed",
                seed,
                "--quiet",
                "--save",
                file.to_str().unwrap(),
            ],
            &dir,
        );
        recordings.push(read_recording(&file));
    }
    assert_ne!(recordings[0]["frames"][0], recordings[1]["frames"][0]);
}

#[test]
fn without_a_sink_the_recording_goes_to_the_scene_name() {
    let dir = scratch("default-sink");
    let out = confine_ok(
        &["--scene", "channel", "--n", "60", "--t-end", "2", "--quiet"],
        &dir,
    );
    let file = dir.join("channel.rrd");
    assert!(file.is_file(), "{out}");
    assert!(out.contains("rerun channel.rrd"), "{out}");
    assert_verifies(&file);
}

#[test]
fn list_scenes_names_every_scene_with_its_description() {
    let dir = scratch("list");
    for args in [&["--list-scenes"][..], &["scenes"][..]] {
        let out = confine_ok(args, &dir);
        for (name, text) in catalog::BUILTIN {
            let file = confine::scene::SceneFile::parse(text, name).unwrap();
            assert!(
                out.contains(name) && out.contains(&file.description),
                "{out}"
            );
        }
        assert!(out.contains("horseshoe = channel-horseshoe"), "{out}");
    }
}

#[test]
fn bad_input_fails_with_one_clear_message() {
    let dir = scratch("bad-input");
    let broken = dir.join("broken.toml");
    std::fs::write(&broken, "description = \"x\"\n[run]\nn = \"many\"\n").unwrap();
    // A square without fillets, and a region too small for its particles.
    let square = |fillet: &str, n: u32| {
        format!(
            "description = \"x\"\n[run]\nn = {n}\ndt = 0.5\nt_end = 1.0\n[[boundary]]\nshape = \"path\"\nstart = [0.0, 0.0]\n{fillet}edges = [{{ line_to = [1.0, 0.0] }}, {{ line_to = [1.0, 1.0] }}, {{ line_to = [0.0, 1.0] }}]\n[initial]\nkind = \"uniform\"\nregion = {{ shape = \"disk\", center = [0.5, 0.5], radius = 0.1 }}\nseparation = 0.05\n[colour]\nrule = \"above\"\nheight = 0.5\n"
        )
    };
    let sharp = dir.join("sharp.toml");
    std::fs::write(&sharp, square("", 10)).unwrap();
    let crowded = dir.join("crowded.toml");
    std::fs::write(&crowded, square("fillet = 0.1\n", 100)).unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--scene".into(), "horsehoe".into()],
            "available: circle-case1",
        ),
        (
            vec![
                "--scene".into(),
                "circle-case1".into(),
                "--n".into(),
                "1".into(),
            ],
            "at least 2 particles",
        ),
        (
            vec!["--scene".into(), "circle-case1".into(), "--dt=0".into()],
            "dt",
        ),
        (
            vec!["--scene".into(), broken.display().to_string()],
            "line 3",
        ),
        (
            vec![
                "--scene".into(),
                "circle-case1".into(),
                "--save".into(),
                "/nonexistent/dir/x.rrd".into(),
            ],
            "does not exist",
        ),
    ];
    for (args, expected) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let output = confine(&args, &dir);
        let message = text(&output);
        assert!(!output.status.success(), "{args:?} succeeded");
        assert!(
            message.contains("error:") && message.contains(expected),
            "{args:?}: {message}"
        );
        assert!(!message.contains("panicked"), "{message}");
    }
}

#[test]
fn a_blow_up_stops_with_the_step_the_particles_and_a_smaller_dt_and_keeps_the_recording() {
    let dir = scratch("blow-up");
    let file = dir.join("blow-up.rrd");
    // Two particles on the x₁ axis driven towards (1, 0): one step of Δt = 1 throws both
    // outside (no farther than the disk is wide, which the start check would refuse), and both
    // are projected onto the same wall point.
    let scene = dir.join("collide.toml");
    std::fs::write(
        &scene,
        r#"description = "two particles thrown onto one wall point"
[run]
n = 2
dt = 1.0
t_end = 5.0
log_every = 1
[[boundary]]
shape = "circle"
center = [0.0, 0.0]
radius = 1.0
[drive]
force = [2.2, 0.0]
[initial]
kind = "points"
positions = [[-0.5, 0.0], [0.5, 0.0]]
[colour]
rule = "above"
height = 0.0
"#,
    )
    .unwrap();
    let output = confine(
        &[
            "--scene",
            scene.to_str().unwrap(),
            "--quiet",
            "--save",
            file.to_str().unwrap(),
        ],
        &dir,
    );
    let message = text(&output);
    assert!(!output.status.success(), "{message}");
    assert!(message.contains("step 1 (t = 1)"), "{message}");
    assert!(
        message.contains("same point") && message.contains("particles 0 and 1"),
        "{message}"
    );
    let suggested: f64 = message
        .split("try --dt ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no suggested dt in: {message}"));
    assert!(suggested > 0.0 && suggested < 1.0, "{suggested}");
    assert!(!message.contains("panicked"), "{message}");
    // What was recorded up to the failure is a complete, readable file.
    assert_verifies(&file);
    let recording = read_recording(&file);
    assert_eq!(frames(&recording)[0].0, 0);
}

#[test]
fn compare_records_every_run_side_by_side_with_its_energy_warnings() {
    let dir = scratch("compare");
    let file = dir.join("compare.rrd");
    let out = confine_ok(
        &[
            "--scene",
            "circle-case2",
            "--compare",
            "dt=0.5,3",
            "--t-end",
            "30",
            "--quiet",
            "--save",
            file.to_str().unwrap(),
        ],
        &dir,
    );
    assert!(
        out.contains("dt=0.5: 60 steps") && out.contains("dt=3: 10 steps"),
        "{out}"
    );
    assert_verifies(&file);
    let recording = read_recording(&file);
    let fine = timed_series(&recording, "/compare/dt_0.5");
    let coarse = timed_series(&recording, "/compare/dt_3");
    assert_eq!((fine.len(), coarse.len()), (61, 11));
    // Both start from the same X° and are logged on the same time axis.
    assert_eq!(fine[0], coarse[0]);
    assert_eq!(coarse[10].0, 30.0);
    let runs = recording["texts"]["/compare_runs"].to_string();
    assert!(
        runs.contains("dt=0.5: 60 steps") && runs.contains("E rose in no step"),
        "{runs}"
    );
    // The terminal counts the steps that raised E for each run.
    let coarse_line = out.lines().find(|l| l.contains("dt=3:")).unwrap();
    assert!(
        coarse_line.contains("E rose in ") && !coarse_line.contains("E rose in no step"),
        "{out}"
    );
    // The paper's observation: Δt = 3 raises the energy (here first at step 6), Δt = 0.5 not.
    let coarse_rises = coarse
        .windows(2)
        .filter(|w| w[1].1 > w[0].1 * (1.0 + 1e-12))
        .count();
    assert!(coarse_rises > 0, "{coarse:?}");
}

#[test]
fn track_and_arrows_log_the_followed_particles_and_the_wall_forces() {
    let dir = scratch("track");
    let file = dir.join("track.rrd");
    confine_ok(
        &[
            "--scene",
            "circle-case2",
            "--n",
            "200",
            "--t-end",
            "20",
            "--log-every",
            "5",
            "--track",
            "3,150",
            "--arrows",
            "--quiet",
            "--save",
            file.to_str().unwrap(),
        ],
        &dir,
    );
    assert_verifies(&file);
    let recording = read_recording(&file);
    for id in [3, 150] {
        // Own scalars every step (41 steps), the labelled trajectory with the positions.
        for scalar in ["distance_to_wall", "f_dot_nu"] {
            let values = series(&recording, &format!("/tracks/{id}/{scalar}"));
            assert_eq!(values.len(), 41, "{id} {scalar}");
        }
        let distances = series(&recording, &format!("/tracks/{id}/distance_to_wall"));
        assert!(distances.iter().all(|v| v.1 >= -1e-12), "{id}: outside Ω");
        let track = &recording["entities"][format!("/world/domain/tracks/{id}")];
        assert_eq!(track["temporal_rows"], 9, "{id}");
        let label = recording["entities"][format!("/world/domain/tracks/{id}/now")]
            ["temporal_rows"]
            .clone();
        assert_eq!(label, 9, "{id}");
    }
    for arrows in [
        "/world/domain/arrows/force",
        "/world/domain/arrows/velocity",
    ] {
        assert_eq!(
            recording["entities"][arrows]["temporal_rows"], 9,
            "{arrows}"
        );
    }
    let output = confine(
        &["--scene", "circle-case2", "--n", "200", "--track", "200"],
        &dir,
    );
    assert!(!output.status.success());
    assert!(
        text(&output).contains("particles 0 to 199"),
        "{}",
        text(&output)
    );
}

#[test]
fn ctrl_c_and_sigterm_stop_after_the_current_step_with_a_complete_recording() {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let dir = scratch("interrupt");
    for signal in ["INT", "TERM"] {
        let file = dir.join(format!("{signal}.rrd"));
        // The full circle case 1 takes a minute: it is certainly still running when signalled.
        let child = Running::new(
            Command::new(env!("CARGO_BIN_EXE_confine"))
                .args([
                    "--scene",
                    "circle-case1",
                    "--log-every",
                    "5",
                    "--quiet",
                    "--save",
                ])
                .arg(&file)
                .current_dir(&dir)
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap(),
        );
        // Wait for the condition "the run is under way": its recording, written under its
        // partial name until it is complete, has grown past the static data and first frames.
        let partial = dir.join(format!("{signal}.rrd.partial"));
        let deadline = Instant::now() + Duration::from_secs(60);
        while std::fs::metadata(&partial).map_or(0, |m| m.len()) < 200_000 {
            assert!(Instant::now() < deadline, "the run never started writing");
            std::thread::sleep(Duration::from_millis(20));
        }
        let status = Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success());
        let output = child.wait_with_output().unwrap();
        let message = text(&output);
        assert_eq!(output.status.code(), Some(130), "{signal}: {message}");
        assert!(
            message.contains("interrupted at step"),
            "{signal}: {message}"
        );
        assert_verifies(&file);
        // The last frame recorded is the step the summary names.
        let stopped: u64 = message
            .split("interrupted at step ")
            .nth(1)
            .and_then(|rest| rest.split_whitespace().next())
            .and_then(|v| v.parse().ok())
            .unwrap();
        let recording = read_recording(&file);
        assert_eq!(frames(&recording).last().unwrap().0, stopped, "{signal}");
        assert!(stopped < 6000, "{signal}: the run was not interrupted");
    }
}

const THREE_POINTS: &str =
    "[initial]\nkind = \"points\"\npositions = [[0.1, 0.2], [0.3, 0.0], [0.0, -0.3]]";

#[test]
fn every_kind_of_bad_input_fails_before_the_run_with_one_clear_message() {
    let dir = scratch("bad-input-table");
    let circle = "[[boundary]]\nshape = \"circle\"\ncenter = [0.0, 0.0]\nradius = 1.0";
    let files: Vec<(&str, String)> = vec![
        ("syntax", DISK.replace("dt = 0.5", "dt = = 0.5")),
        ("type", DISK.replace("n = 20", "n = \"many\"")),
        ("unknown", DISK.replace("dt = 0.5", "dt = 0.5\nseperation = 3")),
        ("missing", DISK.replace("t_end = 2.0\n", "")),
        ("inf", DISK.replace("radius = 1.0\n[initial]", "radius = inf\n[initial]")),
        ("nan", DISK.replace("separation = 0.05", "separation = nan")),
        ("crowded", DISK.replace("separation = 0.05", "separation = 0.9")),
        (
            "outside",
            disk_with(circle, &THREE_POINTS.replace("[0.3, 0.0]", "[2.0, 0.0]"), 3),
        ),
        (
            "coinciding",
            disk_with(circle, &THREE_POINTS.replace("[0.0, -0.3]", "[0.1, 0.2]"), 3),
        ),
        (
            "open",
            disk_with(
                "[[boundary]]\nshape = \"path\"\nstart = [0.0, 0.0]\nedges = [{ line_to = [1.0, 0.0] }]",
                THREE_POINTS,
                3,
            ),
        ),
        (
            "two-vertices",
            disk_with(
                "[[boundary]]\nshape = \"polygon\"\nvertices = [[0.0, 0.0], [1.0, 0.0]]\nfillet = 0.1",
                THREE_POINTS,
                3,
            ),
        ),
        (
            "bow-tie",
            disk_with(
                "[[boundary]]\nshape = \"polygon\"\nvertices = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]\nfillet = 0.05",
                THREE_POINTS,
                3,
            ),
        ),
        (
            "sharp",
            disk_with(
                "[[boundary]]\nshape = \"path\"\nstart = [-1.0, -1.0]\nedges = [{ line_to = [1.0, -1.0] }, { line_to = [1.0, 1.0] }, { line_to = [-1.0, 1.0] }]",
                THREE_POINTS,
                3,
            ),
        ),
        (
            "hole-outside",
            disk_with(
                &format!("{circle}\n[[boundary]]\nshape = \"circle\"\ncenter = [3.0, 0.0]\nradius = 0.5\nrole = \"hole\""),
                THREE_POINTS,
                3,
            ),
        ),
    ];
    for (name, text) in &files {
        std::fs::write(dir.join(format!("{name}.toml")), text).unwrap();
    }
    std::fs::write(dir.join("existing.rrd"), b"an earlier run").unwrap();
    std::fs::create_dir_all(dir.join("folder.rrd")).unwrap();
    let scene = |name: &str| vec!["--scene".to_string(), format!("{name}.toml")];
    let with = |mut args: Vec<String>, more: &[&str]| {
        args.extend(more.iter().map(|s| s.to_string()));
        args
    };
    let disk = || with(vec![], &["--scene", "circle-case1", "--n", "20"]);
    let cases: Vec<(Vec<String>, Vec<&str>)> = vec![
        (
            scene("syntax"),
            vec!["syntax.toml", "line 4, column 6", "extra `=`"],
        ),
        (
            scene("type"),
            vec![
                "type.toml",
                "line 3, column 5",
                "invalid type: string \"many\"",
            ],
        ),
        (
            scene("unknown"),
            vec!["line 5", "unknown field `seperation`", "expected one of"],
        ),
        (
            scene("missing"),
            vec!["missing.toml", "missing field `t_end`"],
        ),
        (
            with(vec![], &["--scene", "horsehoe"]),
            vec![
                "no scene named \"horsehoe\"",
                "available: circle-case1",
                "dumbbell",
            ],
        ),
        (
            with(vec![], &["--scene", "nowhere/x.toml"]),
            vec!["no scene file at nowhere/x.toml"],
        ),
        (
            with(vec![], &["--scene", "circle-case1", "--n", "0"]),
            vec!["n:", "need at least 2 particles", "got 0"],
        ),
        (
            with(vec![], &["--scene", "circle-case1", "--n", "1"]),
            vec!["n:", "need at least 2 particles", "got 1"],
        ),
        (
            with(disk(), &["--dt=-1"]),
            vec!["dt:", "must be positive, got -1"],
        ),
        (
            with(disk(), &["--dt", "0"]),
            vec!["dt:", "must be positive, got 0"],
        ),
        (
            with(disk(), &["--t-end", "0"]),
            vec!["t_end:", "must be positive, got 0"],
        ),
        (
            with(disk(), &["--t-end=-5"]),
            vec!["t_end:", "must be positive, got -5"],
        ),
        (
            with(disk(), &["--dt", "5", "--t-end", "2"]),
            vec!["time step 5 is longer than the whole run t_end = 2"],
        ),
        (
            with(disk(), &["--log-every", "0"]),
            vec!["log_every:", "at least 1"],
        ),
        (
            with(disk(), &["--dt", "NaN"]),
            vec!["dt:", "NaN is not a finite number"],
        ),
        (
            with(disk(), &["--t-end", "inf"]),
            vec!["t_end:", "inf is not a finite number"],
        ),
        (
            scene("inf"),
            vec!["boundary #1.radius", "inf is not a finite number"],
        ),
        (
            scene("nan"),
            vec!["initial.separation", "NaN is not a finite number"],
        ),
        (
            scene("crowded"),
            vec!["could place only", "of 20 particles with separation 0.9"],
        ),
        (
            scene("outside"),
            vec!["initial particle 1 at (2.000000, 0.000000) lies outside the domain"],
        ),
        (
            scene("coinciding"),
            vec![
                "initial particles 0 and 2 are both at (0.1, 0.2)",
                "infinite",
            ],
        ),
        (scene("open"), vec!["boundary #1", "not a closed curve"]),
        (
            scene("two-vertices"),
            vec!["boundary #1.vertices", "at least 3 vertices"],
        ),
        (
            scene("bow-tie"),
            vec!["boundary #1 crosses itself at (0.500000, 0.500000)"],
        ),
        (scene("sharp"), vec!["boundary #1: sharp corner", "fillet"]),
        (
            scene("hole-outside"),
            vec!["boundary #2 is a hole but lies outside"],
        ),
        (
            with(disk(), &["--save", "/nonexistent/dir/x.rrd"]),
            vec![
                "/nonexistent/dir/x.rrd",
                "the folder /nonexistent/dir does not exist",
            ],
        ),
        (
            with(disk(), &["--save", "folder.rrd"]),
            vec!["cannot write folder.rrd", "is a folder"],
        ),
        // Not even root may create files in /proc.
        (
            with(disk(), &["--save", "/proc/confine-test.rrd"]),
            vec!["cannot write /proc/confine-test.rrd"],
        ),
        (
            with(disk(), &["--save", "existing.rrd"]),
            vec!["existing.rrd already exists", "--force"],
        ),
        (
            with(disk(), &["--save", "x.txt"]),
            vec!["recordings are .rrd files"],
        ),
    ];
    // Every case is checked before failing, so that one run lists every wrong message.
    let mut wrong = Vec::new();
    for (args, expected) in cases {
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let output = confine(&argv, &dir);
        let message = text(&output);
        let missing: Vec<&str> = expected
            .into_iter()
            .filter(|words| !message.contains(words))
            .collect();
        if output.status.code() != Some(1)
            || !message.starts_with("error: ")
            || message.matches("error:").count() != 1
            || message.contains("panicked")
            || !missing.is_empty()
        {
            wrong.push(format!("{args:?} (missing {missing:?}): {message}"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    // Nothing ran: no recording appeared, and the existing file is untouched.
    let mut recordings: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".rrd"))
        .collect();
    recordings.sort();
    assert_eq!(recordings, ["existing.rrd", "folder.rrd"]);
    assert_eq!(
        std::fs::read(dir.join("existing.rrd")).unwrap(),
        b"an earlier run"
    );
}

#[test]
fn force_replaces_an_existing_file_and_the_default_file_is_replaced_on_a_rerun() {
    let dir = scratch("force");
    let file = dir.join("run.rrd");
    std::fs::write(&file, b"an earlier run").unwrap();
    let args = ["--scene", "channel", "--n", "20", "--t-end", "1", "--quiet"];
    let mut forced = args.to_vec();
    forced.extend(["--save", "run.rrd", "--force"]);
    confine_ok(&forced, &dir);
    assert_verifies(&file);
    // Without a sink the scene's own file is written, and a second run replaces it.
    confine_ok(&args, &dir);
    let first = std::fs::read(dir.join("channel.rrd")).unwrap();
    let mut longer = args.to_vec();
    longer[5] = "3";
    confine_ok(&longer, &dir);
    let second = std::fs::read(dir.join("channel.rrd")).unwrap();
    assert_ne!(first, second);
    assert_verifies(&dir.join("channel.rrd"));
}
