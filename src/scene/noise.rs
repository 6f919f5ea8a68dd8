//! `[noise]`, the species' own temperatures and `--temperature`: the temperature of every
//! particle.

use super::error::{invalid, SceneError};
use super::file::{NoiseSpec, SpeciesSpec};
use super::run::Overrides;
use super::text::clipped;
use super::walls::SceneWalls;
use crate::physics::noise::Noise;
use crate::physics::num::{Approx, Num};
use crate::physics::RunParams;

/// The temperatures T ≥ 0 of the scene: `--temperature` for every particle if given, else a
/// species' own `temperature`, else `[noise]`'s, else 0.
pub(super) fn noise<const D: usize>(
    spec: Option<&NoiseSpec>,
    species: Option<&[SpeciesSpec<D>]>,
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

/// One step's noise must not carry a particle farther than Ω is wide: an rms displacement
/// √(2TΔt) beyond the widest gap between the walls leaves no wall to resolve. Where Ω has no
/// width (a half-plane), steps a hundred million times the walls' coordinates are refused
/// instead: the coordinates then lose the digits that say which side of a wall a particle is on.
pub(super) fn check_resolution<const D: usize>(
    noise: &Noise,
    run: &RunParams,
    domain: &impl SceneWalls<D>,
) -> Result<(), SceneError> {
    if !noise.is_on() {
        return Ok(());
    }
    let temperature = noise.max_temperature();
    let spread = (2.0 * temperature * run.dt).sqrt();
    let (lo, hi) = domain.finite_bounding_box();
    let (limit, what) = match domain.width() {
        Some(width) => (width, format!("farther than Ω is wide ({})", Approx(width))),
        None => {
            let scale = lo.abs().max().max(hi.abs().max()).max(1.0);
            (
                COORDINATE_DIGITS * scale,
                format!(
                    "a hundred million times the walls' coordinates ({}), where positions lose the digits that place them against a wall",
                    Approx(scale)
                ),
            )
        }
    };
    if spread > limit {
        return Err(invalid(
            "temperature",
            format!(
                "T = {} with Δt = {} moves a particle √(2TΔt) = {} in one step, {what}; the steps cannot resolve the walls: take Δt ≤ {} (a tenth of that per step) or a lower T",
                Num(temperature),
                Num(run.dt),
                Approx(spread),
                Approx((0.1 * limit).powi(2) / (2.0 * temperature))
            ),
        ));
    }
    Ok(())
}

/// How many times the walls' coordinates a step may be where Ω has no width: a step of 10⁸ keeps
/// 8 of the 16 digits of the positions for the wall.
const COORDINATE_DIGITS: f64 = 1e8;
