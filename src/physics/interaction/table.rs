//! Who interacts with whom, and how: particles in species (consecutive ranges of the particle
//! order), and for every pair of species a law and a strength c_αβ, so that the interaction term
//! is 1/(n(n−1)) Σ_{i<j} c_{α(i)β(j)} V_{α(i)β(j)}(x_i − x_j). One species with c = 1 and the
//! paper's law is the paper's energy.

use super::law::{Law, LawError, COULOMB};
use crate::physics::num::Num;
use std::ops::Range;

/// The law and strength between two species.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairTerm {
    /// V for this pair of species.
    pub law: Law,
    /// c_αβ, the factor on V.
    pub strength: f64,
}

/// Why a species table describes no interaction.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    /// The matrix has a row of the wrong length or the wrong number of rows.
    #[error("the strength matrix must be {species} × {species} (one row and one column per species); row {row} has {length} entries")]
    NotSquare {
        /// Species.
        species: usize,
        /// The offending row (from 1), or the row count's position.
        row: usize,
        /// Its length.
        length: usize,
    },
    /// c_αβ ≠ c_βα, or different laws across the diagonal.
    #[error("the {what} matrix must be symmetric (the pair force must obey Newton's third law): entry ({a}, {b}) is {ab} but ({b}, {a}) is {ba}")]
    NotSymmetric {
        /// "strength" or "law".
        what: &'static str,
        /// Row, from 1.
        a: usize,
        /// Column, from 1.
        b: usize,
        /// Entry (a, b).
        ab: String,
        /// Entry (b, a).
        ba: String,
    },
    /// A strength that is not finite, or negative on a law whose force is unbounded.
    #[error("strength ({a}, {b}) = {}: {reason}", Num(*value))]
    Strength {
        /// Row, from 1.
        a: usize,
        /// Column, from 1.
        b: usize,
        /// The value.
        value: f64,
        /// What it must be.
        reason: &'static str,
    },
    /// A law's parameters.
    #[error("law ({a}, {b}): {source}")]
    Law {
        /// Row, from 1.
        a: usize,
        /// Column, from 1.
        b: usize,
        /// The problem.
        source: LawError,
    },
    /// No species, or one without particles.
    #[error("species {index} has no particles; give every species a positive count")]
    EmptySpecies {
        /// The species, from 1.
        index: usize,
    },
}

/// The species and their pair terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Interaction {
    /// Particles per species, in order; `None` for one species of every particle.
    counts: Option<Vec<usize>>,
    /// Row-major species × species terms.
    terms: Vec<PairTerm>,
}

impl Default for Interaction {
    fn default() -> Interaction {
        Interaction::single(COULOMB)
    }
}

impl Interaction {
    /// Every particle one species, interacting by `law` with strength 1.
    pub fn single(law: Law) -> Interaction {
        Interaction {
            counts: None,
            terms: vec![PairTerm { law, strength: 1.0 }],
        }
    }

    /// Particles that do not interact (every pair at strength 0, whose sums are skipped): with
    /// noise, each particle is an independent realisation of one.
    pub fn without_pairs() -> Interaction {
        Interaction {
            counts: None,
            terms: vec![PairTerm {
                law: Law::Riesz { s: 1.0 },
                strength: 0.0,
            }],
        }
    }

    /// Species of `counts` particles (in this order), with `terms[α][β]` between species α and
    /// β: a square, symmetric table of valid laws with finite strengths, non-negative where the
    /// law's force is unbounded (an unbounded attraction would pull particles onto each other).
    pub fn species(
        counts: Vec<usize>,
        terms: Vec<Vec<PairTerm>>,
    ) -> Result<Interaction, TableError> {
        let k = counts.len();
        if let Some(index) = counts.iter().position(|&c| c == 0) {
            return Err(TableError::EmptySpecies { index: index + 1 });
        }
        if k == 0 {
            return Err(TableError::EmptySpecies { index: 1 });
        }
        if terms.len() != k {
            return Err(TableError::NotSquare {
                species: k,
                row: terms.len().min(k) + 1,
                length: terms.get(k).map_or(0, Vec::len),
            });
        }
        for (a, row) in terms.iter().enumerate() {
            if row.len() != k {
                return Err(TableError::NotSquare {
                    species: k,
                    row: a + 1,
                    length: row.len(),
                });
            }
        }
        for (a, row) in terms.iter().enumerate() {
            for (b, &ab) in row.iter().enumerate() {
                let ba = terms[b][a];
                ab.law.validate().map_err(|source| TableError::Law {
                    a: a + 1,
                    b: b + 1,
                    source,
                })?;
                if !ab.strength.is_finite() {
                    return Err(TableError::Strength {
                        a: a + 1,
                        b: b + 1,
                        value: ab.strength,
                        reason: "it must be finite",
                    });
                }
                if ab.strength != ba.strength {
                    return Err(TableError::NotSymmetric {
                        what: "strength",
                        a: a + 1,
                        b: b + 1,
                        ab: Num(ab.strength).to_string(),
                        ba: Num(ba.strength).to_string(),
                    });
                }
                if ab.law != ba.law {
                    return Err(TableError::NotSymmetric {
                        what: "law",
                        a: a + 1,
                        b: b + 1,
                        ab: ab.law.formula(),
                        ba: ba.law.formula(),
                    });
                }
                if ab.strength < 0.0 && !ab.law.has_bounded_force() {
                    return Err(TableError::Strength {
                        a: a + 1,
                        b: b + 1,
                        value: ab.strength,
                        reason: "a negative strength turns this law's repulsion, which grows without bound as particles meet, into an attraction without bound, under which particles collapse onto each other; use a law with a bounded force (gaussian, or attract-repel with b ≥ 1) for attraction",
                    });
                }
            }
        }
        Ok(Interaction {
            counts: Some(counts),
            terms: terms.into_iter().flatten().collect(),
        })
    }

    /// The number of species.
    pub fn species_count(&self) -> usize {
        self.counts.as_ref().map_or(1, Vec::len)
    }

    /// Particles per species, when the species were given.
    pub fn counts(&self) -> Option<&[usize]> {
        self.counts.as_deref()
    }

    /// The particle range of every species, for n particles in all.
    pub fn ranges(&self, n: usize) -> Vec<Range<usize>> {
        match &self.counts {
            None => std::iter::once(0..n).collect(),
            Some(counts) => {
                let mut start = 0;
                counts
                    .iter()
                    .map(|&c| {
                        let range = start..(start + c).min(n);
                        start += c;
                        range
                    })
                    .collect()
            }
        }
    }

    /// The species of particle `i`.
    pub fn species_of(&self, i: usize) -> usize {
        match &self.counts {
            None => 0,
            Some(counts) => {
                let mut end = 0;
                for (k, &c) in counts.iter().enumerate() {
                    end += c;
                    if i < end {
                        return k;
                    }
                }
                counts.len() - 1
            }
        }
    }

    /// The term between species `a` and `b`.
    pub fn term(&self, a: usize, b: usize) -> PairTerm {
        self.terms[a * self.species_count() + b]
    }

    /// Every distinct law of the table.
    pub fn laws(&self) -> Vec<Law> {
        let mut laws: Vec<Law> = Vec::new();
        for term in &self.terms {
            if !laws.contains(&term.law) {
                laws.push(term.law);
            }
        }
        laws
    }

    /// Whether this is the paper's interaction: one species, 1/|x|, strength 1, for which the
    /// specialised kernels and the Cartesian tree code exist.
    pub fn is_paper(&self) -> bool {
        self.species_count() == 1 && self.terms[0].law.is_coulomb() && self.terms[0].strength == 1.0
    }

    /// Whether some pair with a non-zero strength has a singular law (so particles never meet).
    pub fn is_singular(&self) -> bool {
        self.terms
            .iter()
            .any(|t| t.strength != 0.0 && t.law.is_singular())
    }

    /// Whether every law with a non-zero strength is short-range.
    pub fn is_short_range(&self) -> bool {
        self.terms
            .iter()
            .all(|t| t.strength == 0.0 || t.law.is_short_range())
    }

    /// The largest c |V''(r)| over the pairs: how stiff the closest pair at distance r is.
    pub fn curvature(&self, r: f64) -> f64 {
        self.terms
            .iter()
            .map(|t| t.strength.abs() * t.law.curvature(r))
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn term(law: Law, strength: f64) -> PairTerm {
        PairTerm { law, strength }
    }

    #[test]
    fn species_tables_are_checked() {
        let repel = term(COULOMB, 1.0);
        let strong = term(COULOMB, 3.0);
        let ok = Interaction::species(vec![2, 3], vec![vec![repel, strong], vec![strong, repel]])
            .unwrap();
        assert_eq!(ok.ranges(5), vec![0..2, 2..5]);
        assert_eq!((ok.species_of(1), ok.species_of(2)), (0, 1));
        assert_eq!(ok.term(0, 1).strength, 3.0);
        assert!(matches!(
            Interaction::species(vec![2, 3], vec![vec![repel, strong], vec![repel, repel]]),
            Err(TableError::NotSymmetric {
                what: "strength",
                a: 1,
                b: 2,
                ..
            })
        ));
        assert!(matches!(
            Interaction::species(vec![2, 3], vec![vec![repel, strong], vec![strong]]),
            Err(TableError::NotSquare {
                row: 2,
                length: 1,
                ..
            })
        ));
        assert!(matches!(
            Interaction::species(vec![2, 3], vec![vec![repel, strong]]),
            Err(TableError::NotSquare { .. })
        ));
        assert!(matches!(
            Interaction::species(vec![2, 0], vec![vec![repel; 2]; 2]),
            Err(TableError::EmptySpecies { index: 2 })
        ));
        assert!(matches!(
            Interaction::species(vec![2], vec![vec![term(COULOMB, -1.0)]]),
            Err(TableError::Strength { .. })
        ));
        let soft = Law::Gaussian {
            strength: 1.0,
            width: 0.1,
        };
        let attract = Interaction::species(vec![2], vec![vec![term(soft, -1.0)]]).unwrap();
        assert!(!attract.is_singular() && attract.is_short_range());
        assert!(Interaction::default().is_paper());
    }
}
