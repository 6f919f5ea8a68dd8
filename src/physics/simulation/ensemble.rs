//! Ensembles: K independent realisations of the noise on one setup (the same X°), run in
//! parallel, and their statistics over time at every logged step: the density profile, the
//! fraction of particles on ∂Ω and within a thin layer along it, and the mean energy, each with
//! its 95 % confidence band. A reflected diffusion spends no time on ∂Ω, so the fraction on it
//! tells a reflecting scheme from a sticky one (projection), and the layer's fraction is what
//! converges as Δt → 0.

use super::error::SimError;
use super::profile::{Profile, Profiled, PROFILE_BINS};
use super::run::run_until;
use crate::physics::observer::{Frame, Observer, ObserverError, Summary};
use crate::physics::setup::Setup;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Student's t quantile t(0.975, ν) for ν = 1 … 30 degrees of freedom.
const T95: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

/// The factor on the standard error of a mean of `count` values for its two-sided 95 %
/// confidence interval: Student's t with count − 1 degrees of freedom (a tabulated value up to
/// 30, beyond it the Cornish–Fisher expansion about the normal quantile, within 1e-4).
fn t95(count: usize) -> f64 {
    let dof = count.saturating_sub(1).max(1);
    if dof <= T95.len() {
        return T95[dof - 1];
    }
    let (z, nu): (f64, f64) = (1.959_964, dof as f64);
    z + (z.powi(3) + z) / (4.0 * nu)
        + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * nu * nu)
}

/// What one realisation shows at one logged step.
#[derive(Debug, Clone, PartialEq)]
struct Snapshot {
    step: u64,
    time: f64,
    counts: Vec<u32>,
    on_boundary: usize,
    in_layer: usize,
    energy: f64,
}

/// An observer that keeps a realisation's snapshots at its logged steps, and whether the run
/// warned after its start (with noise: a particle thrown by a close pair).
struct Collector<'a, W, const D: usize> {
    profile: Profile<D>,
    domain: &'a W,
    snapshots: Vec<Snapshot>,
    warned: bool,
}

/// What one realisation leaves for the statistics.
struct Kept {
    snapshots: Vec<Snapshot>,
    warned: bool,
}

impl<W: Profiled<D>, const D: usize> Observer<D> for Collector<'_, W, D> {
    fn frame(&mut self, frame: &Frame<'_, D>) -> Result<(), ObserverError> {
        self.warned |= frame.step > 0 && frame.warning.is_some();
        let Some(pos) = frame.positions else {
            return Ok(());
        };
        let mut counts = vec![0; PROFILE_BINS];
        for p in pos.iter() {
            if let Some(k) = self.profile.bin(p) {
                counts[k] += 1;
            }
        }
        let layer = self.profile.bin_width();
        let in_layer = pos
            .iter()
            .filter(|&p| self.domain.signed_distance(p) >= -layer)
            .count();
        self.snapshots.push(Snapshot {
            step: frame.step,
            time: frame.time,
            counts,
            on_boundary: frame.on_boundary,
            in_layer,
            energy: frame.energy,
        });
        Ok(())
    }
}

impl<const D: usize> EnsembleStatistics<D> {
    /// What the realisations that warned after their start have in common, if any did: with
    /// noise, a close pair threw a particle (the first realisation's own steps are in its event
    /// log).
    pub fn warning(&self) -> Option<String> {
        (self.warned > 0).then(|| {
            format!(
                "in {} of the {} realisations a close pair threw a particle farther than 10 noise lengths in some step (the first realisation's are listed step by step); a shorter Δt resolves it",
                self.warned, self.realisations
            )
        })
    }
}

/// An observer that stops its run once another realisation has failed.
struct Halt<'a>(&'a AtomicBool);

/// What [`Halt`] stops a run with.
#[derive(Debug, thiserror::Error)]
#[error("halted because another realisation of the ensemble stopped")]
struct Halted;

impl<const D: usize> Observer<D> for Halt<'_> {
    fn frame(&mut self, _frame: &Frame<'_, D>) -> Result<(), ObserverError> {
        if self.0.load(Ordering::Relaxed) {
            Err(Box::new(Halted))
        } else {
            Ok(())
        }
    }
}

/// The error to report of the realisations that failed: the first that failed on its own, not
/// one that [`Halt`] stopped after it.
fn cause(mut errors: Vec<SimError>) -> Option<SimError> {
    let first_own = errors.iter().position(|e| !is_halted(e)).unwrap_or(0);
    (!errors.is_empty()).then(|| errors.swap_remove(first_own))
}

/// Whether `error` is a run that [`Halt`] stopped.
fn is_halted(error: &SimError) -> bool {
    match error {
        SimError::InRealisation { source, .. } => is_halted(source),
        SimError::Observer { source, .. } => source.is::<Halted>(),
        _ => false,
    }
}

/// A mean over the realisations and the half-width of its 95 % confidence interval (Student's
/// t, from the sample variance).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The sample mean.
    pub mean: f64,
    /// t(0.975, K − 1) × its standard error.
    pub half_width: f64,
}

impl Estimate {
    /// From the deviations from the first value: equal values give a half-width of exactly 0,
    /// and values close together lose no digits to a large mean.
    fn of(values: impl Iterator<Item = f64> + Clone) -> Estimate {
        let origin = values.clone().next().unwrap_or(0.0);
        let count = values.clone().count() as f64;
        let shift = values.clone().map(|v| v - origin).sum::<f64>() / count;
        let variance = if count > 1.0 {
            values.map(|v| (v - origin - shift).powi(2)).sum::<f64>() / (count - 1.0)
        } else {
            0.0
        };
        Estimate {
            mean: origin + shift,
            half_width: t95(count as usize) * (variance / count).sqrt(),
        }
    }
}

/// The ensemble at one logged step.
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleFrame {
    /// The step.
    pub step: u64,
    /// Its time.
    pub time: f64,
    /// The density of each bin of the profile, averaged over the realisations and normalised
    /// so that it integrates to the fraction of particles inside the profile's range.
    pub density: Vec<f64>,
    /// The fraction of particles on ∂Ω.
    pub wall_fraction: Estimate,
    /// The fraction of particles within [`EnsembleStatistics::layer`] of ∂Ω.
    pub layer_fraction: Estimate,
    /// E.
    pub energy: Estimate,
    /// Realisations that reached this step (fewer than all only after an interruption).
    pub realisations: usize,
}

/// The statistics of an ensemble over time.
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleStatistics<const D: usize = 2> {
    /// How the density is binned.
    pub profile: Profile<D>,
    /// One entry per logged step.
    pub frames: Vec<EnsembleFrame>,
    /// Realisations run.
    pub realisations: usize,
    /// The width of the wall layer: one bin of the profile.
    pub layer: f64,
    /// Realisations whose run warned after its start (with noise: a close pair threw a
    /// particle, see the run loop).
    pub warned: usize,
}

/// Runs `realisations` realisations of the noise of `setup`: the first reported to `observer`,
/// then the others in parallel, telling `ended` how many have ended each time one does. Returns the first one's summary and the statistics of all of
/// them, none if the run was stopped before every realisation reached its end (the statistics
/// of a part would pass for those of all). A realisation that fails stops the ensemble with its
/// error.
pub fn run_ensemble<W: Profiled<D>, const D: usize>(
    setup: &Setup<W, D>,
    realisations: usize,
    observer: impl Observer<D>,
    stop: &AtomicBool,
    ended: &(dyn Fn(usize) + Sync),
) -> Result<(Summary, Option<EnsembleStatistics<D>>), SimError> {
    let profile = Profile::of(&setup.domain);
    let collector = || Collector {
        profile,
        domain: &setup.domain,
        snapshots: Vec::new(),
        warned: false,
    };
    let kept = |collector: Collector<W, D>| Kept {
        snapshots: collector.snapshots,
        warned: collector.warned,
    };
    let realisation = |r: usize| {
        let mut setup = setup.clone();
        setup.noise = setup.noise.realisation(r as u64);
        setup
    };
    // The first realisation runs alone, on this thread with the observer (a recording, a
    // progress bar, which need not be Send) and every core for its pair sums, so that a live
    // viewer watches it at the speed of a single run; then the others run in parallel. A
    // realisation that fails halts the others at their next step.
    let mut first = collector();
    let summary = run_until(&realisation(0), (observer, &mut first), stop)?;
    if summary.interrupted {
        return Ok((summary, None));
    }
    let first = kept(first);
    let done = AtomicUsize::new(1);
    ended(1);
    let halt = AtomicBool::new(false);
    let others: Vec<Result<Kept, SimError>> = (1..realisations)
        .into_par_iter()
        .map(|r| {
            let mut collecting = collector();
            let result = run_until(&realisation(r), (&mut collecting, Halt(&halt)), stop);
            if result.is_err() {
                halt.store(true, Ordering::Relaxed);
            }
            ended(done.fetch_add(1, Ordering::Relaxed) + 1);
            result
                .map(|_| kept(collecting))
                .map_err(|error| SimError::InRealisation {
                    realisation: r,
                    source: Box::new(error),
                })
        })
        .collect();
    // A realisation that failed on its own is the one to report, not the ones it halted.
    let mut all = Vec::with_capacity(realisations);
    all.push(first);
    let mut errors = Vec::new();
    for result in others {
        match result {
            Ok(snapshots) => all.push(snapshots),
            Err(error) => errors.push(error),
        }
    }
    if let Some(error) = cause(errors) {
        return Err(error);
    }
    if stop.load(Ordering::Relaxed) {
        return Ok((summary, None));
    }
    let warned = all.iter().filter(|k| k.warned).count();
    let all: Vec<Vec<Snapshot>> = all.into_iter().map(|k| k.snapshots).collect();
    let n = setup.run.n as f64;
    let longest = all.iter().map(Vec::len).max().unwrap_or(0);
    let frames = (0..longest)
        .map(|j| {
            let at: Vec<&Snapshot> = all.iter().filter_map(|s| s.get(j)).collect();
            let count = at.len() as f64;
            EnsembleFrame {
                step: at[0].step,
                time: at[0].time,
                density: (0..PROFILE_BINS)
                    .map(|k| {
                        at.iter().map(|s| f64::from(s.counts[k])).sum::<f64>()
                            / (count * n * profile.bin_measure(k))
                    })
                    .collect(),
                wall_fraction: Estimate::of(at.iter().map(|s| s.on_boundary as f64 / n)),
                layer_fraction: Estimate::of(at.iter().map(|s| s.in_layer as f64 / n)),
                energy: Estimate::of(at.iter().map(|s| s.energy)),
                realisations: at.len(),
            }
        })
        .collect();
    Ok((
        summary,
        Some(EnsembleStatistics {
            profile,
            frames,
            realisations,
            layer: profile.bin_width(),
            warned,
        }),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn halted(realisation: usize) -> SimError {
        SimError::InRealisation {
            realisation,
            source: Box::new(SimError::Observer {
                step: 7,
                source: Box::new(Halted),
            }),
        }
    }

    #[test]
    fn the_error_reported_is_the_realisation_that_failed_not_those_it_halted() {
        let own = SimError::InRealisation {
            realisation: 5,
            source: Box::new(SimError::TooManySteps {
                steps: 9,
                time: 1.0,
                t_end: 2.0,
            }),
        };
        let reported = cause(vec![halted(2), own, halted(7)]).unwrap();
        assert!(matches!(
            reported,
            SimError::InRealisation { realisation: 5, .. }
        ));
        assert!(is_halted(&cause(vec![halted(3)]).unwrap()));
        assert!(cause(Vec::new()).is_none());
    }

    #[test]
    fn the_band_takes_students_t_for_few_realisations() {
        assert_eq!(t95(2), 12.706);
        assert_eq!(t95(31), 2.042);
        // t(0.975, ν) for ν = 31, 60, 999.
        for (count, exact) in [(32, 2.039_513), (61, 2.000_298), (1000, 1.962_341)] {
            assert!((t95(count) - exact).abs() < 1e-4, "{count}: {}", t95(count));
        }
        let two = Estimate::of([1.0, 3.0].into_iter());
        assert_eq!(two.mean, 2.0);
        // s = √2, so the standard error is 1.
        assert!((two.half_width - 12.706).abs() < 1e-12);
    }

    #[test]
    fn a_run_is_halted_at_its_next_step_once_the_flag_is_up() {
        let flag = AtomicBool::new(false);
        let mut halt = Halt(&flag);
        let pos = crate::physics::vectors::Positions::<2>::zeros(1);
        let contacts = crate::physics::contact::ContactTracker::default();
        let frame = Frame {
            step: 1,
            time: 0.0,
            energy: 0.0,
            energy_change: None,
            energy_rose: false,
            on_boundary: 0,
            projected: 0,
            positions: None,
            current: &pos,
            forces: &pos,
            contacts: &contacts,
            closest_distance: 1.0,
            max_displacement: 0.0,
            step_taken: 0.0,
            rejected: 0,
            located: Default::default(),
            warning: None,
        };
        assert!(halt.frame(&frame).is_ok());
        flag.store(true, Ordering::Relaxed);
        assert!(halt.frame(&frame).unwrap_err().is::<Halted>());
    }
}
