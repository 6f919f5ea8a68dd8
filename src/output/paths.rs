//! Entity paths of a recording, shared with the tests that read recordings back.

/// Origin of the 2D view.
pub const WORLD: &str = "world";
/// The plane of Ω with x₂ pointing up (the 2D view itself draws y downwards, like images).
pub const DOMAIN: &str = "world/domain";
/// ∂Ω as line strips.
pub const BOUNDARY: &str = "world/domain/boundary";
/// All particles as one `Points2D`.
pub const PARTICLES: &str = "world/domain/particles";
/// Halos behind the particles on ∂Ω, coloured by contact state.
pub const CONTACTS: &str = "world/domain/contacts";
/// E(X), every step.
pub const ENERGY: &str = "energy";
/// Particles on ∂Ω, every step.
pub const ON_BOUNDARY: &str = "contacts/on_boundary";
/// Attach events in the step.
pub const ATTACHED: &str = "contacts/attached";
/// Detach events in the step.
pub const DETACHED: &str = "contacts/detached";
/// Largest F·ν among sliding particles: how hard the walls push back.
pub const MAX_PUSH: &str = "diagnostics/max_push";
/// Distance of the closest pair.
pub const CLOSEST: &str = "diagnostics/closest_distance";
/// Largest displacement in the last step over the closest distance: near 1, the explicit
/// step no longer resolves the closest pair and a blow-up is near.
pub const STEP_OVER_CLOSEST: &str = "diagnostics/step_over_closest_distance";
/// The step size that led to this step (the adaptive integrator's accepted Δt).
pub const DT: &str = "diagnostics/dt";
/// Attempts the adaptive integrator rejected before the step.
pub const REJECTED: &str = "diagnostics/rejected_steps";
/// E(step) − E(step − 1).
pub const ENERGY_CHANGE: &str = "diagnostics/energy_change";
/// Attach and detach events, energy rises: one line each.
pub const EVENTS: &str = "events";
/// `--compare`: one energy series per run.
pub const COMPARE: &str = "compare";
/// `--compare`: one summary line per run.
pub const COMPARE_LOG: &str = "compare_runs";
/// `--arrows`: the force F near the wall.
pub const FORCE_ARROWS: &str = "world/domain/arrows/force";
/// `--arrows`: the projected velocity P(x, F) near the wall.
pub const VELOCITY_ARROWS: &str = "world/domain/arrows/velocity";
/// `--track`: trajectories, `world/domain/tracks/<id>`.
pub const TRACKS: &str = "world/domain/tracks";
/// `--track`: per-step scalars, `tracks/<id>/distance_to_wall` and `tracks/<id>/f_dot_nu`.
pub const TRACKS_SERIES: &str = "tracks";
/// `--ensemble`: the density profile over the realisations, a bar chart per logged step.
pub const ENSEMBLE_DENSITY: &str = "ensemble/density";
/// `--ensemble`: the fraction of particles on ∂Ω, `mean`, `low` and `high` (the 95 % band).
pub const ENSEMBLE_WALL_FRACTION: &str = "ensemble/wall_fraction";
/// `--ensemble`: the fraction of particles within the wall layer (one bin of the profile) of ∂Ω,
/// `mean`, `low` and `high`.
pub const ENSEMBLE_LAYER_FRACTION: &str = "ensemble/layer_fraction";
/// `--ensemble`: the parent of the two fractions, which share a view.
pub const ENSEMBLE: &str = "ensemble";
/// `--ensemble`: the mean energy, `mean`, `low` and `high` (the 95 % band).
pub const ENSEMBLE_ENERGY: &str = "ensemble/energy";
/// Origin of the 3D view of a scene in space (x₃ up).
pub const SPACE: &str = "space";
/// The walls of a scene in space, as a wireframe of meridians and parallels (or, for an
/// extrusion, of cross-sections and lines along x₃).
pub const SPACE_WALLS: &str = "space/walls";
/// All particles of a scene in space as one `Points3D`.
pub const SPACE_PARTICLES: &str = "space/particles";
/// Halos behind the particles on ∂Ω in space.
pub const SPACE_CONTACTS: &str = "space/contacts";
/// Origin of the 2D view of a slab through a scene in space.
pub const SLAB: &str = "slab";
/// The slab's plane, with its second coordinate pointing up.
pub const SLAB_PLANE: &str = "slab/plane";
/// The walls' cut by the slab's plane: the section of the outer solid and the obstacles.
pub const SLAB_WALLS: &str = "slab/plane/walls";
/// The particles within the slab, in the slab's coordinates.
pub const SLAB_PARTICLES: &str = "slab/plane/particles";
/// `--arrows` in space: the force F near the wall.
pub const SPACE_FORCE_ARROWS: &str = "space/arrows/force";
/// `--arrows` in space: the projected velocity P(x, F) near the wall.
pub const SPACE_VELOCITY_ARROWS: &str = "space/arrows/velocity";
/// `--track` in space: trajectories, `space/tracks/<id>`.
pub const SPACE_TRACKS: &str = "space/tracks";
