//! `[noise]`, the species' own temperatures and `--temperature`: the temperature of every
//! particle.

use super::error::{invalid, SceneError};
use super::file::{NoiseSpec, SpeciesSpec};
use super::run::Overrides;
use super::text::clipped;
use crate::physics::noise::Noise;
use crate::physics::num::Num;

/// The temperatures T ≥ 0 of the scene: `--temperature` for every particle if given, else a
/// species' own `temperature`, else `[noise]`'s, else 0.
pub(super) fn noise(
    spec: Option<&NoiseSpec>,
    species: Option<&[SpeciesSpec]>,
    overrides: &Overrides,
) -> Result<Noise, SceneError> {
    let (base, key) = match (overrides.temperature, spec) {
        (Some(t), _) => (t, "temperature".to_string()),
        (None, Some(spec)) => (spec.temperature, "noise.temperature".to_string()),
        (None, None) => (0.0, String::new()),
    };
    check(base, &key)?;
    let Some(species) = species.filter(|_| overrides.temperature.is_none()) else {
        return Ok(if base > 0.0 {
            Noise::uniform(base)
        } else {
            Noise::off()
        });
    };
    let temperatures = species
        .iter()
        .map(|s| match s.temperature {
            Some(t) => check(
                t,
                &format!("species {:?}: temperature", clipped(&s.name, 40)),
            )
            .map(|()| t),
            None => Ok(base),
        })
        .collect::<Result<Vec<f64>, SceneError>>()?;
    Ok(if temperatures.iter().any(|&t| t > 0.0) {
        Noise::per_species(temperatures)
    } else {
        Noise::off()
    })
}

/// A temperature must be a finite number ≥ 0.
fn check(temperature: f64, key: &str) -> Result<(), SceneError> {
    if temperature.is_finite() && temperature >= 0.0 {
        Ok(())
    } else {
        Err(invalid(
            key,
            format!(
                "is {}; a temperature is a finite number ≥ 0 (0 for no noise)",
                Num(temperature)
            ),
        ))
    }
}
