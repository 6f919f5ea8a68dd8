//! `--display-points N`: the viewer is shown a fixed subset of the particles, each point the
//! table's particle at that step, with the halos of the shown particles on the wall; the table
//! keeps every particle; a limit at or above n shows them all; impossible limits are refused.

use crate::common::{confine, confine_ok, python, read_recording, refused, scratch, text};
use confine::scene::{catalog, AnySceneFile, Overrides};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::process::Command;

/// A row of the table: (step, particle) → (position, on the wall).
type TableRows = BTreeMap<(u64, usize), (Vec<f64>, bool)>;

/// The table `file` in `dir` as pyarrow reads it, positions with `dimension` coordinates.
fn table(file: &str, dir: &Path, dimension: usize) -> TableRows {
    let script = format!(
        r#"
import pyarrow.feather as feather
for r in feather.read_table("{file}").to_pylist():
    print(r["step"], r["particle"], r["on_wall"], *[repr(r[k]) for k in "xyz"[:{dimension}]])
"#
    );
    let output = Command::new(python())
        .arg("-c")
        .arg(&script)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", text(&output));
    String::from_utf8(output.stdout)
        .unwrap()
        .lines()
        .map(|line| {
            let v: Vec<&str> = line.split(' ').collect();
            let position = v[3..].iter().map(|c| c.parse().unwrap()).collect();
            (
                (v[0].parse().unwrap(), v[1].parse().unwrap()),
                (position, v[2] == "True"),
            )
        })
        .collect()
}

/// The ids logged beside the points of `entity`, if any.
fn shown_ids(recording: &serde_json::Value, entity: &str) -> Option<Vec<usize>> {
    let column = recording["static"][entity]
        .as_object()
        .unwrap()
        .iter()
        .find(|(name, _)| name.ends_with("particle"))?
        .1;
    Some(
        column
            .as_array()
            .unwrap()
            .iter()
            .map(|id| id.as_u64().unwrap() as usize)
            .collect(),
    )
}

/// The radius the scene `name` of `n` particles draws them with.
fn point_radius(name: &str, n: usize) -> f64 {
    let overrides = Overrides {
        n: Some(n),
        ..Overrides::default()
    };
    match catalog::load_any(name).unwrap() {
        AnySceneFile::Plane(file) => file.into_scene(&overrides).unwrap().view.point_radius,
        AnySceneFile::Space(file) => file.into_space_scene(&overrides).unwrap().view.point_radius,
    }
}

/// Checks a thinned recording of `scene` against its table: the ids are `most` distinct
/// particles of `n`, drawn as large as `most` particles would be; every frame shows exactly them,
/// each point the table's position of its particle rounded to f32; the halos are exactly the
/// shown particles the table has on the wall.
fn check_thinned(dir: &Path, scene: &str, dimension: usize, n: usize, most: usize) {
    let (frames, particles, contacts) = if dimension == 2 {
        (
            "frames",
            "/world/domain/particles",
            "/world/domain/contacts",
        )
    } else {
        ("frames3d", "/space/particles", "/space/contacts")
    };
    let recording = read_recording(&dir.join("run.rrd"));
    let rows = table("run.arrow", dir, dimension);
    let ids = shown_ids(&recording, particles).expect("a thinned recording names its particles");
    assert_eq!(ids.len(), most);
    assert!(
        ids.windows(2).all(|w| w[0] < w[1]) && ids[most - 1] < n,
        "{ids:?}"
    );
    let classes = recording["static"][particles]
        .as_object()
        .unwrap()
        .iter()
        .find(|(name, _)| name.ends_with("class_ids"))
        .expect("class ids")
        .1;
    assert_eq!(classes.as_array().unwrap().len(), most);
    let radius = recording["static"][particles]["Points2D:radii"]
        .as_array()
        .or(recording["static"][particles]["Points3D:radii"].as_array())
        .expect("a radius")[0]
        .as_f64()
        .unwrap();
    let expected = point_radius(scene, n) * (n as f64 / most as f64).powf(1.0 / dimension as f64);
    assert!(
        (radius / expected - 1.0).abs() < 1e-6,
        "drawn at {radius}, not {expected}"
    );
    let logged = crate::common::logged_points(&recording, frames, dimension);
    assert!(logged.len() >= 3, "{} frames", logged.len());
    let table_steps: BTreeSet<u64> = rows.keys().map(|&(step, _)| step).collect();
    let logged_steps: BTreeSet<u64> = logged.iter().map(|(step, _)| *step).collect();
    assert_eq!(logged_steps, table_steps);
    // The table keeps every particle of every logged step.
    assert_eq!(rows.len(), n * table_steps.len());
    for (step, points) in &logged {
        assert_eq!(points.len(), most, "step {step}");
        for (point, &id) in points.iter().zip(&ids) {
            // The reader's JSON carries the f32 points as decimals that read back to within
            // an f64 ulp of them, so both sides are compared as f32.
            let (position, _) = &rows[&(*step, id)];
            let drawn: Vec<f32> = point.iter().map(|&c| c as f32).collect();
            let rounded: Vec<f32> = position.iter().map(|&c| c as f32).collect();
            assert_eq!(drawn, rounded, "step {step}, particle {id}");
        }
    }
    let mut halos_seen = 0;
    for halo in recording["halos"].as_array().unwrap() {
        if halo["entity"] != contacts {
            continue;
        }
        let step = halo["step"].as_u64().unwrap();
        let labelled: Vec<String> = halo["labels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l.as_str().unwrap().to_string())
            .collect();
        let expected: Vec<String> = ids
            .iter()
            .filter(|&&id| rows[&(step, id)].1)
            .map(|id| format!("particle {id}"))
            .collect();
        assert_eq!(labelled, expected, "halos at step {step}");
        halos_seen += labelled.len();
    }
    assert!(halos_seen > 0, "no shown particle ever reached the wall");
}

/// Runs `scene` with `n` particles to `t_end`, positions every `log_every` steps, showing
/// `most`, into a recording and a table, and checks the one against the other.
fn run_thinned(scene: &str, dimension: usize, n: usize, t_end: f64, log_every: u64, most: usize) {
    let dir = scratch(&format!("display-{scene}"));
    let dir: &Path = dir.as_ref();
    let (n_text, t_text) = (n.to_string(), t_end.to_string());
    let (every_text, most_text) = (log_every.to_string(), most.to_string());
    confine_ok(
        &[
            "--scene",
            scene,
            "--n",
            &n_text,
            "--t-end",
            &t_text,
            "--log-every",
            &every_text,
            "--display-points",
            &most_text,
            "--quiet",
            "--save",
            "run.rrd",
            "--table",
            "run.arrow",
        ],
        dir,
    );
    check_thinned(dir, scene, dimension, n, most);
}

#[test]
fn a_thinned_recording_shows_a_fixed_subset_each_point_the_tables_particle() {
    run_thinned("circle-case1", 2, 1500, 20.0, 10, 400);
}

#[test]
fn a_thinned_recording_in_space_shows_a_fixed_subset_each_point_the_tables_particle() {
    run_thinned("ball-case1", 3, 900, 40.0, 20, 250);
}

#[test]
fn a_limit_at_or_above_n_shows_every_particle_and_impossible_limits_are_refused() {
    let dir = scratch("display-all");
    let dir: &Path = dir.as_ref();
    let args = [
        "--scene",
        "circle-case1",
        "--n",
        "300",
        "--t-end",
        "2",
        "--quiet",
        "--save",
        "run.rrd",
    ];
    for most in ["300", "5000"] {
        let mut with = args.to_vec();
        with.extend(["--display-points", most, "--force"]);
        confine_ok(&with, dir);
        let recording = read_recording(&dir.join("run.rrd"));
        assert_eq!(shown_ids(&recording, "/world/domain/particles"), None);
        for (step, points) in crate::common::frames(&recording) {
            assert_eq!(points.len(), 300, "--display-points {most}, step {step}");
        }
    }
    // A recording too large for --max-recording with every particle fits with a tenth shown.
    let large = [
        "--scene",
        "circle-case1",
        "--n",
        "3000",
        "--t-end",
        "50",
        "--log-every",
        "1",
        "--max-recording",
        "1MB",
    ];
    refused(dir, &large, &["more than --max-recording 1MB"]);
    let mut thinned = large.to_vec();
    thinned.extend(["--display-points", "300", "--quiet", "--save", "thin.rrd"]);
    confine_ok(&thinned, dir);
    let size = std::fs::metadata(dir.join("thin.rrd")).unwrap().len();
    assert!(size < 1_000_000, "{size} bytes");
    refused(
        dir,
        &["--scene", "circle-case1", "--display-points", "0"],
        &["--display-points 0", "no particle"],
    );
    refused(
        dir,
        &[
            "--scene",
            "circle-case1",
            "--compare",
            "dt=0.5,1",
            "--display-points",
            "10",
        ],
        &["--compare", "--display-points"],
    );
}

#[test]
fn a_run_too_large_for_the_viewer_is_told_the_subset_that_would_fit() {
    let dir = scratch("display-note");
    let dir: &Path = dir.as_ref();
    // 10001 frames of 2 × 10⁵ particles: about 36 GB in a viewer. The tiny --max-recording
    // then refuses the run before anything is simulated or written.
    let args = [
        "--scene",
        "disk-large",
        "--n",
        "200000",
        "--t-end",
        "50000",
        "--log-every",
        "1",
        "--max-recording",
        "1MB",
        "--save",
        "run.rrd",
    ];
    let told = |extra: &[&str]| {
        let mut all = args.to_vec();
        all.extend(extra);
        let output = confine(&all, dir);
        assert_eq!(output.status.code(), Some(1));
        assert!(!dir.join("run.rrd").exists());
        text(&output)
    };
    let said = told(&[]);
    assert!(
        said.starts_with("note: 10001 logged frames of 200000 particles would take about 36 GB"),
        "{said}"
    );
    // 4 GB / (10001 frames × 18 B) = 22 219 particles, rounded down to one digit.
    assert!(
        said.contains("--display-points 20000 would fit it"),
        "{said}"
    );
    assert!(said.contains("more than --max-recording 1MB"), "{said}");
    let thinned = told(&["--display-points", "20000"]);
    assert!(!thinned.contains("note:"), "{thinned}");
    let still_large = told(&["--display-points", "100000"]);
    assert!(
        still_large.contains("of 100000 particles would take about 18 GB"),
        "{still_large}"
    );
}
