//! A scene validated: its physics as a [`Setup`], and what only the scene knows (its name, its
//! colour groups, how it is drawn). [`SceneFile::into_scene`] checks every section in the order
//! the file has them, so that the first problem is the one reported.

use super::colour::{self, Colouring};
use super::energy;
use super::error::{invalid, SceneError};
use super::file::SceneFile;
use super::initial;
use super::interaction;
use super::noise;
use super::run::{self, ModelParameter, Overrides};
use super::species;
use super::text::{clipped, is_safe_name, QUOTED_LINE_CHARS};
use super::view::{self, ViewSettings};
use super::walls::SceneWalls;
use crate::physics::energy::Energy;
use crate::physics::geometry::{Domain, Domain3};
use crate::physics::interaction::Field;
use crate::physics::num::{Approx, Num};
use crate::physics::{RunParams, Setup};

/// A scene the simulator can run and record: in the plane by default, [`SpaceScene`] in space.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene<W = Domain, const D: usize = 2> {
    /// Short name: the default recording is `<name>.rrd`.
    pub name: String,
    /// One line for `--list-scenes`.
    pub description: String,
    /// The physics.
    pub setup: Setup<W, D>,
    /// Which legend class every particle belongs to.
    pub colours: Colouring<D>,
    /// How it is drawn.
    pub view: ViewSettings,
}

/// A scene in space.
pub type SpaceScene = Scene<Domain3, 3>;

impl SceneFile {
    /// Applies the overrides and validates everything.
    pub fn into_scene(self, overrides: &Overrides) -> Result<Scene, SceneError> {
        self.validated(overrides)
    }
}

impl SceneFile<3> {
    /// Applies the overrides and validates everything, for a scene in space.
    pub fn into_space_scene(self, overrides: &Overrides) -> Result<SpaceScene, SceneError> {
        self.validated(overrides)
    }
}

impl<const D: usize> SceneFile<D> {
    fn validated<W: SceneWalls<D>>(
        mut self,
        overrides: &Overrides,
    ) -> Result<Scene<W, D>, SceneError> {
        let name = self.name.unwrap_or_else(|| "scene".to_string());
        if !is_safe_name(&name) {
            return Err(invalid(
                "name",
                format!(
                    "{:?} cannot name the default recording file <name>.rrd: use letters, digits, '-', '_', '.' and '+' only, not starting with '.' (at most 100 characters)",
                    clipped(&name, QUOTED_LINE_CHARS)
                ),
            ));
        }
        if let (Some(list), Some(n)) = (self.species.as_mut(), overrides.n) {
            species::scale_counts(list, n)?;
        }
        let species_total = self.species.as_ref().map(|list| {
            list.iter()
                .fold(0usize, |total, s| total.saturating_add(s.count))
        });
        let noise = noise::noise(self.noise.as_ref(), self.species.as_deref(), overrides)?;
        let run = run::params(&self.run, overrides, species_total, noise.is_on())?;
        let domain = W::from_file(&self.boundary, &self.surface)?;
        run::check_tolerance(&run, &domain)?;
        noise::check_resolution(&noise, &run, &domain)?;
        if let Some((parameter, _)) = overrides.model {
            let in_fields = matches!(
                parameter,
                ModelParameter::Stiffness | ModelParameter::AngularFrequency
            );
            if !in_fields && !interaction::has_parameter(self.interaction.as_ref(), parameter) {
                return Err(invalid(
                    parameter.key(),
                    "no interaction law of this scene has this parameter",
                ));
            }
        }
        let species = self
            .species
            .map(|list| species::species(list, &domain))
            .transpose()?;
        let interaction = interaction::interaction(
            self.interaction.as_ref(),
            species.as_ref().map(|s| (&s.names[..], s.counts.clone())),
            overrides,
        )?;
        let energy = energy::energy(
            &self.run,
            interaction,
            (self.drive, self.well),
            overrides,
            run.n,
        )?;
        resolves_the_drive(&energy, &run)?;
        let (initial, colours) = match species {
            Some(species) => {
                if self.initial.is_some() {
                    return Err(invalid(
                        "initial",
                        "with [[species]] every species has its own initial data; move [initial] into them",
                    ));
                }
                if self.colour.is_some() {
                    return Err(invalid(
                        "colour",
                        "with [[species]] every species has its own colour; leave [colour] out",
                    ));
                }
                (species.initial, Colouring::Species(species.looks))
            }
            None => {
                let spec = self.initial.ok_or_else(|| {
                    invalid(
                        "initial",
                        "missing: say how the particles start ([initial] or [[species]])",
                    )
                })?;
                let rule = self.colour.ok_or_else(|| {
                    invalid("colour", "missing: say which particles are red ([colour])")
                })?;
                (
                    initial::initial(spec, &domain, run.n)?,
                    Colouring::Rule(colour::rule(rule)?),
                )
            }
        };
        let view = view::settings(&self.view, &domain, &initial, run.n)?;
        Ok(Scene {
            name,
            description: self.description,
            setup: Setup {
                domain,
                energy,
                run,
                initial,
                noise,
            },
            colours,
            view,
        })
    }
}

/// A fixed step must sample an oscillating drive at least twice per period (ω Δt ≤ π):
/// otherwise the steps see an alias of its frequency, and the run follows a different drive.
fn resolves_the_drive<const D: usize>(
    energy: &Energy<D>,
    run: &RunParams,
) -> Result<(), SceneError> {
    if run.method.chooses_its_steps() {
        return Ok(());
    }
    let omega = energy
        .fields
        .iter()
        .map(Field::angular_frequency)
        .fold(0.0, f64::max);
    if omega * run.dt > std::f64::consts::PI {
        return Err(invalid(
            "drive.angular_frequency",
            format!(
                "ω Δt = {} exceeds π: with Δt = {} the steps sample the drive's period 2π/ω = {} fewer than twice and follow an alias of it; take Δt ≤ {} (π/ω), or less for accuracy",
                Approx(omega * run.dt),
                Num(run.dt),
                Approx(2.0 * std::f64::consts::PI / omega),
                Approx(std::f64::consts::PI / omega)
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::integrator::Method;
    use crate::physics::RunParams;

    const DISK: &str = r#"
description = "unit disk"
[run]
n = 50
dt = 0.5
t_end = 10.0
[[boundary]]
shape = "circle"
center = [0.0, 0.0]
radius = 1.0
[initial]
kind = "uniform"
region = { shape = "disk", center = [0.0, 0.0], radius = 1.0 }
separation = 0.05
[colour]
rule = "disk"
center = [0.0, 0.0]
radius = 0.5
"#;

    #[test]
    fn minimal_scene_validates() {
        let scene = SceneFile::parse(DISK, "test")
            .unwrap()
            .into_scene(&Overrides::default())
            .unwrap();
        assert_eq!(scene.setup.run.steps(), 20);
        assert_eq!(scene.setup.initial_positions().unwrap().len(), 50);
    }

    #[test]
    fn unknown_keys_are_rejected_with_their_line() {
        let text = DISK.replace("dt = 0.5", "dt = 0.5\nseperation = 3");
        let err = SceneFile::parse(&text, "test").unwrap_err().to_string();
        assert!(err.contains("seperation"), "{err}");
        assert!(err.contains("line 6"), "{err}");
    }

    #[test]
    fn impossible_run_parameters_are_rejected() {
        let file = SceneFile::parse(DISK, "test").unwrap();
        for (overrides, field) in [
            (
                Overrides {
                    n: Some(1),
                    ..Default::default()
                },
                "n",
            ),
            (
                Overrides {
                    dt: Some(0.0),
                    ..Default::default()
                },
                "dt",
            ),
            (
                Overrides {
                    dt: Some(f64::NAN),
                    ..Default::default()
                },
                "dt",
            ),
            (
                Overrides {
                    dt: Some(20.0),
                    ..Default::default()
                },
                "dt",
            ),
            (
                Overrides {
                    t_end: Some(-1.0),
                    ..Default::default()
                },
                "t_end",
            ),
            (
                Overrides {
                    log_every: Some(0),
                    ..Default::default()
                },
                "log_every",
            ),
        ] {
            let err = file.clone().into_scene(&overrides).unwrap_err();
            assert!(
                matches!(&err, SceneError::Invalid { field: f, .. } if f == field),
                "{overrides:?}: {err}"
            );
        }
    }

    #[test]
    fn uneven_horizon_shortens_the_last_step() {
        let run = RunParams {
            n: 2,
            dt: 0.3,
            t_end: 1.0,
            seed: 0,
            log_every: 1,
            method: Method::Rk4Projection,
            max_steps: crate::physics::DEFAULT_MAX_STEPS,
        };
        assert_eq!(run.steps(), 4);
        assert_eq!(run.clock().time_of(4), 1.0);
    }
}
