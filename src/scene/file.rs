//! The scene file format: TOML, read by serde into these types, which mirror the file's sections
//! and reject unknown keys (a typo is never silently ignored). Nothing here is checked beyond
//! its type; [`SceneFile::into_scene`](crate::scene::SceneFile::into_scene) validates.

use crate::physics::pairs::ForcesChoice;
use serde::{Deserialize, Deserializer};

/// A scene file as written: in the plane (D = 2, the default) or, with `dimension = 3`, in
/// space, where every point and vector has three coordinates.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile<const D: usize = 2> {
    /// Short name; defaults to the file name without extension.
    pub name: Option<String>,
    /// One line for `--list-scenes`.
    pub description: String,
    /// 2 (the default) or 3.
    pub dimension: Option<u64>,
    /// `[run]`: particles, time step, horizon.
    pub run: RunSpec,
    /// `[[boundary]]`: the curves that bound Ω in the plane.
    #[serde(default)]
    pub boundary: Vec<BoundarySpec>,
    /// `[[surface]]`: the surfaces that bound Ω in space.
    #[serde(default)]
    pub surface: Vec<SurfaceSpec>,
    /// `[interaction]`: the pair law (the paper's 1/|x| without it) and, with species, the
    /// strength matrix and the laws of particular pairs.
    pub interaction: Option<InteractionSpec>,
    /// `[drive]`: the linear external potential, constant or oscillating.
    pub drive: Option<DriveSpec<D>>,
    /// `[well]`: the quadratic external potential.
    pub well: Option<WellSpec<D>>,
    /// `[noise]`: the temperature of the thermal noise.
    pub noise: Option<NoiseSpec>,
    /// `[[species]]`: named groups of particles with their own count, initial data and colour.
    pub species: Option<Vec<SpeciesSpec<D>>>,
    /// `[initial]`: how X° is made (without species).
    pub initial: Option<InitialSpec<D>>,
    /// `[colour]`: which particles are red (without species).
    pub colour: Option<ColourSpec<D>>,
    /// `[view]`: how the scene is drawn.
    #[serde(default)]
    pub view: ViewSpec,
}

/// `[run]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Particles (with species: their total, if given).
    pub n: Option<usize>,
    /// Time step.
    pub dt: f64,
    /// Final time.
    pub t_end: f64,
    /// Seed of the random initial data.
    #[serde(default)]
    pub seed: u64,
    /// Positions are logged every this many steps.
    #[serde(default = "default_log_every")]
    pub log_every: u64,
    /// How the pair sums are computed: "auto" (by n), "direct" or "tree".
    #[serde(default, deserialize_with = "forces_choice")]
    pub forces: ForcesChoice,
    /// The tree code's opening angle θ in [0, 1).
    pub theta: Option<f64>,
    /// The interpolation degree of the treecode for laws other than the paper's.
    pub degree: Option<usize>,
}

fn default_log_every() -> u64 {
    10
}

/// A [`ForcesChoice`] by the names it defines, with serde's message for any other.
fn forces_choice<'de, D: Deserializer<'de>>(deserializer: D) -> Result<ForcesChoice, D::Error> {
    let name = String::deserialize(deserializer)?;
    ForcesChoice::from_name(&name)
        .ok_or_else(|| serde::de::Error::unknown_variant(&name, ForcesChoice::NAMES))
}

/// A list of exactly N items: toml reads `[T; N]` from the first N items of a longer list and
/// ignores the rest, and an ignored coordinate is a typo the user never hears of.
fn exactly<'de, D, T, const N: usize>(deserializer: D) -> Result<[T; N], D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    let items = Vec::<T>::deserialize(deserializer)?;
    let len = items.len();
    items.try_into().map_err(|_| {
        serde::de::Error::invalid_length(len, &format!("{N} elements in sequence").as_str())
    })
}

/// A list of points of exactly N coordinates each.
fn points<'de, D, const N: usize>(deserializer: D) -> Result<Vec<[f64; N]>, D::Error>
where
    D: Deserializer<'de>,
{
    #[derive(Deserialize)]
    #[serde(transparent)]
    struct Point<const N: usize>(#[serde(deserialize_with = "exactly")] [f64; N]);
    let list = Vec::<Point<N>>::deserialize(deserializer)?;
    Ok(list.into_iter().map(|Point(p)| p).collect())
}

/// [`exactly`] for an optional key.
fn exactly_if_given<'de, D, T, const N: usize>(deserializer: D) -> Result<Option<[T; N]>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de>,
{
    exactly(deserializer).map(Some)
}

/// What a closed curve (or a wall) is to Ω.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum RoleSpec {
    /// Ω lies inside.
    #[default]
    Outer,
    /// Ω lies outside: an obstacle.
    Hole,
    /// An unbounded wall (a path with infinite ends).
    Wall,
}

/// Which side of a wall Ω is on, walking along it.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SideSpec {
    /// On the left.
    #[default]
    Left,
    /// On the right.
    Right,
}

/// How a path ends.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum EndsSpec {
    /// It closes on its start (with a straight edge if needed).
    #[default]
    Closed,
    /// Its first and last edges continue to infinity.
    Infinite,
}

/// `[[boundary]]`: one curve.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "shape", rename_all = "kebab-case", deny_unknown_fields)]
pub enum BoundarySpec {
    /// A circle; `role` says whether Ω is inside (outer) or outside (hole).
    Circle {
        /// Centre.
        center: [f64; 2],
        /// Radius.
        radius: f64,
        /// Outer or hole.
        #[serde(default)]
        role: RoleSpec,
    },
    /// A closed polygon whose corners are rounded with radius `fillet`.
    Polygon {
        /// The corners, in order.
        vertices: Vec<[f64; 2]>,
        /// The radius every corner is rounded with.
        fillet: f64,
        /// Outer or hole.
        #[serde(default)]
        role: RoleSpec,
    },
    /// A path of straight and circular edges with filleted corners, closed or running off to
    /// infinity at both ends (a wall, with Ω on its `interior` side).
    Path {
        /// Where the path starts.
        start: [f64; 2],
        /// The edges, in order.
        edges: Vec<EdgeSpec>,
        /// Default corner radius.
        fillet: Option<f64>,
        /// Closed, or infinite at both ends.
        #[serde(default)]
        ends: EndsSpec,
        /// Outer, hole or wall.
        #[serde(default)]
        role: RoleSpec,
        /// For walls: the side Ω is on.
        interior: Option<SideSpec>,
    },
}

/// How a `[[surface]]`'s section fills space.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum SweepSpec {
    /// Turned about `axis` through `origin`: the section is drawn in the (u, v) plane of the
    /// distance along the axis and the distance from it, and must be mirror-symmetric about
    /// v = 0 wherever it reaches the axis.
    Revolution,
    /// Moved along x₃ without end: the section is the cut x₃ = 0, in the (x₁, x₂) plane.
    Extrusion,
}

/// `[[surface]]`: one wall of Ω in space, a planar section swept through space.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceSpec {
    /// Revolution or extrusion.
    pub sweep: SweepSpec,
    /// A revolution's axis direction (default x₁); any non-zero length.
    pub axis: Option<[f64; 3]>,
    /// A point of a revolution's axis (default the origin).
    pub origin: Option<[f64; 3]>,
    /// Outer (the first surface, Ω inside) or hole (an obstacle, bounded).
    #[serde(default)]
    pub role: RoleSpec,
    /// `[[surface.section]]`: the section's curves, written as `[[boundary]]` curves are.
    pub section: Vec<BoundarySpec>,
}

/// One edge of a path: `line_to`, or `arc_to` with `center` and `ccw`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeSpec {
    /// End point of a straight edge.
    pub line_to: Option<[f64; 2]>,
    /// End point of a circular edge.
    pub arc_to: Option<[f64; 2]>,
    /// Centre of a circular edge.
    pub center: Option<[f64; 2]>,
    /// Direction of a circular edge.
    pub ccw: Option<bool>,
    /// Fillet radius at the corner where this edge ends.
    pub fillet: Option<f64>,
}

/// How the drive's term enters the energy.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Normalisation {
    /// −∇W acts on every particle in full; the energy is … + Σ_i W(x_i).
    #[default]
    PerParticle,
    /// Eq. (E) literally: … + (1/n) Σ_i W(x_i), so each particle feels −∇W/n.
    Paper,
}

/// `[drive]`: W(t, x) = −f(t)·x with f(t) = force + amplitude sin(angular_frequency t + phase).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveSpec<const D: usize = 2> {
    /// f₀, the constant part of −∇W.
    #[serde(deserialize_with = "exactly")]
    pub force: [f64; D],
    /// Per particle (the default) or the paper's 1/n.
    #[serde(default)]
    pub normalisation: Normalisation,
    /// f₁, the amplitude of the oscillating part.
    #[serde(default, deserialize_with = "exactly_if_given")]
    pub amplitude: Option<[f64; D]>,
    /// ω of the oscillating part.
    pub angular_frequency: Option<f64>,
    /// φ of the oscillating part (default 0).
    pub phase: Option<f64>,
}

/// `[well]`: W(x) = (stiffness/2)|x − center|².
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WellSpec<const D: usize = 2> {
    /// k.
    pub stiffness: f64,
    /// c.
    #[serde(deserialize_with = "exactly")]
    pub center: [f64; D],
    /// The paper's 1/n (the default: the mean-field scaling) or per particle.
    pub normalisation: Option<Normalisation>,
}

/// The interaction laws by name.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum LawName {
    /// |x|^(−s).
    #[default]
    Riesz,
    /// −log|x|.
    Log,
    /// exp(−|x|/λ)/|x|.
    Yukawa,
    /// ε exp(−|x|²/(2σ²)).
    Gaussian,
    /// |x|^a/a − |x|^b/b.
    AttractRepel,
}

/// A law and its parameters as written.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LawSpec {
    /// Which law (default riesz).
    #[serde(default)]
    pub law: LawName,
    /// Riesz exponent s (default 1).
    pub s: Option<f64>,
    /// Yukawa screening length λ.
    pub lambda: Option<f64>,
    /// Gaussian height ε (default 1).
    pub epsilon: Option<f64>,
    /// Gaussian width σ.
    pub sigma: Option<f64>,
    /// Attraction exponent a.
    pub a: Option<f64>,
    /// Repulsion exponent b.
    pub b: Option<f64>,
}

/// `[interaction]`: the law of every pair, and with species the strengths and exceptions.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InteractionSpec {
    /// Which law (default riesz).
    #[serde(default)]
    pub law: LawName,
    /// Riesz exponent s (default 1).
    pub s: Option<f64>,
    /// Yukawa screening length λ.
    pub lambda: Option<f64>,
    /// Gaussian height ε (default 1).
    pub epsilon: Option<f64>,
    /// Gaussian width σ.
    pub sigma: Option<f64>,
    /// Attraction exponent a.
    pub a: Option<f64>,
    /// Repulsion exponent b.
    pub b: Option<f64>,
    /// With species: the symmetric matrix c_αβ of pair strengths, in species order.
    pub strength: Option<Vec<Vec<f64>>>,
    /// `[[interaction.pair]]`: a different law between two species.
    pub pair: Option<Vec<PairLawSpec>>,
}

impl InteractionSpec {
    /// The law written at the top of the section.
    pub fn law_spec(&self) -> LawSpec {
        LawSpec {
            law: self.law,
            s: self.s,
            lambda: self.lambda,
            epsilon: self.epsilon,
            sigma: self.sigma,
            a: self.a,
            b: self.b,
        }
    }
}

/// `[[interaction.pair]]`: the law between two named species (both orders).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairLawSpec {
    /// The two species' names.
    #[serde(deserialize_with = "exactly")]
    pub species: [String; 2],
    /// Which law (default riesz).
    #[serde(default)]
    pub law: LawName,
    /// Riesz exponent s (default 1).
    pub s: Option<f64>,
    /// Yukawa screening length λ.
    pub lambda: Option<f64>,
    /// Gaussian height ε (default 1).
    pub epsilon: Option<f64>,
    /// Gaussian width σ.
    pub sigma: Option<f64>,
    /// Attraction exponent a.
    pub a: Option<f64>,
    /// Repulsion exponent b.
    pub b: Option<f64>,
}

impl PairLawSpec {
    /// The law it gives.
    pub fn law_spec(&self) -> LawSpec {
        LawSpec {
            law: self.law,
            s: self.s,
            lambda: self.lambda,
            epsilon: self.epsilon,
            sigma: self.sigma,
            a: self.a,
            b: self.b,
        }
    }
}

/// `[[species]]`: one named group of particles.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeciesSpec<const D: usize = 2> {
    /// Its name, for the legend and `[[interaction.pair]]`.
    pub name: String,
    /// Its particles.
    pub count: usize,
    /// Where they start.
    pub initial: InitialSpec<D>,
    /// Its colour as [r, g, b] (default from the palette).
    #[serde(default, deserialize_with = "exactly_if_given")]
    pub colour: Option<[u8; 3]>,
    /// Its temperature, if not that of `[noise]`.
    pub temperature: Option<f64>,
}

/// `[noise]`: white noise √(2T) dB on every particle.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// The temperature T ≥ 0 (0: the deterministic dynamics).
    pub temperature: f64,
}

/// Where random initial data are drawn.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "shape", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RegionSpec<const D: usize = 2> {
    /// A disk (in space, a ball; `shape = "ball"` says so).
    #[serde(alias = "ball")]
    Disk {
        /// Centre.
        #[serde(deserialize_with = "exactly")]
        center: [f64; D],
        /// Radius.
        radius: f64,
    },
    /// An axis-aligned rectangle (in space, a box; `shape = "box"` says so).
    #[serde(alias = "box")]
    Rectangle {
        /// Lowest corner.
        #[serde(deserialize_with = "exactly")]
        min: [f64; D],
        /// Highest corner.
        #[serde(deserialize_with = "exactly")]
        max: [f64; D],
    },
}

/// `[initial]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum InitialSpec<const D: usize = 2> {
    /// Uniform random in `region ∩ Ω`, pairwise at least `separation` apart; or, for scenes
    /// meant to be run at many n, at least `separation_per_spacing` times the mean spacing
    /// √(area of the region / n), so the same file places 10⁵ or 10⁶ particles alike.
    Uniform {
        /// Where the particles start.
        region: RegionSpec<D>,
        /// The smallest distance between two particles.
        separation: Option<f64>,
        /// The smallest distance as a multiple of the mean spacing.
        separation_per_spacing: Option<f64>,
        /// Candidates drawn before placement gives up (default 2000 n).
        max_attempts: Option<u64>,
    },
    /// A regular square (in space, cubic) grid filling the box.
    Grid {
        /// Lowest corner.
        #[serde(deserialize_with = "exactly")]
        min: [f64; D],
        /// Highest corner.
        #[serde(deserialize_with = "exactly")]
        max: [f64; D],
    },
    /// Exactly these positions (their number must equal n).
    Points {
        /// The positions.
        #[serde(deserialize_with = "points")]
        positions: Vec<[f64; D]>,
    },
}

/// `[colour]`: which particles are red (the others are blue).
#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "rule", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ColourSpec<const D: usize = 2> {
    /// Red when |x° − center| < radius, blue otherwise.
    #[serde(alias = "ball")]
    Disk {
        /// Centre.
        #[serde(deserialize_with = "exactly")]
        center: [f64; D],
        /// Radius.
        radius: f64,
    },
    /// Red when the initial height (x°₂ in the plane, x°₃ in space) is above `height`, blue
    /// otherwise.
    Above {
        /// The height.
        height: f64,
    },
}

/// `[view]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewSpec {
    /// Drawn radius of a particle; by default a fraction of the typical spacing.
    pub point_radius: Option<f64>,
    /// x range over which unbounded walls are drawn (extended to what the particles visit).
    #[serde(default, deserialize_with = "exactly_if_given")]
    pub x_range: Option<[f64; 2]>,
}
