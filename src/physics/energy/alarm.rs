//! When a rise of E is an integrator's artefact. Along the exact flow
//! dE/dt = ∂E/∂t − Σ_i |P(x_i, F_i)|² (paper, Prop. 3.2, with a time-dependent field added), so
//! E never rises when the fields are static, and rises at most by the fields' work ∫ ∂E/∂t dt
//! when they are not.

/// An energy increase larger than this fraction of |E| is more than round-off: the exact flow
/// never increases E (paper, Prop. 3.2), so such a step is an integrator artefact.
pub const ENERGY_RISE_TOLERANCE: f64 = 1e-12;

/// Whether going from `before` to `after` is a real rise of the energy: more than `tolerance`
/// relative to |E| (see [`super::Energy::rise_tolerance`]).
pub fn energy_rose(before: f64, after: f64, tolerance: f64) -> bool {
    energy_rose_beyond(before, after, 0.0, tolerance, 0.0)
}

/// [`energy_rose`] once the rise `allowance` that the fields' work explains is taken off
/// (see [`super::Energy::work_allowance`]), with |E| taken as at least `magnitude_floor` (see
/// [`super::Energy::rise_magnitude_floor`]).
pub fn energy_rose_beyond(
    before: f64,
    after: f64,
    allowance: f64,
    tolerance: f64,
    magnitude_floor: f64,
) -> bool {
    after - before - allowance > tolerance * before.abs().max(after.abs()).max(magnitude_floor)
}
