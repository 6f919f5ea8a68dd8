//! The checks every number of a scene goes through: finite, positive, within the range the wall
//! geometry resolves.

use super::error::{invalid, SceneError};
use crate::physics::num::Num;
use crate::physics::vectors::Vector;

/// `value`, when it is finite.
pub(super) fn finite(field: &str, value: f64) -> Result<f64, SceneError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(invalid(
            field,
            format!("{} is not a finite number", Num(value)),
        ))
    }
}

/// `value`, when it is finite and positive.
pub(super) fn positive(field: &str, value: f64) -> Result<f64, SceneError> {
    if finite(field, value)? > 0.0 {
        Ok(value)
    } else {
        Err(invalid(
            field,
            format!("must be positive, got {}", Num(value)),
        ))
    }
}

/// Coordinates beyond this are refused: the geometry's tolerances are absolute (1e-9 for joints,
/// 1e-10 for being on the wall), and f64 has about 16 digits, so larger coordinates leave the
/// walls without the digits those tolerances need (a unit circle centred at 1e17 is a point).
pub const MAX_COORDINATE: f64 = 1e6;

/// Wall radii and fillets below this cannot be resolved next to the geometry's tolerances either.
pub const MIN_WALL_LENGTH: f64 = 1e-6;

/// `p` as a vector, when every component is finite.
pub(super) fn finite_vector<const D: usize>(
    field: &str,
    p: [f64; D],
) -> Result<Vector<D>, SceneError> {
    for c in p {
        finite(field, c)?;
    }
    Ok(Vector::<D>::from(p))
}

/// A point of the plane (or of space): finite and within ±[`MAX_COORDINATE`].
pub(super) fn finite_point<const D: usize>(
    field: &str,
    p: [f64; D],
) -> Result<Vector<D>, SceneError> {
    let v = finite_vector(field, p)?;
    if v.amax() > MAX_COORDINATE {
        let shown: Vec<String> = p.iter().map(|&c| Num(c).to_string()).collect();
        return Err(invalid(
            field,
            format!(
                "({}) is farther out than ±{MAX_COORDINATE:e}, beyond the precision of the wall geometry",
                shown.join(", ")
            ),
        ));
    }
    Ok(v)
}

/// A length in the plane: positive and at most [`MAX_COORDINATE`].
pub(super) fn length(field: &str, value: f64) -> Result<f64, SceneError> {
    if positive(field, value)? > MAX_COORDINATE {
        return Err(invalid(
            field,
            format!(
                "{} is longer than {MAX_COORDINATE:e}, beyond the precision of the wall geometry",
                Num(value)
            ),
        ));
    }
    Ok(value)
}

/// A wall radius or fillet: a [`length`] of at least [`MIN_WALL_LENGTH`].
pub(super) fn wall_length(field: &str, value: f64) -> Result<f64, SceneError> {
    if length(field, value)? < MIN_WALL_LENGTH {
        return Err(invalid(
            field,
            format!(
                "{} is shorter than {MIN_WALL_LENGTH:e}, below the precision of the wall geometry",
                Num(value)
            ),
        ));
    }
    Ok(value)
}
