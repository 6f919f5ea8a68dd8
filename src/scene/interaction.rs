//! `[interaction]`: the pair law with its parameters, and with species the strength matrix and
//! `[[interaction.pair]]` exceptions, checked into an [`Interaction`]. Every message names the
//! key it is about.

use super::error::{invalid, SceneError};
use super::file::{InteractionSpec, LawName, LawSpec};
use super::run::{ModelParameter, Overrides};
use crate::physics::interaction::{Interaction, Law, LawError, PairTerm, TableError};

/// The parameters each law takes, by key.
fn accepted(law: LawName) -> &'static [&'static str] {
    match law {
        LawName::Riesz => &["s"],
        LawName::Log => &[],
        LawName::Yukawa => &["lambda"],
        LawName::Gaussian => &["epsilon", "sigma"],
        LawName::AttractRepel => &["a", "b"],
    }
}

fn law_key(law: LawName) -> &'static str {
    match law {
        LawName::Riesz => "riesz",
        LawName::Log => "log",
        LawName::Yukawa => "yukawa",
        LawName::Gaussian => "gaussian",
        LawName::AttractRepel => "attract-repel",
    }
}

/// The law of `spec` (at `section`, e.g. `interaction` or `interaction.pair #1`), with the
/// override's parameter applied where the law has it.
pub(super) fn law(spec: &LawSpec, section: &str, overrides: &Overrides) -> Result<Law, SceneError> {
    let given = [
        ("s", spec.s),
        ("lambda", spec.lambda),
        ("epsilon", spec.epsilon),
        ("sigma", spec.sigma),
        ("a", spec.a),
        ("b", spec.b),
    ];
    let takes = accepted(spec.law);
    for (key, value) in given {
        if value.is_some() && !takes.contains(&key) {
            return Err(invalid(
                format!("{section}.{key}"),
                format!(
                    "the {} law has no parameter {key} (it takes {})",
                    law_key(spec.law),
                    if takes.is_empty() {
                        "none".to_string()
                    } else {
                        takes.join(", ")
                    }
                ),
            ));
        }
    }
    let required = |key: &str, value: Option<f64>| {
        value.ok_or_else(|| {
            invalid(
                format!("{section}.{key}"),
                format!("the {} law needs {key}", law_key(spec.law)),
            )
        })
    };
    let mut law = match spec.law {
        LawName::Riesz => Law::Riesz {
            s: spec.s.unwrap_or(1.0),
        },
        LawName::Log => Law::Log,
        LawName::Yukawa => Law::Yukawa {
            length: required("lambda", spec.lambda)?,
        },
        LawName::Gaussian => Law::Gaussian {
            strength: spec.epsilon.unwrap_or(1.0),
            width: required("sigma", spec.sigma)?,
        },
        LawName::AttractRepel => Law::AttractRepel {
            a: required("a", spec.a)?,
            b: required("b", spec.b)?,
        },
    };
    if let Some((parameter, value)) = overrides.model {
        apply(&mut law, parameter, value);
    }
    law.validate().map_err(|e| match e {
        LawError::Parameter { parameter, .. } => {
            let key = match parameter {
                "length" => "lambda",
                "strength" => "epsilon",
                "width" => "sigma",
                other => other,
            };
            let reason = e.to_string().replacen(parameter, key, 1);
            invalid(format!("{section}.{key}"), reason)
        }
    })?;
    Ok(law)
}

/// Sets `parameter` of `law` to `value` where the law has it; whether it did.
fn apply(law: &mut Law, parameter: ModelParameter, value: f64) -> bool {
    match (law, parameter) {
        (Law::Riesz { s }, ModelParameter::S) => *s = value,
        (Law::Yukawa { length }, ModelParameter::Lambda) => *length = value,
        (Law::Gaussian { strength, .. }, ModelParameter::Epsilon) => *strength = value,
        (Law::Gaussian { width, .. }, ModelParameter::Sigma) => *width = value,
        (Law::AttractRepel { a, .. }, ModelParameter::A) => *a = value,
        (Law::AttractRepel { b, .. }, ModelParameter::B) => *b = value,
        _ => return false,
    }
    true
}

/// Whether some law of the section has the parameter (so that a comparison over it means
/// something).
pub(super) fn has_parameter(spec: Option<&InteractionSpec>, parameter: ModelParameter) -> bool {
    let mut laws = vec![spec.map(InteractionSpec::law_spec).unwrap_or_default()];
    if let Some(pairs) = spec.and_then(|s| s.pair.as_ref()) {
        laws.extend(pairs.iter().map(|p| p.law_spec()));
    }
    laws.iter().any(|l| {
        let mut law = match l.law {
            LawName::Riesz => Law::Riesz { s: 1.0 },
            LawName::Log => Law::Log,
            LawName::Yukawa => Law::Yukawa { length: 1.0 },
            LawName::Gaussian => Law::Gaussian {
                strength: 1.0,
                width: 1.0,
            },
            LawName::AttractRepel => Law::AttractRepel { a: 2.0, b: 0.0 },
        };
        apply(&mut law, parameter, 1.0)
    })
}

/// The interaction: one species under the section's law, or the species of `counts` (named
/// `names`) with the strength matrix and the pair exceptions.
pub(super) fn interaction(
    spec: Option<&InteractionSpec>,
    species: Option<(&[String], Vec<usize>)>,
    overrides: &Overrides,
) -> Result<Interaction, SceneError> {
    let default = InteractionSpec::default();
    let spec = spec.unwrap_or(&default);
    let base = law(&spec.law_spec(), "interaction", overrides)?;
    let Some((names, counts)) = species else {
        if spec.strength.is_some() {
            return Err(invalid(
                "interaction.strength",
                "a strength matrix needs [[species]]; without species scale the law instead",
            ));
        }
        if spec.pair.is_some() {
            return Err(invalid(
                "interaction.pair",
                "pair laws name two [[species]], and this scene has none",
            ));
        }
        return Ok(Interaction::single(base));
    };
    let k = names.len();
    let strengths = match &spec.strength {
        Some(rows) => {
            for (r, row) in rows.iter().enumerate() {
                if row.len() != k || rows.len() != k {
                    return Err(invalid(
                        "interaction.strength",
                        format!(
                            "must be {k} × {k}, one row and one column per species; it has {} rows{}",
                            rows.len(),
                            if row.len() != k {
                                format!(", and row {} has {} entries", r + 1, row.len())
                            } else {
                                String::new()
                            }
                        ),
                    ));
                }
            }
            if rows.is_empty() {
                return Err(invalid(
                    "interaction.strength",
                    format!("must be {k} × {k}, one row and one column per species; it is empty"),
                ));
            }
            rows.clone()
        }
        None => vec![vec![1.0; k]; k],
    };
    let mut laws = vec![vec![base; k]; k];
    // Which entry set each pair's law, so that a second one for the same pair is refused.
    let mut set_by: Vec<Vec<Option<usize>>> = vec![vec![None; k]; k];
    for (p, pair) in spec.pair.iter().flatten().enumerate() {
        let section = format!("interaction.pair #{}", p + 1);
        let index = |name: &String| {
            names.iter().position(|n| n == name).ok_or_else(|| {
                invalid(
                    format!("{section}.species"),
                    format!(
                        "there is no species {name:?}; the species are {}",
                        names
                            .iter()
                            .map(|n| format!("{n:?}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })
        };
        let (a, b) = (index(&pair.species[0])?, index(&pair.species[1])?);
        if let Some(earlier) = set_by[a][b] {
            return Err(invalid(
                format!("{section}.species"),
                format!(
                    "interaction.pair #{} already gives the law between {:?} and {:?}; give each pair of species one law",
                    earlier + 1,
                    names[a],
                    names[b]
                ),
            ));
        }
        set_by[a][b] = Some(p);
        set_by[b][a] = Some(p);
        let pair_law = law(&pair.law_spec(), &section, overrides)?;
        laws[a][b] = pair_law;
        laws[b][a] = pair_law;
    }
    let terms = (0..k)
        .map(|a| {
            (0..k)
                .map(|b| PairTerm {
                    law: laws[a][b],
                    strength: strengths[a][b],
                })
                .collect()
        })
        .collect();
    Interaction::species(counts, terms).map_err(|e| {
        let field = match &e {
            TableError::Law { .. } => "interaction.pair",
            TableError::EmptySpecies { .. } => "species.count",
            _ => "interaction.strength",
        };
        invalid(field, e.to_string())
    })
}
