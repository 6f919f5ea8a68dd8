//! Thermal noise: the temperature of each species, and the random numbers of a run.
//!
//! With noise the confined dynamics is the reflected SDE (a Skorokhod problem)
//!
//!   dX_i = F_i(t, X) dt + √(2 T_i) dB_i − ν(X_i) dL_i,
//!
//! with L_i the local time of particle i on ∂Ω: the wall pushes back along −ν only as much as
//! keeps the particle in Ω̄. For one temperature and F = −∇E its stationary law is the Gibbs
//! measure ∝ exp(−E(X)/T) on Ω̄ⁿ.
//!
//! The random numbers are counter-based: the draw of particle i in step k of realisation r is a
//! hash of (seed, r, k, i, draw), not the next value of a shared generator. A run is then
//! bit-identical on any number of threads, and particle i's increments do not depend on n or on
//! the order particles are visited in.

use crate::physics::vectors::Vector;

/// The temperatures of a run and which realisation of the noise it draws.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Noise {
    /// The temperature T of each species, in the order of the interaction's species (one entry
    /// for a scene without species; empty for no noise at all).
    temperatures: Vec<f64>,
    /// Which of an ensemble's independent realisations this run is (0 for a single run).
    pub realisation: u64,
}

impl Noise {
    /// No noise: the deterministic dynamics.
    pub fn off() -> Noise {
        Noise::default()
    }

    /// One temperature for every particle.
    pub fn uniform(temperature: f64) -> Noise {
        Noise::per_species(vec![temperature])
    }

    /// Temperature `temperatures[k]` for species k.
    pub fn per_species(temperatures: Vec<f64>) -> Noise {
        Noise {
            temperatures,
            realisation: 0,
        }
    }

    /// The same temperatures, drawing realisation `realisation`.
    pub fn realisation(&self, realisation: u64) -> Noise {
        Noise {
            temperatures: self.temperatures.clone(),
            realisation,
        }
    }

    /// Whether some particle feels noise.
    pub fn is_on(&self) -> bool {
        self.temperatures.iter().any(|&t| t > 0.0)
    }

    /// T of species `species` (0 without noise).
    pub fn temperature(&self, species: usize) -> f64 {
        match self.temperatures.len() {
            0 => 0.0,
            1 => self.temperatures[0],
            _ => self.temperatures[species],
        }
    }

    /// The temperatures, one per species (or one for all).
    pub fn temperatures(&self) -> &[f64] {
        &self.temperatures
    }

    /// The largest temperature.
    pub fn max_temperature(&self) -> f64 {
        self.temperatures.iter().copied().fold(0.0, f64::max)
    }
}

/// Where in a run a draw is: the stream's key and counter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DrawAt {
    /// The run's seed.
    pub seed: u64,
    /// The realisation of an ensemble.
    pub realisation: u64,
    /// The step.
    pub step: u64,
    /// The particle.
    pub particle: u64,
}

/// The finaliser of SplitMix64 (Stafford's Mix13): a bijection of u64 in which every input bit
/// flips each output bit with probability close to 1/2.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

const GOLDEN: u64 = 0x9E37_79B9_7F4A_7C15;

impl DrawAt {
    /// The 64 random bits of draw `draw` here: every word of the counter is folded in through
    /// a full mix, each offset by a different multiple of the golden ratio so that swapping two
    /// words changes the result.
    fn bits(&self, draw: u64) -> u64 {
        let mut h = mix(self.seed ^ GOLDEN);
        for (k, word) in [self.realisation, self.step, self.particle, draw]
            .into_iter()
            .enumerate()
        {
            h = mix(h ^ word.wrapping_add((k as u64 + 2).wrapping_mul(GOLDEN)));
        }
        h
    }

    /// A uniform number in the open interval (0, 1), from draw `draw`.
    pub fn uniform(&self, draw: u64) -> f64 {
        ((self.bits(draw) >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }

    /// Two independent standard normal numbers (Box–Muller on draws 0 and 1): the increment of
    /// a planar Brownian motion over unit time.
    pub fn normal_pair(&self) -> (f64, f64) {
        self.normal_pair_from(0)
    }

    /// Two independent standard normal numbers from draws `first` and `first + 1`.
    fn normal_pair_from(&self, first: u64) -> (f64, f64) {
        let radius = (-2.0 * self.uniform(first).ln()).sqrt();
        let (sin, cos) = (std::f64::consts::TAU * self.uniform(first + 1)).sin_cos();
        (radius * cos, radius * sin)
    }

    /// A standard normal vector of R^D: the increment of a Brownian motion over unit time. Its
    /// first two components are [`DrawAt::normal_pair`]; a third comes from draws 3 and 4 (draw
    /// 2 is the half-space scheme's bridge).
    pub fn normal_vector<const D: usize>(&self) -> Vector<D> {
        let mut v = Vector::<D>::zeros();
        (v[0], v[1]) = self.normal_pair();
        if D == 3 {
            v[2] = self.normal_pair_from(3).0;
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(step: u64, particle: u64) -> DrawAt {
        DrawAt {
            seed: 7,
            realisation: 0,
            step,
            particle,
        }
    }

    /// Mean, variance, correlation of the two components and of consecutive steps, and the
    /// tail mass beyond 3, over 200 000 pairs: each within five standard errors of N(0, 1).
    #[test]
    fn normal_pairs_have_the_moments_of_independent_standard_normals() {
        let count = 200_000;
        let (mut sum, mut squares, mut cross, mut lagged, mut tail) = (0.0, 0.0, 0.0, 0.0, 0);
        let mut previous = 0.0;
        for k in 0..count {
            let (a, b) = at(k / 100, k % 100).normal_pair();
            sum += a + b;
            squares += a * a + b * b;
            cross += a * b;
            lagged += a * previous;
            previous = a;
            tail += usize::from(a.abs() > 3.0) + usize::from(b.abs() > 3.0);
        }
        let draws = 2.0 * count as f64;
        let error = 5.0 / draws.sqrt();
        assert!((sum / draws).abs() < error, "mean {}", sum / draws);
        assert!(
            (squares / draws - 1.0).abs() < 5.0 * 2f64.sqrt() / draws.sqrt(),
            "variance {}",
            squares / draws
        );
        assert!((cross / count as f64).abs() < 2.0 * error, "correlation");
        assert!((lagged / count as f64).abs() < 2.0 * error, "serial");
        // P(|Z| > 3) = 0.0026998.
        let expected = 0.002_699_8 * draws;
        assert!(
            (tail as f64 - expected).abs() < 5.0 * expected.sqrt(),
            "{tail} beyond 3, expected {expected}"
        );
    }

    #[test]
    fn every_word_of_the_counter_changes_the_draw() {
        let base = at(3, 5);
        let others = [
            DrawAt { seed: 8, ..base },
            DrawAt {
                realisation: 1,
                ..base
            },
            at(4, 5),
            at(5, 3),
            at(3, 6),
        ];
        for other in others {
            assert_ne!(base.uniform(0), other.uniform(0), "{other:?}");
        }
        assert_ne!(base.uniform(0), base.uniform(1));
        assert_eq!(base.normal_pair(), at(3, 5).normal_pair());
    }
}
