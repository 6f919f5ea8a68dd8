//! `--table FILE.arrow`: every logged step of a run in full precision, read by pyarrow, pandas and
//! polars without the simulator, equal to what the library computes; the README's snippet; a
//! killed run's table recovered; bad tables refused before anything is touched.

use crate::common::{
    confine, confine_ok, long_run, python, repo, scratch, spawn_confine, text, wait_for_exit,
    wait_for_growth,
};
use confine::physics::contact::ContactState;
use confine::physics::geometry::{BoundaryQuery, ON_WALL_TOLERANCE};
use confine::physics::observer::{Frame, Observer, ObserverError};
use confine::physics::simulation;
use confine::scene::{catalog, Overrides, Scene};
use std::path::Path;
use std::process::Command;
use std::time::Duration;

/// One row of the table, as the library computes it.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    step: u64,
    time: f64,
    particle: usize,
    x: f64,
    y: f64,
    state: &'static str,
    on_wall: bool,
    wall_distance: f64,
    f_dot_nu: f64,
    fx: f64,
    fy: f64,
    energy: f64,
}

/// The rows of every logged step of a library run of `scene`.
struct Rows<'a> {
    scene: &'a Scene,
    rows: Vec<Row>,
}

impl Observer for Rows<'_> {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        let Some(pos) = frame.positions else {
            return Ok(());
        };
        for i in 0..pos.len() {
            let p = pos.get(i);
            let nearest = self.scene.setup.domain.nearest(p);
            let f = frame.forces.get(i);
            let state = frame.contacts.states()[i];
            self.rows.push(Row {
                step: frame.step,
                time: frame.time,
                particle: i,
                x: p.x,
                y: p.y,
                state: match state {
                    ContactState::Interior => "interior",
                    ContactState::Sliding => "sliding",
                    ContactState::Detaching => "free to leave",
                },
                on_wall: state.on_wall(),
                wall_distance: -nearest.signed_distance,
                f_dot_nu: f.dot(&nearest.normal),
                fx: f.x,
                fy: f.y,
                energy: frame.energy,
            });
        }
        Ok(())
    }
}

fn library_rows(name: &str, n: usize, t_end: f64, log_every: u64) -> Vec<Row> {
    let scene = catalog::load(name)
        .unwrap()
        .into_scene(&Overrides {
            n: Some(n),
            t_end: Some(t_end),
            log_every: Some(log_every),
            ..Overrides::default()
        })
        .unwrap();
    let mut rows = Rows {
        scene: &scene,
        rows: Vec::new(),
    };
    simulation::run(&scene.setup, &mut rows).unwrap();
    rows.rows
}

/// Runs `script` with the test Python in `dir`, insisting that it succeeds.
fn run_python(script: &str, dir: &Path) -> String {
    let output = Command::new(python())
        .arg("-c")
        .arg(script)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(output.status.success(), "{script}\n{}", text(&output));
    String::from_utf8(output.stdout).unwrap()
}

/// The table's rows as Python's pyarrow reads them, every float exactly (repr round-trips).
fn table_rows(file: &str, dir: &Path) -> Vec<Row> {
    let dumped = run_python(
        &format!(
            r#"
import pyarrow.feather as feather
t = feather.read_table("{file}").to_pylist()
for r in t:
    print(r["step"], repr(r["time"]), r["particle"], repr(r["x"]), repr(r["y"]), r["group"],
          r["state"].replace(" ", "_"), r["on_wall"], repr(r["wall_distance"]),
          repr(r["f_dot_nu"]), repr(r["fx"]), repr(r["fy"]), repr(r["energy"]))
"#
        ),
        dir,
    );
    dumped
        .lines()
        .map(|line| {
            let v: Vec<&str> = line.split(' ').collect();
            let f = |k: usize| v[k].parse::<f64>().unwrap();
            Row {
                step: v[0].parse().unwrap(),
                time: f(1),
                particle: v[2].parse().unwrap(),
                x: f(3),
                y: f(4),
                state: match v[6] {
                    "interior" => "interior",
                    "sliding" => "sliding",
                    "free_to_leave" => "free to leave",
                    other => panic!("state {other}"),
                },
                on_wall: v[7] == "True",
                wall_distance: f(8),
                f_dot_nu: f(9),
                fx: f(10),
                fy: f(11),
                energy: f(12),
            }
        })
        .collect()
}

#[test]
fn the_table_holds_every_logged_step_exactly_as_the_library_computes_it() {
    let dir = scratch("table");
    let dir: &Path = dir.as_ref();
    let said = confine_ok(
        &[
            "--scene",
            "circle-case1",
            "--n",
            "120",
            "--t-end",
            "10",
            "--log-every",
            "4",
            "--quiet",
            "--save",
            "run.rrd",
            "--table",
            "run.arrow",
        ],
        dir,
    );
    assert!(said.contains("Table written to run.arrow"), "{said}");
    assert!(!dir.join("run.arrow.partial").exists());
    let expected = library_rows("circle-case1", 120, 10.0, 4);
    // Steps 0, 4, …, 20: six frames of 120 particles.
    assert_eq!(expected.len(), 6 * 120);
    let got = table_rows("run.arrow", dir);
    assert_eq!(got.len(), expected.len());
    for (g, e) in got.iter().zip(&expected) {
        assert_eq!(g, e);
    }
    // What f32 positions cannot show: the particles on the wall sit within its tolerance of
    // it, and the others measurably inside.
    let on_wall = got.iter().filter(|r| r.on_wall).count();
    assert!(on_wall > 0);
    for r in &got {
        assert_eq!(r.on_wall, r.wall_distance < ON_WALL_TOLERANCE, "{r:?}");
    }
    // pandas and polars read the same file without the simulator.
    let summary = run_python(
        r#"
import pandas, polars
p = pandas.read_feather("run.arrow")
q = polars.read_ipc("run.arrow")
print(len(p), q.height, (p.x.to_numpy() == q["x"].to_numpy()).all(), sorted(p.group.unique()), list(q.columns))
"#,
        dir,
    );
    assert!(
        summary.starts_with("720 720 True ['blue', 'red'] ['step', 'time', 'particle', 'x', 'y', 'group', 'state', 'on_wall', 'wall_distance', 'f_dot_nu', 'fx', 'fy', 'energy']"),
        "{summary}"
    );
}

#[test]
fn the_readme_snippet_loads_a_run_into_numpy() {
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let snippet = readme
        .split("```python\n")
        .nth(1)
        .and_then(|block| block.split("```").next())
        .expect("the README has a ```python block");
    assert!(snippet.lines().count() <= 5, "{snippet}");
    let dir = scratch("table-readme");
    let dir: &Path = dir.as_ref();
    // The README's first command with the table beside the recording.
    confine_ok(
        &[
            "--scene",
            "horseshoe",
            "--n",
            "150",
            "--t-end",
            "20",
            "--quiet",
            "--save",
            "out.rrd",
            "--table",
            "out.arrow",
        ],
        dir,
    );
    let printed = run_python(
        &format!("{snippet}\nfor x, y in xy:\n    print(repr(float(x)), repr(float(y)))\n"),
        dir,
    );
    let mut lines = printed.lines();
    let headline = lines.next().unwrap();
    let expected = library_rows("horseshoe", 150, 20.0, u64::MAX);
    let last_step = expected.iter().map(|r| r.step).max().unwrap();
    let last: Vec<&Row> = expected.iter().filter(|r| r.step == last_step).collect();
    let on_wall = last.iter().filter(|r| r.on_wall).count();
    let (counts, energy) = headline.split_once(", E = ").unwrap();
    assert_eq!(counts, format!("150 particles, {on_wall} on ∂Ω"));
    assert_eq!(energy.parse::<f64>().unwrap(), last[0].energy);
    let xy: Vec<(f64, f64)> = lines
        .map(|l| {
            let (x, y) = l.split_once(' ').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect();
    let simulated: Vec<(f64, f64)> = last.iter().map(|r| (r.x, r.y)).collect();
    assert_eq!(xy, simulated);
}

#[test]
fn a_killed_runs_table_is_recovered_with_its_whole_frames() {
    let dir = scratch("table-killed");
    let dir: &Path = dir.as_ref();
    let (mut run, _) = spawn_confine(&long_run(&["--save", "k.rrd", "--table", "k.arrow"]), dir);
    let partial = dir.join("k.arrow.partial");
    wait_for_growth(&partial, 400_000);
    run.kill().unwrap();
    wait_for_exit(&mut run, Duration::from_secs(20));
    assert!(!dir.join("k.arrow").exists());
    // Another run refuses to write over it and says how to complete it.
    let again = long_run(&["--save", "other.rrd", "--table", "k.arrow"]);
    let again: Vec<&str> = again.iter().map(String::as_str).collect();
    let refused = confine(&again, dir);
    assert_eq!(refused.status.code(), Some(1));
    assert!(
        text(&refused).contains("confine recover k.arrow.partial"),
        "{}",
        text(&refused)
    );
    // Recover never reads a finished file, never writes over the partial file it reads, and
    // writes a table only into a .arrow file; each refusal keeps the partial file as it was.
    let size = std::fs::metadata(&partial).unwrap().len();
    std::fs::write(dir.join("finished.arrow"), "the user's table").unwrap();
    for (args, expected) in [
        (
            vec![
                "recover",
                "k.arrow.partial",
                "--save",
                "k.arrow.partial",
                "--force",
            ],
            "is the partial file itself",
        ),
        (
            vec!["recover", "k.arrow.partial", "--save", "k.rrd"],
            "holds a table, which goes to a .arrow file",
        ),
        (
            vec!["recover", "finished.arrow", "--save", "copy.arrow"],
            "finished.arrow does not end in .partial",
        ),
    ] {
        let refused = confine(&args, dir);
        assert_eq!(
            refused.status.code(),
            Some(1),
            "{args:?}: {}",
            text(&refused)
        );
        assert!(
            text(&refused).contains(expected),
            "{args:?}: {}",
            text(&refused)
        );
        assert_eq!(std::fs::metadata(&partial).unwrap().len(), size);
    }
    assert_eq!(
        std::fs::read_to_string(dir.join("finished.arrow")).unwrap(),
        "the user's table"
    );
    // The temporary file of a recover that was killed does not block the next one.
    std::fs::write(dir.join("k.arrow.recovering"), "cut off").unwrap();
    let said = confine_ok(&["recover", "k.arrow.partial"], dir);
    assert!(!dir.join("k.arrow.recovering").exists());
    assert!(said.contains("whole frames"), "{said}");
    assert!(!partial.exists());
    // Whole frames of 600 particles at steps 0, 5, 10, …, with nothing cut off.
    let checked = run_python(
        r#"
import pyarrow.feather as feather
t = feather.read_table("k.arrow")
steps = sorted(set(t.column("step").to_pylist()))
print(t.num_rows % 600 == 0, t.num_rows // 600 == len(steps), steps == list(range(0, 5 * len(steps), 5)))
"#,
        dir,
    );
    assert_eq!(checked.trim(), "True True True", "{said}");
}

#[test]
fn a_table_that_cannot_be_written_is_refused_before_anything_is_touched() {
    let dir = scratch("table-bad");
    let dir: &Path = dir.as_ref();
    std::fs::write(dir.join("kept.arrow"), "the user's data").unwrap();
    let short = ["--scene", "channel", "--n", "20", "--t-end", "2", "--quiet"];
    for (extra, expected) in [
        (
            vec!["--table", "kept.arrow", "--save", "a.rrd"],
            "kept.arrow already exists; pass --force",
        ),
        (
            vec!["--table", "t.csv"],
            "--table t.csv: tables are Arrow IPC files",
        ),
        (
            vec!["--table", "missing/t.arrow"],
            "the folder missing does not exist",
        ),
        (
            vec!["--table", "t.arrow", "--compare", "dt=0.5,1"],
            "takes no --table",
        ),
        (
            vec!["--force"],
            "--force replaces an existing --save or --table file, and neither is given",
        ),
    ] {
        let mut args = short.to_vec();
        args.extend(&extra);
        let output = confine(&args, dir);
        let said = text(&output);
        assert_eq!(output.status.code(), Some(1), "{extra:?}: {said}");
        assert!(said.contains(expected), "{extra:?}: {said}");
        assert_eq!(said.trim().lines().count(), 1, "{extra:?}: {said}");
    }
    assert_eq!(
        std::fs::read_to_string(dir.join("kept.arrow")).unwrap(),
        "the user's data"
    );
    assert!(!dir.join("a.rrd").exists());
    // With --force the table replaces the old file.
    let mut args = short.to_vec();
    args.extend(["--table", "kept.arrow", "--force"]);
    confine_ok(&args, dir);
    let rows = run_python(
        "import pyarrow.feather as f; print(f.read_table('kept.arrow').num_rows)",
        dir,
    );
    // Positions are logged at step 0 and at the last of the 4 steps of Δt = 0.5 (the channel
    // logs every 10 steps).
    assert_eq!(rows.trim(), "40");
}
