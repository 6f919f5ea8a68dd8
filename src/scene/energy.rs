//! The energy's part of a scene: the interaction, the pair summation (`forces`, `theta`,
//! `degree`), `[drive]` and `[well]`.

use super::error::{invalid, SceneError};
use super::file::{DriveSpec, Normalisation, RunSpec, WellSpec};
use super::run::{ModelParameter, Overrides};
use super::values::{finite, finite_point, finite_vector, positive};
use crate::physics::energy::Energy;
use crate::physics::interaction::{Drive, Field, Interaction, Oscillation, Well};
use crate::physics::num::Num;
use crate::physics::pairs::{tree, ForcesChoice};

/// Interpolation degrees beyond this gain nothing in f64 (the error at 16 is already near
/// round-off) and cost (p+1)² kernel evaluations per far cluster.
const MAX_DEGREE: usize = 16;

/// The weight of a term normalised per particle (1) or as in the paper (1/n).
fn weight(normalisation: Normalisation, n: usize) -> f64 {
    match normalisation {
        Normalisation::PerParticle => 1.0,
        Normalisation::Paper => 1.0 / n as f64,
    }
}

/// `[drive]`, with an oscillating part when `amplitude` and `angular_frequency` are given.
fn drive<const D: usize>(
    spec: DriveSpec<D>,
    overrides: &Overrides,
    n: usize,
) -> Result<Drive<D>, SceneError> {
    let force = finite_vector("drive.force", spec.force)?;
    let frequency = match overrides.model {
        Some((ModelParameter::AngularFrequency, value)) => Some(value),
        _ => spec.angular_frequency,
    };
    let oscillation = match (spec.amplitude, frequency) {
        (Some(amplitude), Some(omega)) => {
            let angular_frequency = finite("drive.angular_frequency", omega)?;
            if angular_frequency < 0.0 {
                return Err(invalid(
                    "drive.angular_frequency",
                    format!("must be at least 0, got {}", Num(angular_frequency)),
                ));
            }
            Some(Oscillation {
                amplitude: finite_vector("drive.amplitude", amplitude)?,
                angular_frequency,
                phase: finite("drive.phase", spec.phase.unwrap_or(0.0))?,
            })
        }
        (None, None) if spec.phase.is_none() => None,
        (Some(_), None) => {
            return Err(invalid(
                "drive.angular_frequency",
                "an oscillating drive (amplitude) needs its angular_frequency ω",
            ))
        }
        _ => {
            return Err(invalid(
                "drive.amplitude",
                "angular_frequency and phase describe the oscillating part f₁ sin(ωt + φ): give its amplitude f₁ too",
            ))
        }
    };
    Ok(Drive {
        force,
        oscillation,
        weight: weight(spec.normalisation, n),
    })
}

/// `[well]`; the mean-field normalisation 1/n unless the file says otherwise.
fn well<const D: usize>(
    spec: WellSpec<D>,
    overrides: &Overrides,
    n: usize,
) -> Result<Well<D>, SceneError> {
    let stiffness = match overrides.model {
        Some((ModelParameter::Stiffness, value)) => value,
        _ => spec.stiffness,
    };
    Ok(Well {
        stiffness: positive("well.stiffness", stiffness)?,
        centre: finite_point("well.center", spec.center)?,
        weight: weight(spec.normalisation.unwrap_or(Normalisation::Paper), n),
    })
}

/// The energy: the interaction, the fields, and the pair sums the file or the command line asks
/// for, checked against the laws (the tree for long-range ones, cells for short-range ones).
pub(super) fn energy<const D: usize>(
    spec: &RunSpec,
    interaction: Interaction,
    fields: (Option<DriveSpec<D>>, Option<WellSpec<D>>),
    overrides: &Overrides,
    n: usize,
) -> Result<Energy<D>, SceneError> {
    let forces = overrides.forces.unwrap_or(spec.forces);
    let theta = overrides.theta.or(spec.theta);
    // In space the octree sums every law, short-range ones too: the cell list is planar.
    let space = D == 3;
    let short_range = interaction.is_short_range() && !space;
    let forces_field = if overrides.forces.is_some() {
        "--forces"
    } else {
        "forces"
    };
    match forces {
        ForcesChoice::Cells if space => {
            return Err(invalid(
                forces_field,
                "the cell list is planar so far; in space (dimension = 3) sum the pairs with \"direct\" or \"tree\" (the octree)",
            ))
        }
        ForcesChoice::Tree if short_range => {
            return Err(invalid(
                forces_field,
                "every law of this scene is short-range (the Gaussian core): sum it with forces = \"cells\"",
            ))
        }
        ForcesChoice::Cells if !short_range => {
            return Err(invalid(
                forces_field,
                "the cell list sums only short-range laws (the Gaussian core); this scene's reach farther: use \"tree\" or \"direct\"",
            ))
        }
        _ => {}
    }
    if let Some(theta) = theta {
        if matches!(forces, ForcesChoice::Direct | ForcesChoice::Cells) || short_range {
            return Err(invalid(
                "theta",
                format!(
                    "the opening angle only applies to the tree code, and this scene sums its pairs with {}",
                    if short_range { "cells" } else { "the direct sum" }
                ),
            ));
        }
        if !(0.0..1.0).contains(&theta) {
            return Err(invalid(
                "theta",
                format!(
                    "the tree's opening angle must be in [0, 1), got {}",
                    Num(theta)
                ),
            ));
        }
    }
    if let Some(degree) = spec.degree {
        // The plane has a Cartesian tree code of fixed order for the paper's law; space sums
        // every law with the interpolation treecode.
        if interaction.is_paper() && !space {
            return Err(invalid(
                "degree",
                "the interpolation degree applies to the treecode of laws other than the paper's 1/|x|, whose tree code has a fixed order",
            ));
        }
        if short_range || matches!(forces, ForcesChoice::Direct | ForcesChoice::Cells) {
            return Err(invalid(
                "degree",
                format!(
                    "the interpolation degree only applies to the treecode, and this scene sums its pairs with {}",
                    if short_range { "cells" } else { "the direct sum" }
                ),
            ));
        }
        if !(1..=MAX_DEGREE).contains(&degree) {
            return Err(invalid(
                "degree",
                format!("must be from 1 to {MAX_DEGREE}, got {degree}"),
            ));
        }
    }
    let default_theta = if interaction.is_paper() && !space {
        tree::DEFAULT_THETA
    } else {
        tree::DEFAULT_INTERPOLATION_THETA
    };
    let params = tree::TreeParams {
        theta: theta.unwrap_or(default_theta),
        degree: spec.degree.unwrap_or(tree::DEFAULT_DEGREE),
        ..Default::default()
    };
    let summation = forces.resolve(n, params, short_range);
    let (drive_spec, well_spec) = fields;
    let mut terms = Vec::new();
    if let Some(d) = drive_spec {
        terms.push(Field::Drive(drive(d, overrides, n)?));
    }
    if let Some(w) = well_spec {
        terms.push(Field::Well(well(w, overrides, n)?));
    }
    match overrides.model {
        Some((ModelParameter::AngularFrequency, _))
            if !terms.iter().any(Field::is_time_dependent) =>
        {
            return Err(invalid(
                "angular_frequency",
                "this scene's drive does not oscillate ([drive] has no amplitude)",
            ))
        }
        Some((ModelParameter::Stiffness, _))
            if !terms.iter().any(|f| matches!(f, Field::Well(_))) =>
        {
            return Err(invalid("stiffness", "this scene has no [well]"))
        }
        _ => {}
    }
    Ok(Energy {
        interaction,
        fields: terms,
        summation,
    })
}
