//! What a run leaves for the figures and the table: snapshots at the paper's times, the energy,
//! the colour groups, the flux past the obstacles and the detach angles.

use super::plan::{Plan, FLUX_LINE};
use crate::physics::contact::EventKind;
use crate::physics::geometry::Domain;
use crate::physics::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use crate::physics::vectors::Vector;
use crate::scene::{ColourRule, Group, Scene};

/// Everything one run leaves for the figures and the table.
#[derive(Debug, Clone)]
pub(super) struct Collected<const D: usize = 2> {
    /// How the particles are coloured.
    colours: Option<ColourRule<D>>,
    pub(super) snapshot_times: Vec<f64>,
    pub(super) snapshots: Vec<(f64, Vec<Vector<D>>)>,
    pub(super) energy: Vec<(f64, f64)>,
    pub(super) rises: usize,
    pub(super) groups: Vec<Group>,
    pub(super) last: Vec<Vector<D>>,
    /// Particles with x₁ ≥ [`FLUX_LINE`], per step.
    pub(super) passed: Vec<(f64, usize)>,
    pub(super) detach_angles: Vec<f64>,
}

impl<const D: usize> Collected<D> {
    /// A collector for a run of `scene` that keeps snapshots at `snapshot_times`.
    pub(super) fn new<W>(scene: &Scene<W, D>, snapshot_times: Vec<f64>) -> Collected<D> {
        Collected {
            colours: scene.colours.rule(),
            snapshot_times,
            snapshots: Vec::new(),
            energy: Vec::new(),
            rises: 0,
            groups: Vec::new(),
            last: Vec::new(),
            passed: Vec::new(),
            detach_angles: Vec::new(),
        }
    }
}

impl<const D: usize> Observer<D> for Collected<D> {
    fn start(&mut self, run: &RunInfo<'_, D>) -> Result<(), ObserverError> {
        if let Some(colours) = self.colours {
            self.groups = run.initial.iter().map(|p| colours.group_of(p)).collect();
        }
        Ok(())
    }

    fn frame(&mut self, frame: &Frame<'_, D>) -> Result<(), ObserverError> {
        self.energy.push((frame.time, frame.energy));
        if frame.energy_rose {
            self.rises += 1;
        }
        let next = self.snapshots.len();
        if next < self.snapshot_times.len() && frame.time >= self.snapshot_times[next] - 1e-9 {
            self.snapshots
                .push((frame.time, frame.current.iter().collect()));
        }
        if frame.positions.is_some() {
            self.last = frame.current.iter().collect();
        }
        self.passed.push((
            frame.time,
            frame.current.x.iter().filter(|&&x| x >= FLUX_LINE).count(),
        ));
        for event in frame.contacts.events() {
            if let EventKind::Detach { angle_degrees, .. } = event.kind {
                self.detach_angles.push(angle_degrees);
            }
        }
        Ok(())
    }
}

/// Sends every report to each of several observers.
pub(super) struct Fanout<'a, const D: usize>(pub(super) Vec<&'a mut dyn Observer<D>>);

impl<const D: usize> Observer<D> for Fanout<'_, D> {
    fn start(&mut self, run: &RunInfo<'_, D>) -> Result<(), ObserverError> {
        self.0.iter_mut().try_for_each(|o| o.start(run))
    }

    fn frame(&mut self, frame: &Frame<'_, D>) -> Result<(), ObserverError> {
        self.0.iter_mut().try_for_each(|o| o.frame(frame))
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.0.iter_mut().try_for_each(|o| o.finish(summary))
    }
}

/// A run done, with what it left.
pub(super) struct Finished<W = Domain, const D: usize = 2> {
    pub(super) plan: Plan,
    pub(super) scene: Scene<W, D>,
    pub(super) data: Collected<D>,
    pub(super) summary: Summary,
}
