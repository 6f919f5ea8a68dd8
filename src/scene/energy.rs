//! The energy's part of a scene: the pair summation (`forces`, `theta`) and `[drive]`.

use super::error::{invalid, SceneError};
use super::file::{DriveSpec, Normalisation, RunSpec};
use super::run::Overrides;
use super::values::finite_vector;
use crate::physics::energy::{Drive, Energy};
use crate::physics::num::Num;
use crate::physics::pairs::{tree, ForcesChoice};

/// The energy: the pair sums the file or the command line asks for, and the drive.
pub(super) fn energy(
    spec: &RunSpec,
    drive: Option<DriveSpec>,
    overrides: &Overrides,
    n: usize,
) -> Result<Energy, SceneError> {
    let forces = overrides.forces.unwrap_or(spec.forces);
    let theta = overrides.theta.or(spec.theta);
    if let Some(theta) = theta {
        if forces == ForcesChoice::Direct {
            return Err(invalid(
                "theta",
                "the opening angle only applies to the tree code; use forces = \"tree\" or \"auto\"",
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
    let summation = forces.resolve(n, theta.unwrap_or(tree::DEFAULT_THETA));
    Ok(Energy {
        summation,
        drive: drive
            .map(|d| -> Result<Drive, SceneError> {
                Ok(Drive {
                    force: finite_vector("drive.force", d.force)?,
                    weight: match d.normalisation {
                        Normalisation::PerParticle => 1.0,
                        Normalisation::Paper => 1.0 / n as f64,
                    },
                })
            })
            .transpose()?,
    })
}
