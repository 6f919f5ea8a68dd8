//! An interaction table as the pair sums use it for n particles: each species' range of the
//! particle order, and between every two species the law's kernel terms and the strength.

use super::terms::LawTerms;
use crate::physics::interaction::{Interaction, Law, COULOMB};
use std::ops::Range;

/// One pair of species: its law, ready for the kernels, and its strength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedTerm {
    /// The law.
    pub law: Law,
    /// Its kernel terms.
    pub terms: LawTerms,
    /// c_αβ.
    pub strength: f64,
}

impl PlannedTerm {
    /// Whether this is the paper's 1/|x| at strength 1, for which the specialised kernels run.
    pub fn is_paper(&self) -> bool {
        self.law.is_coulomb() && self.strength == 1.0
    }
}

/// The species ranges and the terms between them.
#[derive(Debug, Clone, PartialEq)]
pub struct PairPlan {
    /// Species k is particles ranges[k].
    pub ranges: Vec<Range<usize>>,
    terms: Vec<PlannedTerm>,
}

impl PairPlan {
    /// The plan of `interaction` for n particles.
    pub fn new(interaction: &Interaction, n: usize) -> PairPlan {
        let ranges = interaction.ranges(n);
        let k = ranges.len();
        let terms = (0..k * k)
            .map(|ab| {
                let term = interaction.term(ab / k, ab % k);
                PlannedTerm {
                    law: term.law,
                    terms: LawTerms::new(term.law),
                    strength: term.strength,
                }
            })
            .collect();
        PairPlan { ranges, terms }
    }

    /// The paper's interaction among n particles.
    pub fn paper(n: usize) -> PairPlan {
        PairPlan::new(&Interaction::single(COULOMB), n)
    }

    /// The number of species.
    pub fn species_count(&self) -> usize {
        self.ranges.len()
    }

    /// The term between species a and b.
    pub fn term(&self, a: usize, b: usize) -> &PlannedTerm {
        &self.terms[a * self.ranges.len() + b]
    }

    /// Whether this is the paper's interaction.
    pub fn is_paper(&self) -> bool {
        self.ranges.len() == 1 && self.terms[0].is_paper()
    }

    /// Whether no pair interacts (every strength 0): particles that feel only the fields.
    pub fn has_no_pairs(&self) -> bool {
        self.terms.iter().all(|t| t.strength == 0.0)
    }

    /// The species of particle i.
    pub fn species_of(&self, i: usize) -> usize {
        self.ranges
            .iter()
            .position(|r| r.contains(&i))
            .unwrap_or(self.ranges.len() - 1)
    }
}
