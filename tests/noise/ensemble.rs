//! `run_ensemble`: its first realisation is the single run, its statistics are those of its
//! realisations, and a failure stops every realisation with the error that caused it.

use confine::physics::observer::{Frame, Observer, ObserverError};
use confine::physics::simulation::{self, run_ensemble, SimError};
use confine::physics::{Positions, Setup};
use confine::scene::{catalog, Overrides};
use std::sync::atomic::AtomicBool;

fn noisy_case1(realisation: u64) -> Setup {
    let mut setup = catalog::load("circle-case1")
        .unwrap()
        .into_scene(&Overrides {
            n: Some(100),
            t_end: Some(10.0),
            temperature: Some(1e-3),
            log_every: Some(4),
            ..Default::default()
        })
        .unwrap()
        .setup;
    setup.noise = setup.noise.realisation(realisation);
    setup
}

/// The positions at every logged step.
#[derive(Default)]
struct Logged(Vec<Positions>);

impl Observer for &mut Logged {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        if let Some(pos) = frame.positions {
            self.0.push(pos.clone());
        }
        Ok(())
    }
}

#[test]
fn the_first_realisation_is_the_single_run_and_the_statistics_are_its_realisations() {
    let mut alone = Logged::default();
    simulation::run(&noisy_case1(0), &mut alone).unwrap();
    let mut first = Logged::default();
    let (summary, statistics) = run_ensemble(
        &noisy_case1(0),
        6,
        &mut first,
        &AtomicBool::new(false),
        &|_| {},
    )
    .unwrap();
    let statistics = statistics.expect("a run to its end has statistics");
    assert!(
        alone.0 == first.0,
        "the first realisation differs from the run"
    );
    assert_eq!(summary.steps, 20);
    assert_eq!(statistics.realisations, 6);
    assert_eq!(statistics.frames.len(), 20 / 4 + 1);
    // The mean E over the realisations, each run on its own.
    let energies: Vec<f64> = (0..6)
        .map(|r| simulation::run(&noisy_case1(r), ()).unwrap().final_energy)
        .collect();
    let last = statistics.frames.last().unwrap();
    let mean = energies.iter().sum::<f64>() / 6.0;
    assert!(
        (last.energy.mean - mean).abs() < 1e-15 * mean,
        "{} vs {mean}",
        last.energy.mean
    );
    assert!(last.energy.half_width > 0.0);
    // At t = 0 every realisation is at X°.
    assert_eq!(statistics.frames[0].energy.half_width, 0.0);
    assert!(
        energies.windows(2).all(|w| w[0] != w[1]),
        "realisations alike: {energies:?}"
    );
}

/// An observer that fails at step 3, as a recording whose disk filled up would.
struct FailsAtStep3;

#[derive(Debug, thiserror::Error)]
#[error("the disk is full")]
struct DiskFull;

impl Observer for FailsAtStep3 {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        if frame.step == 3 {
            Err(Box::new(DiskFull))
        } else {
            Ok(())
        }
    }
}

#[test]
fn a_failing_realisation_stops_the_ensemble_with_its_own_error() {
    let mut setup = noisy_case1(0);
    setup.run.t_end = 1e5;
    setup.run.max_steps = u64::MAX;
    match run_ensemble(&setup, 8, FailsAtStep3, &AtomicBool::new(false), &|_| {}) {
        Err(SimError::Observer { step: 3, source }) => assert!(source.is::<DiskFull>()),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_stopped_ensemble_has_no_statistics() {
    let stop = AtomicBool::new(true);
    let (summary, statistics) = run_ensemble(&noisy_case1(0), 4, (), &stop, &|_| {}).unwrap();
    assert!(summary.interrupted);
    assert!(statistics.is_none());
}

#[test]
fn a_stop_after_the_first_realisation_leaves_no_statistics_and_says_how_many_ended() {
    let stop = AtomicBool::new(false);
    let counts = std::sync::Mutex::new(Vec::new());
    let ended = |count: usize| {
        counts.lock().unwrap().push(count);
        // As a Ctrl-C right after the first realisation would.
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
    };
    let (summary, statistics) = run_ensemble(&noisy_case1(0), 5, (), &stop, &ended).unwrap();
    assert!(!summary.interrupted, "the first realisation ran to its end");
    assert!(statistics.is_none());
    let mut counts = counts.into_inner().unwrap();
    counts.sort();
    assert_eq!(counts, [1, 2, 3, 4, 5]);
}

/// How wide Ω is, for the refusal of steps the walls cannot resolve: the disk 2, the channel
/// its height 1.2 (to the 0.16 of the sampling grid), a half-plane no width at all.
#[test]
fn the_width_of_a_domain_is_its_widest_gap() {
    use crate::noise::{catalogue_domain, half_plane, unit_disk};
    assert!((unit_disk().width().unwrap() - 2.0).abs() < 0.05);
    let channel = catalogue_domain("channel").width().unwrap();
    assert!((1.0..=1.2 + 1e-12).contains(&channel), "{channel}");
    assert_eq!(half_plane().width(), None);
}

/// A channel's profile runs across its walls, whichever way they run: tilted by 0.1, its
/// range is the perpendicular gap 1.2/√1.01, and a point of the floor is in the first bin.
#[test]
fn a_tilted_channel_is_profiled_across_its_walls() {
    use confine::physics::simulation::Profile;
    use confine::physics::Vec2;
    let tilted = crate::noise::domain_of(
        r#"
[[boundary]]
shape = "path"
role = "wall"
interior = "left"
ends = "infinite"
start = [-5.0, -0.5]
edges = [{ line_to = [10.0, 1.0] }]
[[boundary]]
shape = "path"
role = "wall"
interior = "left"
ends = "infinite"
start = [10.0, 2.2]
edges = [{ line_to = [-5.0, 0.7] }]
"#,
    );
    let Profile::Across { normal, low, high } = Profile::of(&tilted) else {
        panic!("an unbounded domain is profiled across");
    };
    let expected = Vec2::new(-0.1, 1.0).normalize();
    assert!((normal - expected).norm() < 1e-12, "{normal}");
    assert!(
        (high - low - 1.2 / 1.01f64.sqrt()).abs() < 1e-9,
        "{low} {high}"
    );
    let profile = Profile::of(&tilted);
    assert_eq!(profile.bin(Vec2::new(20.0, 2.0 + 1e-6)), Some(0));
    assert_eq!(profile.bin(Vec2::new(20.0, 3.2 - 1e-6)), Some(39));
}
