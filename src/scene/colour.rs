//! How particles are coloured: without species the two groups of `[colour]`, red and blue, told
//! apart by where they start, as in the paper's figures; with species one colour per species.

use super::error::SceneError;
use super::file::ColourSpec;
use super::values::{finite, finite_point, length};
use crate::physics::num::Num;
use crate::physics::vectors::Vector;

/// A particle's colour group.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Group {
    /// The particles the rule picks.
    Red,
    /// The others.
    Blue,
}

/// Which particles are red, by their initial position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ColourRule<const D: usize = 2> {
    /// Red inside the disk (in space, the ball).
    Disk {
        /// Centre.
        center: Vector<D>,
        /// Radius.
        radius: f64,
    },
    /// Red above the height.
    Above {
        /// The height: x₂ in the plane, x₃ in space.
        height: f64,
    },
}

impl<const D: usize> ColourRule<D> {
    /// The group of a particle that starts at `initial`.
    pub fn group_of(&self, initial: Vector<D>) -> Group {
        let red = match *self {
            ColourRule::Disk { center, radius } => (initial - center).norm() < radius,
            ColourRule::Above { height } => initial[D - 1] > height,
        };
        if red {
            Group::Red
        } else {
            Group::Blue
        }
    }

    /// Legend text for the red and the blue group.
    pub fn legend(&self) -> (String, String) {
        match *self {
            ColourRule::Disk { center, radius } => {
                let shown: Vec<String> = center.iter().map(|&c| Num(c).to_string()).collect();
                (
                    format!("red: |x° − ({})| < {}", shown.join(", "), Num(radius)),
                    "blue: the others".to_string(),
                )
            }
            ColourRule::Above { height } => {
                let axis = if D == 3 { "x₃" } else { "x₂" };
                (
                    format!("red: started above {axis} = {}", Num(height)),
                    format!("blue: started below {axis} = {}", Num(height)),
                )
            }
        }
    }
}

/// A species as drawn: its name, colour and particle range.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeciesLook {
    /// The name, for the legend.
    pub name: String,
    /// Its colour.
    pub rgb: [u8; 3],
    /// Its particles, as a range of indices.
    pub particles: std::ops::Range<usize>,
}

/// Which class of the legend every particle belongs to.
#[derive(Debug, Clone, PartialEq)]
pub enum Colouring<const D: usize = 2> {
    /// Red and blue by the initial position.
    Rule(ColourRule<D>),
    /// One class per species.
    Species(Vec<SpeciesLook>),
}

impl<const D: usize> Colouring<D> {
    /// The group of particle `i`, started at `initial`: its species' index, or 0 for red and 1
    /// for blue under a rule (the order of [`Colouring::group_names`]).
    pub fn group_index(&self, i: usize, initial: Vector<D>) -> usize {
        match self {
            Colouring::Rule(rule) => usize::from(rule.group_of(initial) == Group::Blue),
            Colouring::Species(species) => species
                .iter()
                .position(|s| s.particles.contains(&i))
                .unwrap_or(0),
        }
    }

    /// The groups' names: the species', or "red" and "blue".
    pub fn group_names(&self) -> Vec<String> {
        match self {
            Colouring::Rule(_) => vec!["red".to_string(), "blue".to_string()],
            Colouring::Species(species) => species.iter().map(|s| s.name.clone()).collect(),
        }
    }

    /// The red/blue rule, for a scene without species.
    pub fn rule(&self) -> Option<ColourRule<D>> {
        match self {
            Colouring::Rule(rule) => Some(*rule),
            Colouring::Species(_) => None,
        }
    }
}

/// The rule of `[colour]`, checked.
pub(super) fn rule<const D: usize>(spec: ColourSpec<D>) -> Result<ColourRule<D>, SceneError> {
    Ok(match spec {
        ColourSpec::Disk { center, radius } => ColourRule::Disk {
            center: finite_point("colour.center", center)?,
            radius: length("colour.radius", radius)?,
        },
        ColourSpec::Above { height } => ColourRule::Above {
            height: finite("colour.height", height)?,
        },
    })
}
