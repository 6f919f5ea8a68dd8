//! `--compare PARAM=V1,V2,...`: the same scene run once per value, so that their energy curves
//! can be laid side by side (the paper's Figure 6: Δt = 0.5 against Δt = 3, and five values of n
//! with time rescaled by n), or across a parameter of the model (the Riesz exponent s, a well's
//! stiffness, ...).

use super::run::{ModelParameter, Overrides};
use super::text::clipped;
use crate::physics::integrator::Method;

/// A `--compare` spec that cannot be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    /// The spec does not say what to compare.
    #[error("--compare {spec:?}: {reason}; expected e.g. dt=0.5,3 or n=500,1000 or integrator=rk4,adaptive or s=0.5,1,1.5")]
    Syntax {
        /// The spec as given (cut short).
        spec: String,
        /// What is wrong with it.
        reason: String,
    },
}

/// One run of a comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Variant {
    /// Entity-path friendly label, e.g. `dt=0.5`.
    pub label: String,
    /// The run's overrides.
    pub overrides: Overrides,
    /// Factor from simulation time to the comparison's time axis.
    pub time_scale: f64,
}

/// The variants and the name of the time axis they share.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// `dt`, `n`, `integrator` or a key of [`ModelParameter::KEYS`].
    pub parameter: String,
    /// The time axis the runs share: `sim_time`, or `rescaled_time` (t/n) for n.
    pub timeline: &'static str,
    /// One run per value.
    pub variants: Vec<Variant>,
}

/// Parses `spec` against the run's own overrides. `scene_n` and `scene_t_end` are the scene's
/// values after overrides: comparing n rescales time by n (the interaction force scales like
/// 1/n, so t/n is the time of a fixed density flow), and each run goes to the same rescaled
/// time t_end/n_scene.
pub fn parse(
    spec: &str,
    base: &Overrides,
    scene_n: usize,
    scene_t_end: f64,
    penalty_k: f64,
    tolerance: f64,
) -> Result<Comparison, CompareError> {
    let syntax = |reason: &str| CompareError::Syntax {
        spec: clipped(spec, 200),
        reason: reason.to_string(),
    };
    let (parameter, values) = spec.split_once('=').ok_or_else(|| syntax("no '='"))?;
    let values: Vec<&str> = values
        .split(',')
        .map(str::trim)
        .filter(|v| !v.is_empty())
        .collect();
    if values.len() < 2 {
        return Err(syntax("give at least two values"));
    }
    let mut variants = Vec::with_capacity(values.len());
    let timeline = match parameter.trim() {
        "dt" => {
            for v in &values {
                let dt: f64 = v.parse().map_err(|_| syntax("dt values must be numbers"))?;
                variants.push(Variant {
                    label: format!("dt={v}"),
                    overrides: Overrides {
                        dt: Some(dt),
                        ..*base
                    },
                    time_scale: 1.0,
                });
            }
            "sim_time"
        }
        "n" => {
            for v in &values {
                let n: usize = v
                    .parse()
                    .map_err(|_| syntax("n values must be whole numbers"))?;
                if n < 2 {
                    return Err(syntax("every n must be at least 2"));
                }
                variants.push(Variant {
                    label: format!("n={v}"),
                    overrides: Overrides {
                        n: Some(n),
                        t_end: Some(scene_t_end * n as f64 / scene_n as f64),
                        ..*base
                    },
                    time_scale: 1.0 / n as f64,
                });
            }
            "rescaled_time"
        }
        "integrator" => {
            for v in &values {
                let method = Method::from_name(v, penalty_k, tolerance).ok_or_else(|| {
                    syntax(&format!("integrators are {}", Method::NAMES.join(", ")))
                })?;
                variants.push(Variant {
                    label: format!("integrator={v}"),
                    overrides: Overrides {
                        method: Some(method),
                        ..*base
                    },
                    time_scale: 1.0,
                });
            }
            "sim_time"
        }
        key => {
            let parameter = ModelParameter::from_key(key).ok_or_else(|| {
                syntax(&format!(
                    "the parameter must be dt, n, integrator or one of the model's {}",
                    ModelParameter::KEYS.join(", ")
                ))
            })?;
            for v in &values {
                let value: f64 = v
                    .parse()
                    .map_err(|_| syntax(&format!("{key} values must be numbers")))?;
                variants.push(Variant {
                    label: format!("{key}={v}"),
                    overrides: Overrides {
                        model: Some((parameter, value)),
                        ..*base
                    },
                    time_scale: 1.0,
                });
            }
            "sim_time"
        }
    };
    for (k, variant) in variants.iter().enumerate() {
        if let Some(same) = variants[..k]
            .iter()
            .find(|v| v.overrides == variant.overrides)
        {
            return Err(syntax(&format!(
                "{} and {} are the same run; give distinct values",
                same.label, variant.label
            )));
        }
    }
    Ok(Comparison {
        parameter: parameter.trim().to_string(),
        timeline,
        variants,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn n_comparisons_rescale_time_and_horizon() {
        let c = parse(
            "n=500,3000",
            &Overrides::default(),
            3000,
            3000.0,
            100.0,
            1e-6,
        )
        .unwrap();
        assert_eq!(c.timeline, "rescaled_time");
        assert_eq!(c.variants[0].overrides.t_end, Some(500.0));
        assert_eq!(c.variants[0].time_scale, 1.0 / 500.0);
        assert_eq!(c.variants[1].label, "n=3000");
    }

    #[test]
    fn model_parameters_compare_on_the_simulation_time() {
        let c = parse("s=0.5,1,1.5", &Overrides::default(), 10, 1.0, 1.0, 1.0).unwrap();
        assert_eq!(c.timeline, "sim_time");
        let values: Vec<_> = c.variants.iter().map(|v| v.overrides.model).collect();
        assert_eq!(
            values,
            [0.5, 1.0, 1.5].map(|s| Some((ModelParameter::S, s)))
        );
        assert_eq!(c.variants[2].label, "s=1.5");
    }

    #[test]
    fn malformed_specs_are_rejected() {
        for spec in [
            "dt",
            "dt=0.5",
            "dt=a,b",
            "m=1,2",
            "s=a,1",
            "s=1,1.0",
            "dt=0.5,.5",
            "n=1,5",
            "integrator=rk4,rk5",
        ] {
            assert!(
                parse(spec, &Overrides::default(), 10, 1.0, 1.0, 1.0).is_err(),
                "{spec}"
            );
        }
    }
}
