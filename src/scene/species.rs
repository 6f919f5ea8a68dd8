//! `[[species]]`: named groups of particles, each with its count, initial data and colour.
//! Particles are numbered species after species, in the file's order.

use super::colour::SpeciesLook;
use super::error::{invalid, SceneError};
use super::file::{InitialSpec, SpeciesSpec};
use super::initial;
use super::text::{clipped, QUOTED_LINE_CHARS};
use crate::physics::geometry::BoundaryQuery;
use crate::physics::Initial;

/// Species names longer than this are refused: they label the legend.
const MAX_NAME_CHARS: usize = 40;

/// Distinct colours for the first species without their own, after the paper's red and blue.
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

/// The default colour of species k: the palette, then hues a golden angle apart (each new
/// one far from all before it), so that no two species look alike.
fn species_colour(k: usize) -> [u8; 3] {
    if let Some(rgb) = SPECIES_PALETTE.get(k) {
        return *rgb;
    }
    let hue = ((k - SPECIES_PALETTE.len()) as f64 * 0.618_033_988_749_895 + 0.13).fract() * 6.0;
    // Saturation 0.75 and value 0.9, as HSV.
    let (value, chroma) = (0.9, 0.9 * 0.75);
    let x = chroma * (1.0 - (hue % 2.0 - 1.0).abs());
    let (r, g, b) = match hue as u32 {
        0 => (chroma, x, 0.0),
        1 => (x, chroma, 0.0),
        2 => (0.0, chroma, x),
        3 => (0.0, x, chroma),
        4 => (x, 0.0, chroma),
        _ => (chroma, 0.0, x),
    };
    let base = value - chroma;
    [r, g, b].map(|c| ((c + base) * 255.0).round() as u8)
}

/// The species checked: names, counts, how each starts and how each is drawn.
pub(super) struct Species<const D: usize> {
    pub(super) names: Vec<String>,
    pub(super) counts: Vec<usize>,
    pub(super) initial: Initial<D>,
    pub(super) looks: Vec<SpeciesLook>,
}

/// Rescales the species counts to add up to `n` (the `--n` override), keeping their proportions:
/// each gets its share rounded down, and the particles left over go to the largest remainders
/// (ties to the earlier species), so that the same file and `n` always give the same counts.
/// Every species keeps at least one particle.
pub(super) fn scale_counts<const D: usize>(
    specs: &mut [SpeciesSpec<D>],
    n: usize,
) -> Result<(), SceneError> {
    let total: u128 = specs.iter().map(|s| s.count as u128).sum();
    if specs.iter().any(|s| s.count == 0) {
        // The counts themselves are refused, with the species named, by `species`.
        return Ok(());
    }
    if let Some(k) = specs
        .iter()
        .position(|s| matches!(s.initial, InitialSpec::Points { .. }))
    {
        return Err(invalid(
            "n",
            format!(
                "cannot rescale the species counts to {n}: species #{} lists its initial positions, so its count is theirs; change the counts in [[species]] instead",
                k + 1
            ),
        ));
    }
    if n < specs.len() {
        return Err(invalid(
            "n",
            format!(
                "is {n}, fewer than the {} species of this scene: every species needs a particle",
                specs.len()
            ),
        ));
    }
    let shares: Vec<(usize, u128)> = specs
        .iter()
        .map(|s| {
            let exact = s.count as u128 * n as u128;
            ((exact / total) as usize, exact % total)
        })
        .collect();
    let mut counts: Vec<usize> = shares.iter().map(|&(whole, _)| whole).collect();
    let mut order: Vec<usize> = (0..specs.len()).collect();
    order.sort_by(|&a, &b| shares[b].1.cmp(&shares[a].1).then(a.cmp(&b)));
    let left_over = n - counts.iter().sum::<usize>();
    for &k in order.iter().take(left_over) {
        counts[k] += 1;
    }
    // A species whose share rounds to nothing borrows one particle from the largest.
    while let Some(empty) = counts.iter().position(|&c| c == 0) {
        let largest = (0..counts.len())
            .max_by_key(|&k| (counts[k], usize::MAX - k))
            .unwrap_or(0);
        counts[largest] -= 1;
        counts[empty] = 1;
    }
    for (spec, count) in specs.iter_mut().zip(counts) {
        spec.count = count;
    }
    Ok(())
}

/// Checks `[[species]]`: at least one, unique non-empty names, positive counts, valid initial
/// data for each count.
pub(super) fn species<const D: usize>(
    specs: Vec<SpeciesSpec<D>>,
    domain: &impl BoundaryQuery<D>,
) -> Result<Species<D>, SceneError> {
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
            rgb: spec.colour.unwrap_or_else(|| species_colour(k)),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_species_of_many_gets_its_own_colour() {
        let colours: Vec<[u8; 3]> = (0..40).map(species_colour).collect();
        for (a, ca) in colours.iter().enumerate() {
            for cb in &colours[..a] {
                let distance: i32 = ca
                    .iter()
                    .zip(cb)
                    .map(|(&x, &y)| (x as i32 - y as i32).abs())
                    .sum();
                assert!(distance > 12, "species {a}: {ca:?} is too close to {cb:?}");
            }
        }
    }
}
