use crate::common::*;
use std::collections::HashMap;

fn observations(dir: &std::path::Path) -> HashMap<String, f64> {
    let text = std::fs::read_to_string(dir.join("observations.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("name,value"));
    lines
        .map(|line| {
            let (name, value) = line.split_once(',').unwrap();
            (name.to_string(), value.parse::<f64>().unwrap())
        })
        .collect()
}

const RECORDED: [&str; 6] = [
    "circle-case1",
    "circle-case2",
    "dumbbell",
    "channel",
    "channel-bump",
    "channel-horseshoe",
];

const COMPARISONS: [&str; 5] = [
    "energy-case1-case2",
    "energy-dt",
    "energy-n",
    "energy-dumbbell-case2",
    "energy-channels",
];

#[test]
fn the_quick_reproduction_writes_verifying_recordings_figures_and_the_papers_observations() {
    let dir = scratch("reproduce-quick");
    let out = dir.join("out");
    let printed = confine_ok(
        &["reproduce", "--quick", "--out", out.to_str().unwrap()],
        &dir,
    );
    assert!(
        printed.contains("| experiment | the paper observes |"),
        "{printed}"
    );
    for name in RECORDED.iter().chain(&COMPARISONS) {
        let rrd = out.join(format!("{name}.rrd"));
        assert_verifies(&rrd);
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    }
    for figure in ["energy-case2.svg", "energy-channels-difference.svg"] {
        assert!(out.join(figure).is_file(), "{figure}");
    }
    // The convergence study: one log–log panel per experiment, one curve per method.
    let convergence = std::fs::read_to_string(out.join("convergence.svg")).unwrap();
    assert!(convergence.starts_with("<svg") && convergence.trim_end().ends_with("</svg>"));
    for experiment in CONVERGENCE {
        assert!(
            convergence.contains(&format!("{experiment}: n = 300")),
            "{experiment}"
        );
    }
    assert_eq!(
        convergence.matches(": order ").count(),
        4 * CONVERGENCE.len()
    );
    let table = std::fs::read_to_string(out.join("table.md")).unwrap();
    assert!(
        printed.contains(table.trim_end()),
        "the printed table is table.md"
    );
    // Four cells in every row: no `|` inside one.
    for row in table.lines() {
        assert_eq!(row.matches('|').count(), 5, "{row}");
    }
    // The snapshots draw red and blue particles; the energy plots one curve per run.
    let case2 = std::fs::read_to_string(out.join("circle-case2.svg")).unwrap();
    assert!(case2.contains("#d62728") && case2.contains("#1f77b4"));
    assert_eq!(case2.matches("t = ").count(), 4, "four snapshot times");
    let energy_n = std::fs::read_to_string(out.join("energy-n.svg")).unwrap();
    assert_eq!(energy_n.matches("n = ").count(), 5);
    // The Δt comparison's recording holds both energy series on one time axis.
    let recording = read_recording(&out.join("energy-dt.rrd"));
    let fine = timed_series(&recording, "/compare/dt_0.5");
    let coarse = timed_series(&recording, "/compare/dt_3");
    assert_eq!((fine.len(), coarse.len()), (121, 21));
    assert_eq!(fine.last().unwrap().0, 60.0);

    let values = observations(&out);
    check_observations(&values, &[75, 150, 300, 600, 1200]);
    check_convergence(&values, &table);
}

/// The experiments of the convergence study.
const CONVERGENCE: [&str; 2] = ["circle-case1", "dumbbell"];

/// The convergence study against the event-driven reference (the same runs in the quick and the
/// full reproduction).
fn check_convergence(v: &HashMap<String, f64>, table: &str) {
    let get = |name: &str| *v.get(name).unwrap_or_else(|| panic!("no {name} in {v:?}"));
    for experiment in CONVERGENCE {
        let value = |what: &str| get(&format!("{experiment}.convergence.{what}"));
        // Many particles are on the curved wall at T (72 and 76 of 300 measured), so the
        // contacts, not the smooth flow, set the order.
        assert!(value("on_boundary") >= 50.0, "{experiment}");
        let reference_error = value("reference_error");
        assert!(
            table.contains(&format!("| {experiment} convergence | (a reference")),
            "{table}"
        );
        for method in ["rk4", "penalty", "euler", "adaptive"] {
            let order = value(&format!("{method}.order"));
            let errors: Vec<f64> = (0..)
                .map_while(|k| v.get(&format!("{experiment}.convergence.{method}.error{k}")))
                .copied()
                .collect();
            assert!(errors.len() >= 4, "{experiment} {method}: {errors:?}");
            // The reference's own error (2.4e-10 and 6.3e-9 measured) is far below every error
            // it judges (at least 1.0e-4), so the orders are those of the methods.
            assert!(
                errors.iter().all(|e| reference_error < 1e-3 * e),
                "{experiment} {method}: reference error {reference_error} vs {errors:?}"
            );
            // Each halving of Δt (each tighter tolerance) brings the run closer.
            assert!(
                errors.windows(2).all(|w| w[1] < w[0]),
                "{experiment} {method}: {errors:?}"
            );
            // First order: the fixed-step schemes measured 1.00 to 1.05, the adaptive one
            // 0.99 and 0.87 in its mean step. The ranges leave room for round-off and a changed
            // force kernel, and exclude what would mean something else: order 2 or more (the
            // contacts no longer limit) or about 0 (errors that saturate: instability, chaos).
            let first_order = if method == "adaptive" {
                0.6..1.4
            } else {
                0.8..1.25
            };
            assert!(
                first_order.contains(&order),
                "{experiment} {method}: order {order}"
            );
            assert!(
                table.contains(&format!("order {order:.2} (errors")),
                "{experiment} {method}: {table}"
            );
        }
    }
}

/// The table's numbers against the paper's observations (the same criteria for the quick and the
/// full reproduction, whose disk runs are the same flow at different n).
fn check_observations(v: &HashMap<String, f64>, n_values: &[usize]) {
    let get = |name: &str| *v.get(name).unwrap_or_else(|| panic!("no {name} in {v:?}"));
    // No mixing: the share of other-colour nearest neighbours stays far below a random mix's.
    for name in RECORDED {
        let end = get(&format!("{name}.other_colour_neighbours.end"));
        let random = get(&format!("{name}.other_colour_neighbours.random"));
        assert!(end < 0.4 * random, "{name}: {end} vs random {random}");
    }
    // Denser near the wall of the disk than in its middle.
    for name in ["circle-case1", "circle-case2"] {
        assert!(get(&format!("{name}.density.ratio")) > 2.0, "{name}");
    }
    // Δt = 3 raises the energy, Δt = 0.5 does not.
    assert_eq!(get("dt0.5.energy_rises"), 0.0);
    assert!(get("dt3.energy_rises") > 0.0);
    // E at t/n = 1 grows with n, by less at each doubling.
    let energies: Vec<f64> = n_values
        .iter()
        .map(|n| get(&format!("energy_n.{n}")))
        .collect();
    assert!(energies.windows(2).all(|w| w[1] > w[0]), "{energies:?}");
    let gaps: Vec<f64> = (0..4).map(|k| get(&format!("energy_n.gap{k}"))).collect();
    assert!(gaps.windows(2).all(|w| w[1] < w[0]), "{gaps:?}");
    let exponent = get("energy_n.gap_exponent");
    assert!((0.2..0.8).contains(&exponent), "gaps ∝ n^-{exponent}");
    // Both lobes of the dumbbell fill; its energy decays more slowly than in the disk.
    let (left, right) = (get("dumbbell.left"), get("dumbbell.right"));
    assert!(left > 0.25 * (left + right) && right > 0.25 * (left + right));
    for k in 0..2 {
        assert!(get(&format!("dumbbell.energy.{k}")) > get(&format!("circle-case2.energy.{k}")));
    }
    // Channels: everything flows past the obstacles; the horseshoe holds particles on its front
    // and slows the flow and the energy decay, the bump much less so.
    let flux = |name: &str| get(&format!("{name}.flux"));
    for name in ["channel", "channel-bump", "channel-horseshoe"] {
        assert!(get(&format!("{name}.passed")) > 100.0, "{name}");
    }
    assert!(flux("channel-horseshoe") < flux("channel"));
    assert!((flux("channel-bump") - flux("channel")).abs() < 0.1 * flux("channel"));
    assert!(get("channel-horseshoe.stuck") >= 10.0);
    assert!(get("channel-horseshoe.stuck") > get("channel-bump.stuck"));
    let mid = |name: &str| get(&format!("{name}.energy_mid"));
    assert!(mid("channel-horseshoe") > mid("channel"));
    assert!(
        (mid("channel-bump") - mid("channel")).abs() < mid("channel-horseshoe") - mid("channel")
    );
    // Prop. 3.2: E never rose at the paper's Δt. Prop. 2.5: particles leave the wall at small
    // angles, of the order of one step's turn of the wall; in the disk they never leave it.
    for name in RECORDED {
        assert_eq!(get(&format!("{name}.energy_rises")), 0.0, "{name}");
    }
    for name in ["circle-case1", "circle-case2"] {
        assert_eq!(get(&format!("{name}.detach_events")), 0.0, "{name}");
    }
    for name in ["dumbbell", "channel-bump", "channel-horseshoe"] {
        assert!(get(&format!("{name}.detach_events")) > 0.0, "{name}");
        assert!(get(&format!("{name}.detach_angle_largest")) < 5.0, "{name}");
    }
}

#[test]
#[ignore = "the full reproduction of Section 4 takes several minutes; run with --ignored"]
fn the_full_reproduction_shows_the_papers_observations() {
    let dir = scratch("reproduce-full");
    let out = dir.join("out");
    confine_ok(&["reproduce", "--out", out.to_str().unwrap()], &dir);
    for name in RECORDED.iter().chain(&COMPARISONS) {
        assert_verifies(&out.join(format!("{name}.rrd")));
    }
    let values = observations(&out);
    check_observations(&values, &[188, 375, 750, 1500, 3000]);
    let table = std::fs::read_to_string(out.join("table.md")).unwrap();
    check_convergence(&values, &table);
}

#[test]
fn reproduce_into_a_path_that_is_a_file_fails_with_one_clear_line() {
    let dir = scratch("reproduce-bad-out");
    let file = dir.join("taken");
    std::fs::write(&file, "not a folder").unwrap();
    let output = confine(
        &["reproduce", "--quick", "--out", file.to_str().unwrap()],
        &dir,
    );
    assert_eq!(output.status.code(), Some(1));
    let message = text(&output);
    assert!(
        message.starts_with("error: reproducing Section 4: cannot create the output folder"),
        "{message}"
    );
    assert_eq!(message.trim_end().lines().count(), 1, "{message}");
}

const RECORDED_IN_SPACE: [&str; 6] = [
    "ball-case1",
    "ball-case2",
    "dumbbell-revolution",
    "pipe",
    "pipe-bump",
    "pipe-cup",
];

/// `reproduce --space --quick`, in its default folder: every experiment in space recorded in 3D
/// with its slab figure, the three energy comparisons, and the planar table's observations
/// measured in space, which hold there too.
#[test]
fn the_quick_reproduction_in_space_records_the_six_scenes_and_measures_the_observations() {
    let dir = scratch("reproduce-space");
    let printed = confine_ok(&["reproduce", "--space", "--quick"], &dir);
    let out = dir.join("reproduction-space");
    let comparisons = [
        "energy-ball-case1-case2",
        "energy-dumbbell-ball-case2",
        "energy-pipes",
    ];
    for name in RECORDED_IN_SPACE.iter().chain(&comparisons) {
        assert_verifies(&out.join(format!("{name}.rrd")));
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{name}"
        );
    }
    assert!(out.join("energy-pipes-difference.svg").is_file());
    let table = std::fs::read_to_string(out.join("table.md")).unwrap();
    assert!(
        printed.contains(table.trim_end()),
        "the printed table is table.md"
    );
    for row in table.lines() {
        assert_eq!(row.matches('|').count(), 5, "{row}");
    }
    // The recordings are the runs in space: three coordinates per particle, all in the ball.
    let recording = read_recording(&out.join("ball-case2.rrd"));
    let frames = logged_points(&recording, "frames3d", 3);
    let (_, last) = frames.last().expect("logged positions");
    assert_eq!(last.len(), 300);
    assert!(last
        .iter()
        .all(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() <= 1.0 + 1e-6));
    // The slab figures draw red and blue particles, four snapshot times for ball case 2.
    let case2 = std::fs::read_to_string(out.join("ball-case2.svg")).unwrap();
    assert!(case2.contains("#d62728") && case2.contains("#1f77b4"));
    assert_eq!(case2.matches("in the slab").count(), 4);

    let v = observations(&out);
    let get = |name: &str| *v.get(name).unwrap_or_else(|| panic!("no {name} in {v:?}"));
    // No mixing in the balls and the pipes: other-colour neighbours far below a random mix's.
    for name in ["ball-case1", "ball-case2", "pipe", "pipe-bump", "pipe-cup"] {
        let end = get(&format!("{name}.other_colour_neighbours.end"));
        let random = get(&format!("{name}.other_colour_neighbours.random"));
        assert!(end < 0.4 * random, "{name}: {end} vs random {random}");
    }
    // The shell theorem: the charges go to the sphere (71 % and 62 % of 300 by t = 225
    // measured), and the outer shell is far denser than the middle.
    for name in ["ball-case1", "ball-case2"] {
        assert!(get(&format!("{name}.on_boundary_fraction")) > 0.5, "{name}");
        assert!(
            get(&format!("{name}.density.outer")) > 4.0 * get(&format!("{name}.density.inner")),
            "{name}"
        );
    }
    // The dumbbell's energy decays more slowly than the ball's from the same start.
    for k in 0..2 {
        assert!(
            get(&format!("dumbbell-revolution.energy.{k}"))
                > get(&format!("ball-case2.energy.{k}"))
        );
    }
    // The pipes carry particles past their obstacles; the cup holds some on its front.
    for name in ["pipe", "pipe-bump", "pipe-cup"] {
        assert!(get(&format!("{name}.passed")) > 100.0, "{name}");
        assert!(get(&format!("{name}.flux")) > 0.0, "{name}");
    }
    assert!(get("pipe-cup.stuck") >= 1.0);
    // Prop. 3.2 and 2.5 in space: E never rose, and particles leave the wall at small angles
    // (0.64° and 0.33° the largest measured); nothing leaves the sphere.
    for name in RECORDED_IN_SPACE {
        assert_eq!(get(&format!("{name}.energy_rises")), 0.0, "{name}");
        if let Some(largest) = v.get(&format!("{name}.detach_angle_largest")) {
            assert!(*largest < 5.0, "{name}: {largest}°");
        }
    }
    for name in ["ball-case1", "ball-case2"] {
        assert_eq!(get(&format!("{name}.detach_events")), 0.0, "{name}");
    }
}
