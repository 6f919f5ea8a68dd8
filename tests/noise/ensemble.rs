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
    let (summary, statistics) =
        run_ensemble(&noisy_case1(0), 6, &mut first, &AtomicBool::new(false)).unwrap();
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
    match run_ensemble(&setup, 8, FailsAtStep3, &AtomicBool::new(false)) {
        Err(SimError::Observer { step: 3, source }) => assert!(source.is::<DiskFull>()),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_stopped_ensemble_has_no_statistics() {
    let stop = AtomicBool::new(true);
    let (summary, statistics) = run_ensemble(&noisy_case1(0), 4, (), &stop).unwrap();
    assert!(summary.interrupted);
    assert!(statistics.is_none());
}
