//! The physics of a scene: the domain Ω, the energy E, the initial data X° and how far and by
//! which method to integrate. Everything else a scene file holds (its name, colours, how it is
//! drawn) belongs to the scene layer.

use super::energy::Energy;
use super::geometry::{Domain, Domain3, Walls};
use super::initial::{self, PlacementError, Region};
use super::integrator::Method;
use super::noise::Noise;
use super::simulation::Clock;
use super::vectors::Vector;

/// How a run goes: particles, time step, horizon, seed, method and limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunParams {
    /// Number of particles.
    pub n: usize,
    /// The configured time step (the adaptive method's first trial step).
    pub dt: f64,
    /// The final time.
    pub t_end: f64,
    /// Seed of the random initial data.
    pub seed: u64,
    /// Positions are reported every this many steps (and at the last one).
    pub log_every: u64,
    /// The integrator.
    pub method: Method,
    /// The most steps the run may take (see [`DEFAULT_MAX_STEPS`]).
    pub max_steps: u64,
}

/// Runs of more steps than this are refused unless the limit is raised (`--max-steps`): a Δt or
/// t_end off by orders of magnitude would otherwise run until the disk is full. Ten million
/// steps are over a thousand times the paper's longest run.
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;

impl RunParams {
    /// The run's clock at t = 0.
    pub fn clock(&self) -> Clock {
        Clock::new(self.dt, self.t_end, !self.method.chooses_its_steps())
    }

    /// Number of steps the run plans (an estimate for the adaptive method); see [`Clock`].
    pub fn steps(&self) -> u64 {
        self.clock().planned_steps()
    }
}

/// How the initial positions X° are made, in the plane (D = 2, the default) or in space.
#[derive(Debug, Clone, PartialEq)]
pub enum Initial<const D: usize = 2> {
    /// Uniform random in `region ∩ Ω`, pairwise at least `separation` apart (the paper's G₁,
    /// G₂), giving up after `max_attempts` candidates.
    Uniform {
        /// Where the particles start.
        region: Region<D>,
        /// The smallest distance between two particles.
        separation: f64,
        /// Candidates drawn before placement gives up.
        max_attempts: u64,
    },
    /// A regular square (in space, cubic) grid filling the box.
    Grid {
        /// Lowest corner.
        min: Vector<D>,
        /// Highest corner.
        max: Vector<D>,
    },
    /// Exactly these positions.
    Points(Vec<Vector<D>>),
    /// Species one after another, each with its count and its own rule; random placements
    /// keep their separation to the species placed before them too.
    Species(Vec<(usize, Initial<D>)>),
}

/// The seed of species k's random placement: the run's seed for the first, distinct ones for
/// the others.
fn species_seed(seed: u64, k: usize) -> u64 {
    if k == 0 {
        seed
    } else {
        seed ^ (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
    }
}

/// The positions of one placement rule for `n` particles, given the particles `placed` before.
fn place<const D: usize>(
    domain: &impl Walls<D>,
    rule: &Initial<D>,
    n: usize,
    seed: u64,
    placed: &[Vector<D>],
) -> Result<Vec<Vector<D>>, PlacementError> {
    match rule {
        Initial::Uniform {
            region,
            separation,
            max_attempts,
        } => initial::uniform_separated_among(
            domain,
            *region,
            n,
            *separation,
            seed,
            *max_attempts,
            placed,
        ),
        Initial::Grid { min, max } => initial::square_grid(domain, *min, *max, n),
        Initial::Points(points) => initial::check_points(domain, points),
        Initial::Species(species) => {
            let mut all: Vec<Vector<D>> = placed.to_vec();
            for (k, (count, rule)) in species.iter().enumerate() {
                let new = place(domain, rule, *count, species_seed(seed, k), &all).map_err(
                    |problem| PlacementError::InSpecies {
                        species: k,
                        problem: Box::new(problem),
                    },
                )?;
                all.extend(new);
            }
            Ok(all.split_off(placed.len()))
        }
    }
}

/// A problem the simulator can run: Ω, E, X° and the run's parameters, all validated. In the
/// plane by default; [`SpaceSetup`] is the same problem in space.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup<W = Domain, const D: usize = 2> {
    /// The domain.
    pub domain: W,
    /// The energy and how its pair sums are computed.
    pub energy: Energy<D>,
    /// Particles, steps, method.
    pub run: RunParams,
    /// How X° is made.
    pub initial: Initial<D>,
    /// The thermal noise (none for the deterministic dynamics).
    pub noise: Noise,
}

/// A problem in space: Ω ⊂ R³ bounded by swept solids.
pub type SpaceSetup = Setup<Domain3, 3>;

impl<W: Walls<D>, const D: usize> Setup<W, D> {
    /// The initial positions, reproducible from the run's seed. Two particles may start on one
    /// point only where the law between them is bounded.
    pub fn initial_positions(&self) -> Result<Vec<Vector<D>>, PlacementError> {
        let points = place(&self.domain, &self.initial, self.run.n, self.run.seed, &[])?;
        let interaction = &self.energy.interaction;
        for (first, second) in initial::coincident_pairs(&points) {
            let law = interaction
                .term(
                    interaction.species_of(first),
                    interaction.species_of(second),
                )
                .law;
            if law.is_singular() {
                return Err(PlacementError::Coincident {
                    first,
                    second,
                    at: points[second].iter().copied().collect(),
                    law: law.formula(),
                });
            }
        }
        Ok(points)
    }
}
