//! `[[species]]`: named groups of particles, each with its count, initial data and colour.
//! Particles are numbered species after species, in the file's order.

use super::colour::SpeciesLook;
use super::error::{invalid, SceneError};
use super::file::SpeciesSpec;
use super::initial;
use super::text::{clipped, QUOTED_LINE_CHARS};
use crate::physics::geometry::Domain;
use crate::physics::Initial;

/// Species names longer than this are refused: they label the legend.
const MAX_NAME_CHARS: usize = 40;

/// Distinct colours for species without their own, after the paper's red and blue.
pub const SPECIES_PALETTE: [[u8; 3]; 8] = [
    [214, 39, 40],
    [31, 119, 180],
    [255, 127, 14],
    [148, 103, 189],
    [227, 119, 194],
    [140, 86, 75],
    [188, 189, 34],
    [127, 127, 127],
];

/// The species checked: names, counts, how each starts and how each is drawn.
pub(super) struct Species {
    pub(super) names: Vec<String>,
    pub(super) counts: Vec<usize>,
    pub(super) initial: Initial,
    pub(super) looks: Vec<SpeciesLook>,
}

/// Checks `[[species]]`: at least one, unique non-empty names, positive counts, valid initial
/// data for each count.
pub(super) fn species(specs: Vec<SpeciesSpec>, domain: &Domain) -> Result<Species, SceneError> {
    if specs.is_empty() {
        return Err(invalid(
            "species",
            "is empty: give at least one [[species]] or leave the section out",
        ));
    }
    let mut names: Vec<String> = Vec::new();
    let mut counts = Vec::new();
    let mut rules = Vec::new();
    let mut looks = Vec::new();
    let mut start = 0;
    for (k, spec) in specs.into_iter().enumerate() {
        let at = |key: &str| format!("species #{}.{key}", k + 1);
        let name = spec.name.trim().to_string();
        if name.is_empty()
            || name.chars().count() > MAX_NAME_CHARS
            || name.chars().any(char::is_control)
        {
            return Err(invalid(
                at("name"),
                format!(
                    "{:?} cannot label the legend: give 1 to {MAX_NAME_CHARS} printable characters",
                    clipped(&spec.name, QUOTED_LINE_CHARS)
                ),
            ));
        }
        if names.contains(&name) {
            return Err(invalid(
                at("name"),
                format!("{name:?} names two species; give each its own name"),
            ));
        }
        if spec.count == 0 {
            return Err(invalid(at("count"), "must be at least 1"));
        }
        let rule = initial::initial(spec.initial, domain, spec.count).map_err(|e| match e {
            SceneError::Invalid { field, reason } => {
                invalid(format!("species #{}.{field}", k + 1), reason)
            }
            other => other,
        })?;
        looks.push(SpeciesLook {
            name: name.clone(),
            rgb: spec
                .colour
                .unwrap_or(SPECIES_PALETTE[k % SPECIES_PALETTE.len()]),
            particles: start..start + spec.count,
        });
        start += spec.count;
        names.push(name);
        counts.push(spec.count);
        rules.push((spec.count, rule));
    }
    Ok(Species {
        names,
        counts,
        initial: Initial::Species(rules),
        looks,
    })
}
