//! The noise through the binary: `[noise]`, species temperatures, `--temperature`, the
//! stochastic integrators, `--ensemble` and what the recording shows of them; the errors.

use crate::common::*;
use std::path::Path;

/// The unit disk with `species` (TOML) whose `strength` matrix is given, and `extra` sections.
fn disk_of(strength: &str, species: &str, extra: &str) -> String {
    format!(
        r#"
name = "free-disk"
description = "free particles in the unit disk"
[run]
dt = 0.01
t_end = 3.0
seed = 1
log_every = 50
[interaction]
law = "riesz"
s = 1.0
strength = {strength}
[[boundary]]
shape = "circle"
center = [0.0, 0.0]
radius = 1.0
{species}
{extra}
"#
    )
}

/// The unit disk of `n` free particles (one species of strength 0) from a grid in the middle,
/// with `extra` TOML sections.
fn free_disk(n: usize, extra: &str) -> String {
    let species = format!(
        r#"
[[species]]
name = "free"
count = {n}
initial = {{ kind = "grid", min = [-0.3, -0.3], max = [0.3, 0.3] }}
"#
    );
    disk_of("[[0.0]]", &species, extra)
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

fn saved(dir: &Path, args: &[&str]) -> (String, serde_json::Value) {
    let path = dir.join("run.rrd");
    let mut all = args.to_vec();
    all.extend(["--quiet", "--force", "--save", path.to_str().unwrap()]);
    let out = confine_ok(&all, dir);
    assert_verifies(&path);
    (out, read_recording(&path))
}

/// `--ensemble 8` of free diffusion from a small square: the density profile integrates to 1
/// at every logged step and ends flat at 1/π, every realisation starts from X° (so the band of
/// E is zero at step 0), the mirror leaves nobody on ∂Ω and projection does.
#[test]
fn an_ensemble_records_the_density_the_wall_fraction_and_the_mean_energy() {
    let dir = scratch("noise-ensemble");
    let scene = write(
        &dir,
        "free.toml",
        &free_disk(100, "[noise]\ntemperature = 0.5"),
    );
    let (out, recording) = saved(&dir, &["--scene", &scene, "--ensemble", "8"]);
    assert!(out.contains("ensemble of 8 realisations at t = 3"), "{out}");
    assert!(out.contains("s wall for 8 realisations"), "{out}");
    let bars = recording["bars"]["/ensemble/density"].as_array().unwrap();
    assert_eq!(bars.len(), 300 / 50 + 1);
    // Rings of width 1/40 about the centre: Σ density × ring area = the fraction inside (to the
    // 1e-4 chords of the drawn wall, from which the profile takes its radius).
    let ring = |k: usize| {
        std::f64::consts::PI * (((k + 1) as f64 / 40.0).powi(2) - (k as f64 / 40.0).powi(2))
    };
    for bar in bars {
        let density: Vec<f64> = bar[1]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let mass: f64 = density.iter().enumerate().map(|(k, d)| d * ring(k)).sum();
        assert!((mass - 1.0).abs() < 1e-3, "mass {mass}");
    }
    // At t = 3 (5 relaxation times) the density is 1/π: within 30 % in the outer half, whose
    // rings hold 20 to 40 particles each of the 800.
    let last: Vec<f64> = bars.last().unwrap()[1]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let outer: f64 =
        (20..40).map(|k| last[k] * ring(k)).sum::<f64>() / (20..40).map(ring).sum::<f64>();
    assert!(
        (outer * std::f64::consts::PI - 1.0).abs() < 0.3,
        "outer density {outer}"
    );
    let mean = series(&recording, "/ensemble/energy/mean");
    let (low, high) = (
        series(&recording, "/ensemble/energy/low"),
        series(&recording, "/ensemble/energy/high"),
    );
    assert_eq!(mean.len(), bars.len());
    assert_eq!(low[0].1, high[0].1);
    assert!(mean
        .iter()
        .zip(&low)
        .zip(&high)
        .all(|((m, l), h)| l.1 <= m.1 && m.1 <= h.1));
    assert_eq!(
        series(&recording, "/ensemble/wall_fraction/high")
            .iter()
            .map(|s| s.1)
            .fold(0.0, f64::max),
        0.0
    );
    // The wall layer (one ring, 1/40 wide) holds its area's share 1 − (39/40)² = 0.0494 of a
    // uniform density, within the 8 realisations' band and some of the mixing left.
    let layer = series(&recording, "/ensemble/layer_fraction/mean");
    let spread = series(&recording, "/ensemble/layer_fraction/high");
    let end = layer.last().unwrap().1;
    let band = spread.last().unwrap().1 - end;
    assert!(
        (end - 0.0494).abs() < band + 0.01,
        "layer fraction {end} ± {band}"
    );
    assert!(out.contains("within 0.025 of it"), "{out}");
    let (_, projected) = saved(
        &dir,
        &[
            "--scene",
            &scene,
            "--ensemble",
            "4",
            "--integrator",
            "em-projected",
        ],
    );
    let on_wall = series(&projected, "/ensemble/wall_fraction/mean");
    assert!(on_wall.iter().skip(1).all(|s| s.1 > 0.0), "{on_wall:?}");
}

/// `--temperature` on a scene with a drive into the wall: events are counted per step, listed
/// only for the tracked particle, and the log says why; the summary names the method and says
/// the energy alarm is off.
#[test]
fn with_noise_the_event_log_lists_only_the_tracked_particles() {
    let dir = scratch("noise-events");
    let scene = write(
        &dir,
        "driven.toml",
        &free_disk(
            100,
            "[drive]\nforce = [1.0, 0.0]\nnormalisation = \"per-particle\"",
        ),
    );
    let (out, recording) = saved(
        &dir,
        &[
            "--scene",
            &scene,
            "--temperature",
            "0.01",
            "--integrator",
            "em-projected",
            "--track",
            "7",
        ],
    );
    assert!(
        out.contains("em-projected steps") && out.contains("no energy alarm with noise"),
        "{out}"
    );
    let lines = recording_lines(&recording);
    assert!(lines[0].contains("noise at T = 0.01"), "{}", lines[0]);
    // With noise a particle leaves the wall at any angle: no warning about it.
    assert!(
        !lines.iter().any(|l| l.contains("not tangential")),
        "{lines:?}"
    );
    let listed: Vec<&String> = lines
        .iter()
        .filter(|l| l.contains("attached to ∂Ω"))
        .collect();
    assert!(
        !listed.is_empty() && listed.iter().all(|l| l.contains("particle 7 ")),
        "{listed:?}"
    );
    let attached: f64 = series(&recording, "/contacts/attached")
        .iter()
        .map(|s| s.1)
        .sum();
    assert!(attached > 10.0 * listed.len() as f64, "{attached} counted");
}

/// `[[species]]` temperatures: the cold species, which feels no force, does not move; the hot
/// one does; `--temperature` overrides both.
#[test]
fn each_species_has_its_own_temperature() {
    let dir = scratch("noise-species");
    let text = disk_of(
        "[[0.0, 0.0], [0.0, 0.0]]",
        r#"
[[species]]
name = "hot"
count = 20
initial = { kind = "grid", min = [-0.3, -0.3], max = [0.3, 0.0] }
[[species]]
name = "cold"
count = 20
temperature = 0.0
initial = { kind = "grid", min = [-0.3, 0.1], max = [0.3, 0.4] }
"#,
        "[noise]\ntemperature = 0.2",
    );
    let scene = write(&dir, "species.toml", &text);
    for (args, cold_moves) in [(vec![], false), (vec!["--temperature", "0.2"], true)] {
        let mut all = vec!["--scene", scene.as_str()];
        all.extend(args);
        let (_, recording) = saved(&dir, &all);
        let frames = frames(&recording);
        let (first, last) = (&frames[0].1, &frames.last().unwrap().1);
        let moved = |range: std::ops::Range<usize>| range.filter(|&i| first[i] != last[i]).count();
        assert_eq!(moved(0..20), 20);
        assert_eq!(moved(20..40), if cold_moves { 20 } else { 0 });
    }
}

#[test]
fn noise_with_a_deterministic_method_or_a_bad_ensemble_is_refused_with_one_message() {
    let dir = scratch("noise-errors");
    let scene = write(&dir, "free.toml", &free_disk(20, ""));
    for (args, expected) in [
        (vec!["--temperature", "0.1", "--integrator", "rk4"], "choose a method for the dynamics with noise: em-projected, em-symmetrized, em-half-space"),
        (vec!["--temperature=-1"], "a temperature is a finite number ≥ 0"),
        (vec!["--ensemble", "4"], "has no noise, so every realisation would be the same run"),
        (vec!["--temperature", "0.1", "--ensemble", "1"], "an ensemble has 2 to 1000 realisations"),
        (vec!["--temperature", "0.1", "--ensemble", "4", "--compare", "dt=0.01,0.02"], "--ensemble and --compare"),
        (vec!["--temperature", "1e32", "--dt", "1"], "farther than Ω is wide (2); the steps cannot resolve the walls"),
    ] {
        let mut all = vec!["--scene", scene.as_str(), "--save", "x.rrd"];
        all.extend(args.iter().copied());
        let output = confine(&all, &dir);
        assert!(!output.status.success(), "{args:?} ran");
        let said = text(&output);
        assert!(said.contains(expected), "{args:?}: {said}");
        assert_eq!(said.lines().filter(|l| l.starts_with("error")).count(), 1, "{said}");
        assert!(!dir.join("x.rrd").exists());
    }
    let bad = write(
        &dir,
        "bad.toml",
        &free_disk(20, "[noise]\ntemperature = nan"),
    );
    let said = text(&confine(&["--scene", &bad], &dir));
    assert!(said.contains("noise.temperature: is NaN"), "{said}");
}

/// The README's ensemble command prints what the README says it does.
#[test]
fn the_readme_ensemble_prints_what_the_readme_quotes() {
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let section = readme
        .split("## Noise: what the walls do to the statistics")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("the README has the section");
    let command = section
        .split("```sh\n")
        .nth(1)
        .and_then(|b| b.lines().next())
        .expect("a sh block");
    let dir = scratch("noise-readme");
    let args: Vec<&str> = command
        .strip_prefix("cargo run --release -- ")
        .expect("a cargo run command")
        .split_whitespace()
        .chain(["--quiet"])
        .collect();
    let out = confine_ok(&args, &dir);
    let quoted = section
        .split("ends with `")
        .nth(1)
        .and_then(|q| q.split('`').next())
        .expect("the quoted summary")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    assert!(out.contains(&quoted), "{quoted:?} not in {out}");
    assert_verifies(&dir.join("ensemble.rrd"));
}

/// `--compare` over the stochastic integrators at one temperature: a run each, every one saying
/// that the energy alarm is off, and a deterministic variant refused.
#[test]
fn compare_runs_the_stochastic_integrators_side_by_side() {
    let dir = scratch("noise-compare");
    let scene = write(
        &dir,
        "free.toml",
        &free_disk(40, "[noise]\ntemperature = 0.1"),
    );
    let (out, recording) = saved(
        &dir,
        &[
            "--scene",
            &scene,
            "--compare",
            "integrator=em-projected,em-symmetrized,em-half-space",
        ],
    );
    for name in ["em-projected", "em-symmetrized", "em-half-space"] {
        let line = out
            .lines()
            .find(|l| l.contains(&format!("integrator={name}:")))
            .unwrap_or_else(|| panic!("no run of {name} in {out}"));
        assert!(line.contains("no energy alarm with noise"), "{line}");
        assert_eq!(
            timed_series(&recording, &format!("/compare/integrator_{name}")).len(),
            301
        );
    }
    let refused = confine(
        &[
            "--scene",
            &scene,
            "--compare",
            "integrator=em-projected,rk4",
            "--save",
            "y.rrd",
        ],
        &dir,
    );
    assert!(!refused.status.success());
    assert!(
        text(&refused).contains("choose a method for the dynamics with noise"),
        "{}",
        text(&refused)
    );
}

/// A Ctrl-C during an ensemble keeps the first realisation's recording complete up to there and
/// records no statistics, which would pass for those of all K.
#[test]
fn an_interrupted_ensemble_records_no_statistics() {
    let dir = scratch("noise-interrupted");
    let scene = write(
        &dir,
        "free.toml",
        &free_disk(100, "[noise]\ntemperature = 0.5"),
    );
    let save = dir.join("int.rrd");
    let args: Vec<String> = [
        "--scene",
        &scene,
        "--ensemble",
        "8",
        "--t-end",
        "1000",
        "--dt",
        "0.001",
        "--max-steps",
        "1000000000",
        "--log-every",
        "10",
        "--quiet",
        "--save",
        save.to_str().unwrap(),
    ]
    .iter()
    .map(|a| a.to_string())
    .collect();
    let (run, _lines) = spawn_confine(&args, &dir);
    wait_for_growth(&dir.join("int.rrd.partial"), 50_000);
    let status = std::process::Command::new("kill")
        .args(["-INT", &run.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let output = run.wait_with_output().unwrap();
    assert_eq!(output.status.code(), Some(130), "{}", text(&output));
    assert!(
        text(&output).contains("interrupted before all 8 realisations reached t_end = 1000: the ensemble's statistics are not recorded"),
        "{}",
        text(&output)
    );
    assert_verifies(&save);
    let recording = read_recording(&save);
    assert!(recording["bars"].get("/ensemble/density").is_none());
    assert!(!frames(&recording).is_empty());
}

/// With noise a close pair can throw a particle across the channel in one step; the run says
/// so in the event log and on the terminal (the channel at T = 0.05 and Δt = 0.5: step 6 throws
/// a particle 93 units).
#[test]
fn a_particle_thrown_by_a_close_pair_is_reported() {
    let dir = scratch("noise-thrown");
    let path = dir.join("c.rrd");
    let out = confine_ok(
        &[
            "--scene",
            "channel",
            "--n",
            "60",
            "--t-end",
            "5",
            "--dt",
            "0.5",
            "--temperature",
            "0.05",
            "--integrator",
            "em-projected",
            "--quiet",
            "--save",
            path.to_str().unwrap(),
        ],
        &dir,
    );
    let warned = "in the last step, more than 10 noise lengths √(2TΔt) = 2.236e-1";
    assert!(
        out.contains(&format!(
            "warning: step 6: a particle moved 9.267e1 {warned}"
        )),
        "{out}"
    );
    let lines = recording_lines(&read_recording(&path));
    assert!(lines.iter().any(|l| l.contains(warned)), "{lines:?}");
}

/// The event log's lines as text.
fn recording_lines(recording: &serde_json::Value) -> Vec<String> {
    recording["texts"]["/events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.to_string())
        .collect()
}

/// Close pairs that throw particles in the other realisations of an ensemble are reported too:
/// with seed 1 the first realisation of this channel is clean, and others are not.
#[test]
fn particles_thrown_in_the_other_realisations_are_reported() {
    let dir = scratch("noise-thrown-ensemble");
    let path = dir.join("w.rrd");
    let out = confine_ok(
        &[
            "--scene",
            "channel",
            "--n",
            "900",
            "--t-end",
            "20",
            "--dt",
            "0.1",
            "--temperature",
            "5e-5",
            "--seed",
            "1",
            "--ensemble",
            "16",
            "--quiet",
            "--save",
            path.to_str().unwrap(),
        ],
        &dir,
    );
    assert!(
        !out.contains("a particle moved"),
        "the first realisation warned: {out}"
    );
    let said = out
        .split("warning: in ")
        .nth(1)
        .unwrap_or_else(|| panic!("no ensemble warning in {out}"));
    let warned: usize = said.split(' ').next().unwrap().parse().unwrap();
    assert!((1..16).contains(&warned), "{said}");
    assert!(said.starts_with(&format!(
        "{warned} of the 16 realisations a close pair threw a particle"
    )));
    let lines = recording_lines(&read_recording(&path));
    assert!(
        lines
            .iter()
            .any(|l| l.contains(&format!("ensemble: in {warned} of the 16"))),
        "{lines:?}"
    );
}
