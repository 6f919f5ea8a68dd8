//! Steps of the reflected SDE dX = F dt + √(2T) dB − ν dL (see `physics::noise`). Each scheme
//! takes the Euler–Maruyama step y = x + Δt F(x) + √(2TΔt) ξ, ξ ~ N(0, I), and differs only in
//! what it does with a particle that y puts outside Ω̄; all of them end every step in Ω̄.
//!
//! | scheme | wall rule | weak order | reference |
//! |---|---|---|---|
//! | `em-projected` | y ↦ its nearest wall point Π(y) | 1/2 | Costantini, Pacchiarotti, Sartoretto 1998 |
//! | `em-symmetrized` | y ↦ its mirror image 2Π(y) − y across the tangent at Π(y) | 1 | Bossy, Gobet, Talay 2004 |
//! | `em-half-space` | the step of the reflected process in the half-space tangent at Π(x), exactly: the normal coordinate is pushed up by the minimum of its Brownian bridge | 1 | Gobet 2001; Lépingle 1995 |
//!
//! For isotropic noise the symmetrised scheme's reflection along the co-normal is the mirror
//! across the tangent. Projection puts a particle exactly on ∂Ω in a fraction ~√Δt of the steps
//! near the wall, which is where its order is lost; the two others leave ∂Ω a set the law
//! never charges, as for the reflected process. On a flat wall under a constant force the
//! half-space step is exact in law, and without force so is the mirror (reflected Brownian
//! motion is |B|). Where a mirror or a half-space step still ends outside Ω̄ (a jump further
//! than the wall's radius of curvature, or across a narrow neck) the particle is projected.

use crate::physics::geometry::Walls;
use crate::physics::noise::DrawAt;
use crate::physics::vectors::{Forces, Positions, Vector};

/// What a stochastic scheme does at the wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WallRule {
    /// Projection onto the nearest wall point.
    Project,
    /// The mirror image across the tangent at the nearest wall point.
    Mirror,
    /// The exact reflected step in the tangent half-space at the start's nearest wall point.
    HalfSpace,
}

/// One step's noise: its strength per particle, and where its draws come from (the run's seed
/// and realisation, and the step's number).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepNoise<'a> {
    /// √(2 T_i) of particle i.
    pub sigma: &'a [f64],
    /// The run's seed.
    pub seed: u64,
    /// The realisation of an ensemble.
    pub realisation: u64,
    /// The step's number in the run.
    pub step: u64,
}

/// One step of length `dt` of the scheme from `pos` (with F(x) in `force`) into `out`. Returns
/// how many particles the wall sent back.
pub fn step_into<const D: usize>(
    rule: WallRule,
    domain: &dyn Walls<D>,
    (pos, force): (&Positions<D>, &Forces<D>),
    dt: f64,
    noise: StepNoise<'_>,
    out: &mut Positions<D>,
) -> usize {
    let root_dt = dt.sqrt();
    out.par_update(|i, _| {
        let start = pos.get(i);
        let at = DrawAt {
            seed: noise.seed,
            realisation: noise.realisation,
            step: noise.step,
            particle: i as u64,
        };
        let spread = noise.sigma[i] * root_dt;
        let kick = if spread > 0.0 {
            at.normal_vector::<D>() * spread
        } else {
            Vector::<D>::zeros()
        };
        let trial = start + dt * force.get(i) + kick;
        let (end, sent_back) = match rule {
            WallRule::Project => project(domain, trial),
            WallRule::Mirror => mirror(domain, trial),
            WallRule::HalfSpace => half_space(domain, start, trial, spread, &at),
        };
        (end, usize::from(sent_back))
    })
}

/// Π(p) if p is outside Ω̄, and whether it was.
fn project<const D: usize>(domain: &dyn Walls<D>, p: Vector<D>) -> (Vector<D>, bool) {
    let nearest = domain.nearest(p);
    if nearest.signed_distance > 0.0 {
        (nearest.point, true)
    } else {
        (p, false)
    }
}

/// The mirror image 2Π(p) − p of a point outside Ω̄ (projected if the image is outside too).
fn mirror<const D: usize>(domain: &dyn Walls<D>, p: Vector<D>) -> (Vector<D>, bool) {
    let nearest = domain.nearest(p);
    if nearest.signed_distance <= 0.0 {
        return (p, false);
    }
    (project(domain, 2.0 * nearest.point - p).0, true)
}

/// Half of −ln of the probability below which the Brownian bridge is taken not to reach the wall:
/// z₀ z₁ > 20 spread² means a chance below e^{−40} ≈ 4e-18.
const FAR_FROM_THE_WALL: f64 = 20.0;

/// The reflected Euler step in the half-space H = {z > 0} tangent to ∂Ω at the nearest wall
/// point of `start`, z the distance along the inward normal. Over the step the normal
/// coordinate is a Brownian motion with drift, z₀ → z₁, of variance `spread`² per component; the
/// Skorokhod map adds L = max(0, −min z) to it, and the minimum of the Brownian bridge from z₀
/// to z₁ is drawn exactly, m = (z₀ + z₁ − √((z₁ − z₀)² − 2 spread² ln U)) / 2 (the reflection
/// principle). The tangential motion is that of the free step.
fn half_space<const D: usize>(
    domain: &dyn Walls<D>,
    start: Vector<D>,
    trial: Vector<D>,
    spread: f64,
    at: &DrawAt,
) -> (Vector<D>, bool) {
    let wall = domain.nearest(start);
    let inward = -wall.normal;
    let z0 = (start - wall.point).dot(&inward);
    let z1 = (trial - wall.point).dot(&inward);
    let minimum = if spread > 0.0 && z0 * z1 > FAR_FROM_THE_WALL * spread * spread {
        // The bridge dips below 0 with probability exp(−2 z₀ z₁ / spread²) < e^{−40}: never, in
        // double precision, so its draw is not made.
        z0.min(z1)
    } else if spread > 0.0 {
        let jump = z1 - z0;
        0.5 * (z0 + z1 - (jump * jump - 2.0 * spread * spread * at.uniform(2).ln()).sqrt())
    } else {
        z0.min(z1)
    };
    let pushed = if minimum < 0.0 {
        trial - minimum * inward
    } else {
        trial
    };
    let (end, outside) = project(domain, pushed);
    (end, minimum < 0.0 || outside)
}
