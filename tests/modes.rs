//! The run modes through the binary: every `--integrator` keeps the particles in Ω (the penalty
//! method within its O(1/k) layer) and the energy falling, every `--forces` sums the pairs to
//! the direct sum's result within the tree's accuracy, `--theta` orders that accuracy, `cells`
//! is only for short-range laws; `--compare`, `confine bench` and the recorded positions against
//! the library's own run are in `modes/runs.rs`.

mod roofline;
mod runs;

use crate::common::*;
use confine::physics::geometry::{BoundaryQuery, Domain};
use confine::physics::pairs::tree::{DEFAULT_THETA, ENERGY_ERROR_AT_DEFAULT_THETA};
use confine::physics::pairs::AUTO_TREE_FROM;
use confine::physics::{Forces, Positions, Vec2};
use confine::scene::catalog;
use confine::scene::{Overrides, Scene};
use std::path::Path;

/// The rms force error of the tree code at the default θ on every distribution tested (README,
/// `--help`, src/physics/pairs/tree/params.rs).
const TREE_FORCE_ERROR: f64 = 7.9e-5;

/// Far enough outside Ω to be a real escape: positions are recorded in f32, whose rounding at
/// |x| ≤ 10 is below 1e-6.
const F32_SLACK: f64 = 1e-6;

fn scene(name: &str, overrides: &Overrides) -> Scene {
    catalog::load(name).unwrap().into_scene(overrides).unwrap()
}

/// The scene's Ω, as the library builds it.
fn domain(name: &str) -> Domain {
    scene(name, &Overrides::default()).setup.domain
}

/// Runs the binary with `args` and `--quiet --save FILE`, checks that the recording verifies and
/// returns what it printed and what the recording holds.
fn saved_run(dir: &Path, file: &str, args: &[&str]) -> (String, serde_json::Value) {
    let path = dir.join(file);
    let mut all = args.to_vec();
    all.extend(["--quiet", "--save", path.to_str().unwrap()]);
    let out = confine_ok(&all, dir);
    assert_verifies(&path);
    (out, read_recording(&path))
}

/// The largest signed distance to ∂Ω of any recorded position (positive: outside).
fn worst_escape(recording: &serde_json::Value, domain: &Domain) -> f64 {
    frames(recording)
        .iter()
        .flat_map(|(_, points)| points.iter())
        .map(|p| domain.signed_distance(Vec2::new(p[0], p[1])))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The number just before `marker` in `text`, e.g. the steps in "234 adaptive steps".
fn number_before(text: &str, marker: &str) -> u64 {
    text.find(marker)
        .and_then(|at| text[..at].split_whitespace().last())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no number before {marker:?} in: {text}"))
}

/// Steps in which E rose by more than round-off.
fn rises(energy: &[(u64, f64)]) -> Vec<u64> {
    energy
        .windows(2)
        .filter(|w| w[1].1 > w[0].1 + 1e-12 * w[0].1.abs())
        .map(|w| w[1].0)
        .collect()
}

/// A small disk run and an open channel run, at the scene's Δt = 0.5 to t = 10.
const SMALL: [(&str, &[&str]); 2] = [
    (
        "circle-case1",
        &["--scene", "circle-case1", "--n", "60", "--t-end", "10"],
    ),
    (
        "channel",
        &["--scene", "channel", "--n", "60", "--t-end", "10"],
    ),
];

#[test]
fn every_projecting_integrator_records_a_verifying_run_with_every_position_inside_the_domain() {
    let dir = scratch("modes-integrators");
    for (name, base) in SMALL {
        let domain = domain(name);
        for integrator in ["rk4", "euler", "adaptive", "event"] {
            let mut args = base.to_vec();
            args.extend(["--integrator", integrator, "--log-every", "2"]);
            let (out, recording) = saved_run(&dir, &format!("{name}-{integrator}.rrd"), &args);
            // The summary names the integrator and its steps: 20 of Δt = 0.5 to t = 10 for the
            // fixed-step ones, as many as it chose for the adaptive and event-driven ones.
            let steps = number_before(&out, &format!(" {integrator} steps"));
            if !["adaptive", "event"].contains(&integrator) {
                assert_eq!(steps, 20, "{name} {integrator}: {out}");
            }
            let energy = series(&recording, "/energy");
            assert_eq!(
                energy.iter().map(|e| e.0).collect::<Vec<_>>(),
                (0..=steps).collect::<Vec<_>>(),
                "{name} {integrator}"
            );
            let logged: Vec<u64> = frames(&recording).iter().map(|f| f.0).collect();
            let expected: Vec<u64> = (0..=steps).filter(|s| s % 2 == 0 || *s == steps).collect();
            assert_eq!(logged, expected, "{name} {integrator}");
            assert!(frames(&recording).iter().all(|f| f.1.len() == 60));
            let escape = worst_escape(&recording, &domain);
            assert!(
                escape <= F32_SLACK,
                "{name} {integrator}: a recorded particle is {escape:e} outside Ω"
            );
            // The wall is reached, so the bound above is the projection at work.
            if name == "circle-case1" {
                let on_wall = series(&recording, "/contacts/on_boundary");
                assert!(on_wall.last().unwrap().1 > 0.0, "{integrator}: {on_wall:?}");
            }
        }
    }
}

#[test]
fn rk4_euler_adaptive_and_event_never_raise_the_energy_at_a_step_that_resolves_the_closest_pair() {
    let dir = scratch("modes-energy");
    // At n = 60 the closest pair of circle-case1 asks for Δt ≤ 1.0e-2 (the start check's
    // advice); 0.01 resolves it.
    for integrator in ["rk4", "euler", "adaptive", "event"] {
        let (out, recording) = saved_run(
            &dir,
            &format!("{integrator}.rrd"),
            &[
                "--scene",
                "circle-case1",
                "--n",
                "60",
                "--dt",
                "0.01",
                "--t-end",
                "2",
                "--log-every",
                "50",
                "--integrator",
                integrator,
            ],
        );
        assert!(!out.contains("does not resolve"), "{integrator}: {out}");
        assert!(out.contains("E rose in no step"), "{integrator}: {out}");
        let energy = series(&recording, "/energy");
        assert_eq!(rises(&energy), Vec::<u64>::new(), "{integrator}");
        // A real descent, not a standstill.
        let (first, last) = (energy[0].1, energy.last().unwrap().1);
        assert!(
            last < first * (1.0 - 1e-3),
            "{integrator}: {first} → {last}"
        );
    }
}

#[test]
fn adaptive_and_event_choose_their_steps_and_they_add_up_to_t_end() {
    let dir = scratch("modes-adaptive");
    for ((name, base), integrator) in SMALL.iter().flat_map(|s| [(s, "adaptive"), (s, "event")]) {
        let mut args = base.to_vec();
        args.extend(["--integrator", integrator]);
        let (out, recording) = saved_run(&dir, &format!("{name}-{integrator}.rrd"), &args);
        let steps = number_before(&out, &format!(" {integrator} steps"));
        let dt = series(&recording, "/diagnostics/dt");
        assert_eq!(dt.len() as u64, steps + 1, "{name}");
        // Step 0 has taken no step; every other one a positive Δt (growing past the first 0.5
        // where the flow allows), not all the same.
        assert_eq!(dt[0].1, 0.0, "{name}");
        let taken: Vec<f64> = dt[1..].iter().map(|d| d.1).collect();
        assert!(
            taken.iter().all(|&d| d > 0.0 && d <= 10.0),
            "{name}: {taken:?}"
        );
        let (smallest, largest) = taken.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
        assert!(largest > smallest * 1.01, "{name}: one Δt {smallest}");
        let total: f64 = taken.iter().sum();
        assert!(
            (total - 10.0).abs() < 1e-9,
            "{name}: the steps add up to {total}"
        );
        // The adaptive method rejects the steps that would raise E; the event-driven one
        // follows the exact flow, which never does, to its tolerance.
        assert_eq!(
            rises(&series(&recording, "/energy")),
            Vec::<u64>::new(),
            "{integrator}"
        );
    }
}

/// The largest outward push F_i·ν(x_i) (ν the outward normal at the wall point nearest x_i) over
/// the recorded states, by the library's own energy of the run.
fn largest_push(scene: &Scene, recording: &serde_json::Value) -> f64 {
    let mut force = Forces::zeros(scene.setup.run.n);
    let mut largest = 0.0f64;
    for (_, points) in frames(recording) {
        let points: Vec<Vec2> = points.iter().map(|p| Vec2::new(p[0], p[1])).collect();
        scene
            .setup
            .energy
            .evaluate(0.0, &Positions::new(&points), &mut force, false);
        for (p, f) in points.iter().zip(force.iter()) {
            largest = largest.max(f.dot(&scene.setup.domain.nearest(*p).normal));
        }
    }
    largest
}

/// The penalty method replaces the projection by the wall force −k d∇d: a particle pushed out by
/// F·ν settles at the depth d = F·ν/k where the wall force balances it (the Strang splitting's
/// relaxation e^(−kΔt/2) per half step gives at most Δt/(2 sinh(kΔt/2)) ≤ 1/k per unit push).
/// So every recorded position is at most max F·ν/k outside Ω (10% for the forces between the
/// recorded states), and the layer thins like 1/k.
#[test]
fn penalty_particles_stay_within_the_force_over_k_of_the_domain() {
    let dir = scratch("modes-penalty");
    let domain = domain("circle-case1");
    let mut escapes = Vec::new();
    for k in [2.0, 20.0] {
        let args = [
            "--scene",
            "circle-case1",
            "--n",
            "60",
            "--dt",
            "0.05",
            "--t-end",
            "10",
            "--log-every",
            "1",
            "--integrator",
            "penalty",
            "--penalty-k",
            &k.to_string(),
        ];
        let (out, recording) = saved_run(&dir, &format!("k{k}.rrd"), &args);
        assert!(out.contains("200 penalty steps"), "{out}");
        let run = scene(
            "circle-case1",
            &Overrides {
                n: Some(60),
                ..Default::default()
            },
        );
        let bound = largest_push(&run, &recording) / k;
        let escape = worst_escape(&recording, &domain);
        assert!(
            escape <= 1.1 * bound + F32_SLACK,
            "k = {k}: {escape:e} outside Ω, more than max F·ν/k = {bound:e}"
        );
        eprintln!("penalty k = {k}: {escape:.2e} outside Ω, max F·ν/k = {bound:.2e}");
        escapes.push(escape);
    }
    // The bound is not vacuous: at k = 2 the particles do leave Ω, and ten times the stiffness
    // leaves a layer at least five times thinner.
    assert!(escapes[0] > 100.0 * F32_SLACK, "{escapes:?}");
    assert!(escapes[1] < escapes[0] / 5.0, "{escapes:?}");
}

/// The energy series of circle-case1 at n = 3000 to t = 10 with `forces` (and more arguments).
fn energies(dir: &Path, label: &str, forces: &[&str]) -> Vec<(u64, f64)> {
    let mut args = vec!["--scene", "circle-case1", "--n", "3000", "--t-end", "10"];
    args.extend(forces);
    args.extend(["--log-every", "20"]);
    series(&saved_run(dir, &format!("{label}.rrd"), &args).1, "/energy")
}

/// The largest difference between two energy series of one run, step by step.
fn largest_gap(a: &[(u64, f64)], b: &[(u64, f64)]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            assert_eq!(x.0, y.0);
            (x.1 - y.1).abs()
        })
        .fold(0.0, f64::max)
}

/// The tree code changes E(X) by its energy error (≤ 5e-6 relative at the default θ) and the
/// trajectory by its force error ε (rms, relative: ≤ 7.9e-5): to first order the flow's energy
/// then differs by ∫ F·δF dt ≤ ε ∫ |F|² dt = ε (E₀ − E), its own descent (Cauchy–Schwarz). So
/// step k of the tree's run is within 5e-6 E_k + 2ε (E₀ − E_k) of the direct run (a factor 2 for
/// the second-order terms). A smaller θ agrees more closely, a larger one less; `auto` is the
/// direct sum below 20 000 particles.
#[test]
fn tree_and_auto_forces_give_the_direct_energies_to_the_tree_accuracy_ordered_by_theta() {
    let dir = scratch("modes-forces");
    let direct = energies(&dir, "direct", &["--forces", "direct"]);
    let tree = energies(&dir, "tree", &["--forces", "tree"]);
    let e0 = direct[0].1;
    for ((step, d), (_, t)) in direct.iter().zip(&tree) {
        let allowed = ENERGY_ERROR_AT_DEFAULT_THETA * d + 2.0 * TREE_FORCE_ERROR * (e0 - d);
        assert!(
            (t - d).abs() <= allowed,
            "step {step}: tree {t} vs direct {d}, more than {allowed:e} apart"
        );
    }
    // The default θ is the one --help names; naming it changes nothing.
    let named = energies(
        &dir,
        "tree-named",
        &["--forces", "tree", "--theta", &DEFAULT_THETA.to_string()],
    );
    assert_eq!(named, tree);
    let fine = energies(&dir, "fine", &["--forces", "tree", "--theta", "0.2"]);
    let coarse = energies(&dir, "coarse", &["--forces", "tree", "--theta", "0.9"]);
    let gaps = [
        largest_gap(&fine, &direct),
        largest_gap(&tree, &direct),
        largest_gap(&coarse, &direct),
    ];
    eprintln!(
        "largest energy gap to the direct sum at θ = 0.2, {DEFAULT_THETA}, 0.9: {:.2e} {:.2e} {:.2e}",
        gaps[0], gaps[1], gaps[2]
    );
    assert!(
        gaps[0] < gaps[1] && gaps[1] < gaps[2],
        "θ = 0.2, {DEFAULT_THETA}, 0.9: {gaps:?}"
    );
    assert!(gaps[2] > 0.0);
    // Below AUTO_TREE_FROM particles auto is the direct sum, to the bit.
    const { assert!(3000 < AUTO_TREE_FROM) };
    assert_eq!(energies(&dir, "auto", &["--forces", "auto"]), direct);
}

/// From AUTO_TREE_FROM particles on, `auto` is the tree code at its default θ, to the bit; one
/// particle fewer it is the direct sum. The tree's run says how often it built its tree: once,
/// with the four stages of the step and the last frame's evaluation on the kept one.
#[test]
fn auto_forces_switch_from_the_direct_sum_to_the_tree_at_its_threshold() {
    let dir = scratch("modes-auto");
    let run = |n: usize, forces: &str| {
        let n = n.to_string();
        let args = [
            "--scene",
            "disk-large",
            "--n",
            &n,
            "--t-end",
            "5",
            "--forces",
            forces,
        ];
        let (out, recording) = saved_run(&dir, &format!("{n}-{forces}.rrd"), &args);
        (out, series(&recording, "/energy"))
    };
    let (said, at) = run(AUTO_TREE_FROM, "auto");
    assert_eq!(at.len(), 2);
    assert!(
        said.contains("The tree code built its tree at 1 evaluation and refitted it at 4."),
        "{said}"
    );
    assert_eq!(at, run(AUTO_TREE_FROM, "tree").1);
    let (said, below) = run(AUTO_TREE_FROM - 1, "auto");
    assert!(!said.contains("tree"), "{said}");
    assert_eq!(below, run(AUTO_TREE_FROM - 1, "direct").1);
}

#[test]
fn an_opening_angle_outside_zero_to_one_or_without_the_tree_is_one_clear_error() {
    let dir = scratch("modes-theta");
    let tree = ["--scene", "circle-case1", "--n", "60", "--forces", "tree"];
    for (theta, shown) in [
        ("1", "got 1"),
        ("1.5", "got 1.5"),
        ("-0.1", "got -0.1"),
        ("NaN", "got NaN"),
    ] {
        let option = format!("--theta={theta}");
        let mut args = tree.to_vec();
        args.push(&option);
        refused(&dir, &args, &["theta", "[0, 1)", shown]);
    }
    refused(
        &dir,
        &[
            "--scene",
            "circle-case1",
            "--n",
            "60",
            "--forces",
            "direct",
            "--theta",
            "0.3",
        ],
        &["theta", "only applies to the tree code", "direct sum"],
    );
}

/// The shipped scenes all reach farther than the Gaussian core: the cell list is refused for
/// each with one error that says what to use instead.
#[test]
fn the_cell_list_is_refused_for_every_shipped_scene_whose_laws_reach_far() {
    let dir = scratch("modes-cells-refused");
    for (name, _) in catalog::BUILTIN {
        let interaction = &scene(name, &Overrides::default()).setup.energy.interaction;
        assert!(
            !interaction.is_short_range(),
            "{name} is short-range: test it below"
        );
        refused(
            &dir,
            &["--scene", name, "--forces", "cells"],
            &[
                "--forces",
                "cell list",
                "short-range",
                "\"tree\" or \"direct\"",
            ],
        );
    }
}

/// A scene of the Gaussian core, short-range: the cell list sums it to the direct sum's result
/// (it drops only pairs whose terms are below round-off), the particles stay in Ω, and the tree
/// code and θ are refused for it.
#[test]
fn the_cell_list_sums_a_short_range_law_like_the_direct_sum_and_the_tree_is_refused_for_it() {
    let dir = scratch("modes-cells");
    let text = DISK
        .replace(
            "[[boundary]]",
            "[interaction]\nlaw = \"gaussian\"\nsigma = 0.05\n[[boundary]]",
        )
        .replace("n = 20", "n = 300")
        .replace("separation = 0.05", "separation = 0.02");
    let path = dir.join("soft.toml");
    std::fs::write(&path, &text).unwrap();
    let soft = confine::scene::SceneFile::parse(&text, "soft")
        .unwrap()
        .into_scene(&Overrides::default())
        .unwrap();
    assert!(soft.setup.energy.interaction.is_short_range());
    let path = path.to_str().unwrap();
    let run = |forces: &str| {
        let args = ["--scene", path, "--forces", forces, "--t-end", "10"];
        let (_, recording) = saved_run(&dir, &format!("{forces}.rrd"), &args);
        let escape = worst_escape(&recording, &soft.setup.domain);
        assert!(escape <= F32_SLACK, "{forces}: {escape:e} outside Ω");
        series(&recording, "/energy")
    };
    let (cells, direct) = (run("cells"), run("direct"));
    assert_eq!(cells.len(), 21);
    for ((step, c), (_, d)) in cells.iter().zip(&direct) {
        assert!(
            (c - d).abs() <= 1e-12 * d.abs(),
            "step {step}: cells {c} vs direct {d}"
        );
    }
    refused(
        &dir,
        &["--scene", path, "--forces", "tree"],
        &["--forces", "short-range", "cells"],
    );
    refused(
        &dir,
        &["--scene", path, "--theta", "0.3"],
        &["theta", "only applies to the tree code", "cells"],
    );
}
