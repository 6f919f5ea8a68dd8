//! `[run]` and the command line's overrides of it: particles, time step, horizon, method, and the
//! limits that keep a run finite.

use super::error::{invalid, SceneError};
use super::file::RunSpec;
use super::values::positive;
use crate::physics::geometry::Walls;
use crate::physics::integrator::{Method, WallRule};
use crate::physics::num::{Approx, Num};
use crate::physics::pairs::ForcesChoice;
use crate::physics::{RunParams, DEFAULT_MAX_STEPS};

/// Overrides of the run parameters from the command line.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    /// Particles.
    pub n: Option<usize>,
    /// Time step.
    pub dt: Option<f64>,
    /// Final time.
    pub t_end: Option<f64>,
    /// Seed of the random initial data.
    pub seed: Option<u64>,
    /// Positions every this many steps.
    pub log_every: Option<u64>,
    /// The integrator (the scene's is the paper's RK4 + projection).
    pub method: Option<Method>,
    /// How the pair sums are computed.
    pub forces: Option<ForcesChoice>,
    /// The tree's opening angle.
    pub theta: Option<f64>,
    /// The most steps the run may take.
    pub max_steps: Option<u64>,
    /// The temperature of every particle.
    pub temperature: Option<f64>,
    /// A parameter of the model set to a value (what `--compare s=0.5,1` varies).
    pub model: Option<(ModelParameter, f64)>,
}

/// A parameter of the interaction laws or the fields that a comparison can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelParameter {
    /// The Riesz exponent s.
    S,
    /// The Yukawa length λ.
    Lambda,
    /// The Gaussian height ε.
    Epsilon,
    /// The Gaussian width σ.
    Sigma,
    /// The attraction exponent a.
    A,
    /// The repulsion exponent b.
    B,
    /// The well's stiffness k.
    Stiffness,
    /// The drive's angular frequency ω.
    AngularFrequency,
}

impl ModelParameter {
    /// Every parameter, in the order of [`ModelParameter::KEYS`].
    pub const ALL: [ModelParameter; 8] = [
        ModelParameter::S,
        ModelParameter::Lambda,
        ModelParameter::Epsilon,
        ModelParameter::Sigma,
        ModelParameter::A,
        ModelParameter::B,
        ModelParameter::Stiffness,
        ModelParameter::AngularFrequency,
    ];

    /// The keys as the scene file spells them.
    pub const KEYS: [&'static str; 8] = [
        "s",
        "lambda",
        "epsilon",
        "sigma",
        "a",
        "b",
        "stiffness",
        "angular_frequency",
    ];

    /// The scene file's key.
    pub fn key(self) -> &'static str {
        let k = ModelParameter::ALL
            .iter()
            .position(|p| *p == self)
            .expect("every parameter is listed");
        ModelParameter::KEYS[k]
    }

    /// The parameter of that key.
    pub fn from_key(key: &str) -> Option<ModelParameter> {
        let k = ModelParameter::KEYS.iter().position(|p| *p == key)?;
        Some(ModelParameter::ALL[k])
    }
}

/// More particles than this are refused: 10⁶ is the largest n the tree code is measured and
/// tested at (about a second per force evaluation on 2 cores), and a typo such as n = 1e9 would
/// otherwise first exhaust memory while the initial data are placed.
pub const MAX_PARTICLES: usize = 1_000_000;

/// The run parameters: the file's `[run]` with the overrides, each checked; `species_total` is
/// the particle count the species add up to (after `--n` rescaled them), if the scene has
/// species.
/// `noisy` says whether some particle has a temperature: a run with noise and no integrator
/// asked for takes [`DEFAULT_STOCHASTIC`].
pub(super) fn params(
    spec: &RunSpec,
    overrides: &Overrides,
    species_total: Option<usize>,
    noisy: bool,
) -> Result<RunParams, SceneError> {
    let n = match (species_total, spec.n, overrides.n) {
        // `--n` has rescaled the species counts to add up to it.
        (Some(total), _, Some(_)) => total,
        (Some(total), Some(n), None) if n != total => {
            return Err(invalid(
                "run.n",
                format!(
                "is {n}, but the species counts add up to {total}; give their total or leave n out"
            ),
            ))
        }
        (Some(total), _, None) => total,
        (None, n, over) => over.or(n).ok_or_else(|| {
            invalid(
                "run.n",
                "missing: give the number of particles (or [[species]] with counts)",
            )
        })?,
    };
    let run = RunParams {
        n,
        dt: overrides.dt.unwrap_or(spec.dt),
        t_end: overrides.t_end.unwrap_or(spec.t_end),
        seed: overrides.seed.unwrap_or(spec.seed),
        log_every: overrides.log_every.unwrap_or(spec.log_every),
        method: overrides.method.unwrap_or(if noisy {
            DEFAULT_STOCHASTIC
        } else {
            Method::Rk4Projection
        }),
        max_steps: overrides.max_steps.unwrap_or(DEFAULT_MAX_STEPS),
    };
    match run.method {
        Method::Penalty { k } => {
            positive("penalty k", k)?;
        }
        Method::Adaptive { tolerance } | Method::EventDriven { tolerance } => {
            positive("tolerance", tolerance)?;
        }
        Method::Rk4Projection | Method::ProjectedEuler => {}
        Method::Stochastic { .. } => {}
    }
    if noisy && !run.method.is_stochastic() {
        return Err(invalid(
            "integrator",
            format!(
                "{} integrates the deterministic dynamics, but the scene has noise (a temperature above 0); choose a method for the dynamics with noise: {}",
                run.method.name(),
                Method::stochastic_names().join(", ")
            ),
        ));
    }
    if run.n > MAX_PARTICLES {
        return Err(invalid(
            "n",
            format!(
                "{} particles are more than the {MAX_PARTICLES} the all-pairs forces can step in any reasonable time",
                run.n
            ),
        ));
    }
    if run.n < 2 {
        return Err(invalid(
            "n",
            format!(
                "need at least 2 particles for an interaction energy, got {}",
                run.n
            ),
        ));
    }
    positive("dt", run.dt)?;
    positive("t_end", run.t_end)?;
    if run.dt > run.t_end {
        return Err(invalid(
            "dt",
            format!(
                "the time step {} is longer than the whole run t_end = {}",
                Num(run.dt),
                Num(run.t_end)
            ),
        ));
    }
    if run.max_steps == 0 {
        return Err(invalid("max_steps", "must be at least 1"));
    }
    let steps = run.t_end / run.dt;
    if !run.method.chooses_its_steps() && steps > run.max_steps as f64 {
        return Err(invalid(
            "dt",
            format!(
                "the run to t_end = {} in steps of {} takes {} steps, more than the limit of {}; lengthen the step, shorten the run, or raise the limit with --max-steps",
                Num(run.t_end),
                Num(run.dt),
                Num(steps.ceil()),
                run.max_steps
            ),
        ));
    }
    if run.log_every == 0 {
        return Err(invalid(
            "log_every",
            "must be at least 1 (log positions every K steps)",
        ));
    }
    Ok(run)
}

/// The tolerance of a method that chooses its steps against what f64 positions resolve in
/// `domain`.
pub(super) fn check_tolerance<const D: usize>(
    run: &RunParams,
    domain: &impl Walls<D>,
) -> Result<(), SceneError> {
    if let Some(tolerance) = run.method.tolerance() {
        // Positions carry about 16 digits: a displacement error far below their round-off
        // cannot be met, and the step would shrink until time stands still.
        let (lo, hi) = domain.finite_bounding_box();
        let scale = lo.abs().max().max(hi.abs().max()).max(1.0);
        let floor = 1e3 * f64::EPSILON * scale;
        if tolerance < floor {
            return Err(invalid(
                "tolerance",
                format!(
                    "{} is below what the positions can resolve in this domain ({} at coordinates up to {}); ask for at least that",
                    Num(tolerance),
                    Approx(floor),
                    Num(scale)
                ),
            ));
        }
        if matches!(run.method, Method::EventDriven { .. }) && tolerance > EVENT_TOLERANCE_LIMIT {
            return Err(invalid(
                "tolerance",
                format!(
                    "{} is too loose for the event-driven reference, which treats particles that close to the wall as on it; ask for at most {} (or use --integrator adaptive)",
                    Num(tolerance),
                    Num(EVENT_TOLERANCE_LIMIT)
                ),
            ));
        }
    }
    Ok(())
}

/// The method of a run with noise that names none: the symmetrised Euler scheme, of weak order 1
/// at the cost of one force evaluation per step.
pub const DEFAULT_STOCHASTIC: Method = Method::Stochastic {
    wall: WallRule::Mirror,
};

/// The loosest tolerance of the event-driven method: it also groups the events within it, and
/// puts a free particle that close to the wall and pushed outward onto it. Above this it is no
/// reference (at 0.1 on circle case 1 the energy rose in 29 steps).
pub const EVENT_TOLERANCE_LIMIT: f64 = 1e-3;
