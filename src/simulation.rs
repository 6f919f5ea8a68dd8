//! The run loop: initial data, RK4 + projection steps, and the reports to the observer.

use crate::forces::Positions;
use crate::integrator::Rk4Projection;
use crate::observer::{Frame, Observer, ObserverError, RunInfo, Summary};
use crate::scene::{Scene, SceneError};

/// A particle counts as on ∂Ω within this distance of it. Projected particles sit on the wall to
/// round-off (about 1e-16 for unit-sized domains); anything further in has left it.
pub const ON_WALL_TOLERANCE: f64 = 1e-10;

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Scene(#[from] SceneError),
    #[error("the recording failed at step {step}: {source}")]
    Observer { step: u64, source: ObserverError },
    #[error("the energy became {energy} at step {step} (t = {time}); the time step is too large for particles this close, try a smaller dt")]
    NonFinite { step: u64, time: f64, energy: f64 },
}

/// Particles on ∂Ω.
pub fn count_on_boundary(scene: &Scene, pos: &Positions) -> usize {
    pos.iter()
        .filter(|&p| scene.domain.signed_distance(p) > -ON_WALL_TOLERANCE)
        .count()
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
    let mut projected = 0;
    let mut initial_energy = f64::NAN;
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
        let on_boundary = count_on_boundary(scene, &pos);
        let last = step == steps;
        let frame = Frame {
            step,
            time,
            energy,
            on_boundary,
            projected,
            positions: (step % scene.run.log_every == 0 || last).then_some(&pos),
        };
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
