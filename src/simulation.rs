//! The run loop: initial data, RK4 + projection steps, and the reports to the observer.

use crate::contact::ContactTracker;
use crate::forces::Positions;
use crate::integrator::Rk4Projection;
use crate::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use crate::scene::{Scene, SceneError};

pub use crate::contact::ON_WALL_TOLERANCE;

/// An energy increase larger than this fraction of |E| is more than round-off: the exact flow
/// never increases E (paper, Prop. 3.2), so such a step is an integrator artefact.
pub const ENERGY_RISE_TOLERANCE: f64 = 1e-12;

/// Whether going from `before` to `after` is a real rise of the energy.
pub fn energy_rose(before: f64, after: f64) -> bool {
    after - before > ENERGY_RISE_TOLERANCE * before.abs().max(after.abs())
}

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error("the recording failed at step {step}: {source}")]
    Observer { step: u64, source: ObserverError },
    #[error("the energy became {energy} at step {step} (t = {time}); the time step is too large for particles this close, try a smaller dt")]
    NonFinite { step: u64, time: f64, energy: f64 },
}

/// Runs the scene to its end, reporting every step to `observer`.
pub fn run(scene: &Scene, mut observer: impl Observer) -> Result<Summary, SimError> {
    let initial = scene.initial_positions()?;
    let classes = scene.classes(&initial);
    let mut pos = Positions::new(&initial);
    let steps = scene.run.steps();
    let initial_positions = pos.clone();
    observer
        .start(&RunInfo {
            scene,
            classes: &classes,
            initial: &initial_positions,
            steps,
        })
        .map_err(|source| SimError::Observer { step: 0, source })?;

    let mut stepper = Rk4Projection::new(pos.len());
    let mut contacts = ContactTracker::new();
    let mut projected = 0;
    let mut initial_energy = f64::NAN;
    let mut previous_energy = None;
    let mut summary = None;
    for step in 0..=steps {
        let time = scene.run.time_of(step);
        let energy = stepper.prepare(&scene.energy, &pos);
        if !energy.is_finite() {
            return Err(SimError::NonFinite { step, time, energy });
        }
        if step == 0 {
            initial_energy = energy;
        }
        contacts.update(&scene.domain, &pos, stepper.current_force());
        let on_boundary = contacts.on_boundary();
        let last = step == steps;
        let frame = Frame {
            step,
            time,
            energy,
            energy_change: previous_energy.map(|before| energy - before),
            on_boundary,
            projected,
            positions: (step % scene.run.log_every == 0 || last).then_some(&pos),
            forces: stepper.current_force(),
            contacts: &contacts,
        };
        previous_energy = Some(energy);
        observer
            .frame(&frame)
            .map_err(|source| SimError::Observer { step, source })?;
        if last {
            summary = Some(Summary {
                steps,
                time,
                final_energy: energy,
                initial_energy,
                on_boundary,
                n: pos.len(),
            });
            break;
        }
        let dt = scene.run.time_of(step + 1) - time;
        projected = stepper
            .advance(&scene.energy, &scene.domain, &mut pos, dt)
            .projected;
    }
    let summary = summary.expect("the loop always reaches its last step");
    observer
        .finish(&summary)
        .map_err(|source| SimError::Observer {
            step: steps,
            source,
        })?;
    Ok(summary)
}
