//! Runs of several kinds through the binary: `--compare` over n and over the integrator, a
//! small `confine bench`, and the recorded positions against the library's own run.

use super::{number_before, saved_run, scene};
use crate::common::*;
use confine::physics::integrator::Method;
use confine::physics::observer::{Frame, Observer, ObserverError};
use confine::physics::simulation;
use confine::scene::Overrides;

/// `--compare n=30,60,120` of a run of 60 particles to t = 10: each run goes to the same rescaled
/// time t/n = 10/60, so n = 30 takes 10 steps of Δt = 0.5, n = 60 20 and n = 120 40; one energy
/// series per value under /compare/n_N on the rescaled time axis, each run named on the
/// terminal and in the run log. The n = 60 curve is the single run of 60 particles.
#[test]
fn compare_over_n_records_one_energy_curve_per_n_to_the_same_rescaled_time() {
    let dir = scratch("modes-compare-n");
    let base = ["--scene", "circle-case1", "--n", "60", "--t-end", "10"];
    let mut args = base.to_vec();
    args.extend(["--compare", "n=30,60,120"]);
    let (out, recording) = saved_run(&dir, "compare.rrd", &args);
    assert_eq!(recording["timelines"], serde_json::json!(["rescaled_time"]));
    let runs = recording["texts"]["/compare_runs"].to_string();
    for (n, steps) in [(30u64, 10u64), (60, 20), (120, 40)] {
        let said = format!("n={n}: {steps} steps to t = {}", steps / 2);
        assert!(out.contains(&said), "{said:?} not in {out}");
        assert!(runs.contains(&said), "{said:?} not in {runs}");
        let curve = timed_series(&recording, &format!("/compare/n_{n}"));
        assert_eq!(curve.len() as u64, steps + 1, "n = {n}");
        assert_eq!(curve[0].0, 0.0);
        let end = curve.last().unwrap().0;
        assert!(
            (end - 10.0 / 60.0).abs() < 1e-8,
            "n = {n} ends at t/n = {end}"
        );
        // Steps of Δt/n on the rescaled axis.
        let step = curve[1].0 - curve[0].0;
        assert!((step - 0.5 / n as f64).abs() < 1e-8, "n = {n}: {step}");
    }
    let entities: Vec<&String> = recording["series"]
        .as_object()
        .unwrap()
        .keys()
        .filter(|k| k.starts_with("/compare/"))
        .collect();
    assert_eq!(entities.len(), 3, "{entities:?}");
    let (_, single) = saved_run(&dir, "single.rrd", &base);
    let single: Vec<f64> = series(&single, "/energy").iter().map(|e| e.1).collect();
    let compared: Vec<f64> = timed_series(&recording, "/compare/n_60")
        .iter()
        .map(|e| e.1)
        .collect();
    assert_eq!(compared, single);
}

/// `--compare integrator=rk4,euler,penalty,adaptive,event`: one energy curve per integrator on
/// the simulated time axis, 21 values for the fixed steps of Δt = 0.5 to t = 10, one per chosen
/// step for the adaptive and event-driven ones, as many as their single runs take; all from the
/// same E(X°) to t = 10.
#[test]
fn compare_over_the_integrator_records_one_energy_curve_per_integrator() {
    let dir = scratch("modes-compare-integrator");
    let base = ["--scene", "circle-case1", "--n", "60", "--t-end", "10"];
    let mut args = base.to_vec();
    let every = format!("integrator={}", Method::NAMES.join(","));
    args.extend(["--compare", &every]);
    let (out, recording) = saved_run(&dir, "compare.rrd", &args);
    assert_eq!(recording["timelines"], serde_json::json!(["sim_time"]));
    let runs = recording["texts"]["/compare_runs"].to_string();
    let mut starts = Vec::new();
    for integrator in Method::NAMES {
        let label = format!("integrator={integrator}:");
        let line = out
            .lines()
            .find(|l| l.contains(&label))
            .unwrap_or_else(|| panic!("no line for {integrator}: {out}"));
        let steps = number_before(line, " steps to t = 10");
        assert!(runs.contains(&format!("{label} {steps} steps")), "{runs}");
        let (single_out, single) = saved_run(
            &dir,
            &format!("{integrator}.rrd"),
            &[&base[..], &["--integrator", integrator]].concat(),
        );
        let expected = number_before(&single_out, &format!(" {integrator} steps"));
        assert_eq!(steps, expected, "{integrator}: {out}");
        let method = Method::from_name(integrator, 100.0, 1e-6).unwrap();
        if !method.chooses_its_steps() {
            assert_eq!(steps, 20, "{integrator}");
        }
        let curve = timed_series(&recording, &format!("/compare/integrator_{integrator}"));
        assert_eq!(curve.len() as u64, steps + 1, "{integrator}");
        assert!(
            (curve.last().unwrap().0 - 10.0).abs() < 1e-9,
            "{integrator}"
        );
        let values: Vec<f64> = curve.iter().map(|e| e.1).collect();
        let single: Vec<f64> = series(&single, "/energy").iter().map(|e| e.1).collect();
        assert_eq!(values, single, "{integrator}");
        starts.push(curve[0]);
    }
    assert!(starts.windows(2).all(|w| w[0] == w[1]), "{starts:?}");
}

/// The rows of the Markdown table under `header`, cells trimmed.
fn table(out: &str, header: &str) -> Vec<Vec<String>> {
    out.lines()
        .skip_while(|l| !l.starts_with(header))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            l.trim_matches('|')
                .split(" | ")
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}

/// "0.51 G", "2.72 M" or "0.08 ms": the number in front.
fn leading_number(cell: &str) -> f64 {
    cell.split_whitespace()
        .next()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{cell:?} is not a number"))
}

/// `confine bench` at tiny sizes: the kernel table has the same methods at every size, each
/// with a positive time and rate and the naive loop at 1.0×; the tree table a row per size and
/// θ with a positive rate and a small error; the skipped tables are absent. Bad sizes are one
/// error each.
#[test]
fn bench_at_tiny_sizes_prints_a_row_per_size_with_positive_rates() {
    let dir = scratch("modes-bench");
    let out = confine_ok(
        &[
            "bench",
            "--sizes",
            "200,300",
            "--seconds",
            "0.05",
            "--tree-sizes",
            "2000,3000",
            "--octree-sizes",
            "3000",
            "--thetas",
            "0.3,0.6",
            "--law-sizes",
            "--fast-sizes",
            "--scaling-sizes",
            "300,1000",
        ],
        &dir,
    );
    let kernels = table(&out, "| method | n |");
    let methods = |n: &str| -> Vec<String> {
        kernels
            .iter()
            .filter(|r| r[1] == n)
            .map(|r| r[0].clone())
            .collect()
    };
    assert!(methods("200").len() >= 2, "{out}");
    assert_eq!(methods("200"), methods("300"), "{out}");
    assert_eq!(kernels.len(), 2 * methods("200").len(), "{out}");
    // Space's direct sum and its naive loop sit next to the plane's.
    let space: Vec<String> = methods("200")
        .into_iter()
        .filter(|m| m.starts_with("space: "))
        .collect();
    // The naive loop; per target, and on AVX-512 each pair once, with and without the energy.
    let has_avx512 = kernels.iter().any(|r| r[0].starts_with("AVX-512"));
    assert_eq!(space.len(), if has_avx512 { 5 } else { 3 }, "{out}");
    assert_eq!(space[0], "space: naive double loop (1 thread)", "{out}");
    assert!(space[2].ends_with(", forces only"), "{out}");
    for row in &kernels {
        assert!(
            leading_number(&row[2]) > 0.0 && leading_number(&row[3]) > 0.0,
            "{row:?}"
        );
        assert!(leading_number(&row[7]) < 1e-12, "{row:?}");
        if row[0].starts_with("naive") {
            assert_eq!(row[4], "1.0×", "{row:?}");
        }
        // The AVX-512 kernels have a counted roofline at a measured clock, which bounds their
        // rate; no other does.
        if row[0].starts_with("AVX-512") || row[0].starts_with("space: AVX-512") {
            let (roofline, fraction) = (leading_number(&row[5]), leading_number(&row[6]));
            assert!(row[5].ends_with(" GHz"), "{row:?}");
            assert!(roofline > leading_number(&row[3]), "{row:?}");
            assert!(fraction > 0.0 && fraction <= 100.0, "{row:?}");
        } else {
            assert_eq!((row[5].as_str(), row[6].as_str()), ("–", "–"), "{row:?}");
        }
    }
    let clock = out
        .lines()
        .find(|l| l.starts_with("rooflines: "))
        .unwrap_or_else(|| panic!("no roofline line: {out}"));
    assert_eq!(
        clock.contains("cycles per operation on the multiplies'"),
        has_avx512,
        "{clock}"
    );
    let tree = table(&out, "| n | θ |");
    let keys: Vec<(String, String)> = tree.iter().map(|r| (r[0].clone(), r[1].clone())).collect();
    let expected: Vec<(String, String)> = ["2000", "3000"]
        .iter()
        .flat_map(|n| ["0.3", "0.6"].map(|t| (n.to_string(), t.to_string())))
        .collect();
    assert_eq!(keys, expected, "{out}");
    for row in &tree {
        assert!(leading_number(&row[3]) > 0.0, "{row:?}");
        assert!(leading_number(&row[6]) < 1e-4, "rms force error {row:?}");
        // An evaluation on the kept tree, timed with its ratio to one that builds it.
        assert!(leading_number(&row[8]) > 0.0, "{row:?}");
        assert!(row[8].ends_with("×)"), "{row:?}");
    }
    // The octree's table follows its title, one row per θ, as accurate as the quadtree's.
    let (_, after) = out
        .split_once("space: the octree")
        .unwrap_or_else(|| panic!("no octree table: {out}"));
    let octree = table(after, "| n | θ |");
    let keys: Vec<(String, String)> = octree
        .iter()
        .map(|r| (r[0].clone(), r[1].clone()))
        .collect();
    assert_eq!(
        keys,
        [("3000", "0.3"), ("3000", "0.6")].map(|(n, t)| (n.to_string(), t.to_string())),
        "{out}"
    );
    for row in &octree {
        assert!(leading_number(&row[3]) > 0.0, "{row:?}");
        assert!(leading_number(&row[6]) < 1e-6, "rms force error {row:?}");
        // The octree builds its tree at every evaluation.
        assert_eq!(row[8], "–", "{row:?}");
    }
    assert!(!out.contains("| law |"), "skipped tables printed: {out}");
    // The scaling table: a row per n, each RK4 step (four evaluations and the rest) slower than
    // one evaluation, the heap per particle counted, and the slopes fitted.
    let scaling = table(&out, "| n | direct sum per evaluation |");
    assert_eq!(
        scaling.iter().map(|r| r[0].as_str()).collect::<Vec<_>>(),
        ["300", "1000"],
        "{out}"
    );
    for row in &scaling {
        let (direct, tree, step) = (
            leading_number(&row[1]),
            leading_number(&row[2]),
            leading_number(&row[3]),
        );
        assert!(direct > 0.0 && tree > 0.0 && step > direct, "{row:?}");
        for heap in [&row[4], &row[5]] {
            let bytes = leading_number(heap);
            assert!((16.0..100_000.0).contains(&bytes), "{row:?}");
        }
    }
    let slopes = out
        .lines()
        .find_map(|l| l.strip_prefix("fitted slopes of log time against log n: direct sum "))
        .unwrap_or_else(|| panic!("no slopes: {out}"));
    let direct_slope = leading_number(slopes.split(',').next().unwrap_or_default());
    assert!((1.0..3.0).contains(&direct_slope), "{slopes}");
    for bad in [
        ["--sizes", "1"],
        ["--sizes", "0"],
        ["--scaling-sizes", "1"],
        ["--tree-sizes", "1"],
        ["--thetas", "1"],
        ["--seconds", "0"],
    ] {
        let output = confine(&["bench", bad[0], bad[1]], &dir);
        let message = text(&output);
        assert_eq!(output.status.code(), Some(1), "{bad:?}: {message}");
        assert!(
            message.starts_with("error: bench needs"),
            "{bad:?}: {message}"
        );
        assert_eq!(message.lines().count(), 1, "{bad:?}: {message}");
    }
    // Not a number at all: the argument parser's error, naming the option.
    let output = confine(&["bench", "--sizes", "many"], &dir);
    assert_eq!(output.status.code(), Some(2));
    assert!(text(&output).contains("error: invalid value 'many' for '--sizes"));
}

/// `confine bench --scaling-figure`: the scaling table drawn into a new SVG with its three
/// curves and their slopes, put in place whole; an existing file is left as it was, a missing
/// folder is refused before any timing, and the figure needs the table's sizes. An empty
/// `--sizes` skips the kernels' table.
#[test]
fn bench_draws_the_scaling_figure_into_a_new_file_and_never_replaces_one() {
    let dir = scratch("modes-bench-figure");
    let args = |figure: &str| {
        [
            "bench",
            "--sizes",
            "--seconds",
            "0.02",
            "--tree-sizes",
            "--octree-sizes",
            "--law-sizes",
            "--fast-sizes",
            "--scaling-sizes",
            "200,400",
            "--scaling-figure",
        ]
        .iter()
        .map(|a| a.to_string())
        .chain([figure.to_string()])
        .collect::<Vec<String>>()
    };
    let run = |figure: &str| {
        let args = args(figure);
        confine(&args.iter().map(String::as_str).collect::<Vec<_>>(), &dir)
    };
    let output = run("scaling.svg");
    assert!(output.status.success(), "{}", text(&output));
    // `--sizes` with no value skips the kernels' table.
    assert!(!text(&output).contains("| method |"), "{}", text(&output));
    let figure = std::fs::read_to_string(dir.join("scaling.svg")).unwrap();
    assert!(figure.contains("<svg"), "{figure}");
    for label in [
        "direct sum per evaluation: slope ",
        "tree per evaluation: slope ",
        "RK4 step of disk-large: slope ",
    ] {
        assert!(figure.contains(label), "{label} missing");
    }
    let names: Vec<String> = std::fs::read_dir(&*dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["scaling.svg"], "left behind: {names:?}");
    // Again into the same name: refused, and the figure is the one written before.
    let again = run("scaling.svg");
    assert_eq!(again.status.code(), Some(1), "{}", text(&again));
    assert!(text(&again).contains("exists"), "{}", text(&again));
    assert_eq!(
        std::fs::read_to_string(dir.join("scaling.svg")).unwrap(),
        figure
    );
    // A folder that is not there: refused before the tables are timed.
    let missing = run("no-such-folder/scaling.svg");
    assert_eq!(missing.status.code(), Some(1), "{}", text(&missing));
    let message = text(&missing);
    assert!(
        message.contains("the folder no-such-folder does not exist"),
        "{message}"
    );
    assert!(!message.contains("| method |"), "timed first: {message}");
    // A folder's name: refused likewise.
    let nameless = run("..");
    assert_eq!(nameless.status.code(), Some(1), "{}", text(&nameless));
    assert!(
        text(&nameless).contains("it is a folder; name a file in it"),
        "{}",
        text(&nameless)
    );
    // Without the table's sizes there is nothing to draw.
    let alone = confine(&["bench", "--scaling-figure", "other.svg"], &dir);
    assert_eq!(alone.status.code(), Some(1), "{}", text(&alone));
    assert!(text(&alone).contains("--scaling-sizes"), "{}", text(&alone));
    assert!(!dir.join("other.svg").exists());
}

/// The positions of the frames that carry them, by step.
#[derive(Default)]
struct Logged {
    frames: Vec<(u64, Vec<[f64; 2]>)>,
    energies: Vec<f64>,
}

impl Observer for Logged {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.energies.push(frame.energy);
        if let Some(positions) = frame.positions {
            let points = positions.iter().map(|p| [p.x, p.y]).collect();
            self.frames.push((frame.step, points));
        }
        Ok(())
    }
}

/// The binary records what the library simulates: at the same steps, every position equals the
/// library's f64 one rounded to f32, and the energy series is the library's to the last bit; for the
/// projected RK4 in the disk and the adaptive integrator in the driven channel.
#[test]
fn recorded_positions_equal_the_simulated_ones_rounded_to_f32() {
    let dir = scratch("modes-library");
    for (name, integrator, method) in [
        ("circle-case1", "rk4", Method::Rk4Projection),
        ("channel", "adaptive", Method::Adaptive { tolerance: 1e-6 }),
    ] {
        let run = scene(
            name,
            &Overrides {
                n: Some(60),
                t_end: Some(10.0),
                log_every: Some(3),
                seed: Some(11),
                method: Some(method),
                ..Default::default()
            },
        );
        let mut logged = Logged::default();
        simulation::run(&run.setup, &mut logged).unwrap();
        let (_, recording) = saved_run(
            &dir,
            &format!("{name}.rrd"),
            &[
                "--scene",
                name,
                "--n",
                "60",
                "--t-end",
                "10",
                "--log-every",
                "3",
                "--seed",
                "11",
                "--integrator",
                integrator,
            ],
        );
        let recorded = frames(&recording);
        assert!(logged.frames.len() > 3, "{name}");
        assert_eq!(
            recorded.iter().map(|f| f.0).collect::<Vec<_>>(),
            logged.frames.iter().map(|f| f.0).collect::<Vec<_>>(),
            "{name}: the steps"
        );
        for ((step, got), (_, simulated)) in recorded.iter().zip(&logged.frames) {
            assert_eq!(got.len(), simulated.len());
            for (i, (g, s)) in got.iter().zip(simulated).enumerate() {
                // The recorded value is an f32; read back through JSON it is within an f64 ulp
                // of it, so rounding to f32 recovers it exactly.
                let recorded = [g[0] as f32, g[1] as f32];
                let rounded = [s[0] as f32, s[1] as f32];
                assert_eq!(
                    recorded, rounded,
                    "{name}: step {step}, particle {i}: simulated {s:?}"
                );
            }
        }
        // The energies are recorded in f64; the JSON reader may round them by an ulp.
        let energy = series(&recording, "/energy");
        assert_eq!(energy.len(), logged.energies.len(), "{name}");
        for ((step, got), simulated) in energy.iter().zip(&logged.energies) {
            assert!(
                (got - simulated).abs() <= 2.0 * f64::EPSILON * simulated.abs(),
                "{name}: step {step}: recorded E = {got}, simulated {simulated}"
            );
        }
    }
}
