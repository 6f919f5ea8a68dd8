//! Scene files: TOML describing the domain from primitives, the drive, the initial data and the
//! run parameters. Parsing gives the raw [`SceneFile`]; [`SceneFile::into_scene`] validates it in
//! one step into a [`Scene`] the simulation can trust.

use crate::forces::{Drive, Energy, ForcesChoice};
use crate::geometry::{self, Closure, Contour, Domain, Edge, GeometryError, PathSpec, Role};
use crate::initial::{self, PlacementError, Region};
use crate::integrator::Method;
use crate::num::{Approx, Num};
use crate::Vec2;
use serde::Deserialize;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("cannot read scene file {path}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("scene file {path} is not valid: {message}")]
    Parse { path: String, message: String },
    #[error("scene file {path} is larger than {limit_mib} MiB; scene files are small text files")]
    TooLarge { path: String, limit_mib: u64 },
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    #[error(transparent)]
    Placement(#[from] PlacementError),
    #[error("invalid value for {field}: {reason}")]
    Invalid { field: String, reason: String },
}

fn invalid(field: impl Into<String>, reason: impl Into<String>) -> SceneError {
    SceneError::Invalid {
        field: field.into(),
        reason: reason.into(),
    }
}

fn vec2(p: [f64; 2]) -> Vec2 {
    Vec2::new(p[0], p[1])
}

// ---------------------------------------------------------------------------------------------
// The file format.

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Short name; defaults to the file name without extension.
    pub name: Option<String>,
    /// One line for `--list-scenes`.
    pub description: String,
    pub run: RunSpec,
    pub boundary: Vec<BoundarySpec>,
    pub drive: Option<DriveSpec>,
    pub initial: InitialSpec,
    pub colour: ColourSpec,
    #[serde(default)]
    pub view: ViewSpec,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    pub n: usize,
    pub dt: f64,
    pub t_end: f64,
    #[serde(default)]
    pub seed: u64,
    #[serde(default = "default_log_every")]
    pub log_every: u64,
    /// How the pair sums are computed: "auto" (by n), "direct" or "tree".
    #[serde(default)]
    pub forces: ForcesChoice,
    /// The tree code's opening angle θ in [0, 1).
    pub theta: Option<f64>,
}

fn default_log_every() -> u64 {
    10
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum RoleSpec {
    #[default]
    Outer,
    Hole,
    Wall,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SideSpec {
    #[default]
    Left,
    Right,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum EndsSpec {
    #[default]
    Closed,
    Infinite,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "shape", rename_all = "kebab-case", deny_unknown_fields)]
pub enum BoundarySpec {
    /// A circle; `role` says whether Ω is inside (outer) or outside (hole).
    Circle {
        center: [f64; 2],
        radius: f64,
        #[serde(default)]
        role: RoleSpec,
    },
    /// A closed polygon whose corners are rounded with radius `fillet`.
    Polygon {
        vertices: Vec<[f64; 2]>,
        fillet: f64,
        #[serde(default)]
        role: RoleSpec,
    },
    /// A path of straight and circular edges with filleted corners, closed or running off to
    /// infinity at both ends (a wall, with Ω on its `interior` side).
    Path {
        start: [f64; 2],
        edges: Vec<EdgeSpec>,
        fillet: Option<f64>,
        #[serde(default)]
        ends: EndsSpec,
        #[serde(default)]
        role: RoleSpec,
        interior: Option<SideSpec>,
    },
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeSpec {
    pub line_to: Option<[f64; 2]>,
    pub arc_to: Option<[f64; 2]>,
    pub center: Option<[f64; 2]>,
    pub ccw: Option<bool>,
    /// Fillet radius at the corner where this edge ends.
    pub fillet: Option<f64>,
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Normalisation {
    /// −∇W acts on every particle in full; the energy is … + Σ_i W(x_i).
    #[default]
    PerParticle,
    /// Eq. (E) literally: … + (1/n) Σ_i W(x_i), so each particle feels −∇W/n.
    Paper,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveSpec {
    /// −∇W, the constant force of the linear potential W(x) = −force·x.
    pub force: [f64; 2],
    #[serde(default)]
    pub normalisation: Normalisation,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "shape", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RegionSpec {
    Disk { center: [f64; 2], radius: f64 },
    Rectangle { min: [f64; 2], max: [f64; 2] },
}

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum InitialSpec {
    /// Uniform random in `region ∩ Ω`, pairwise at least `separation` apart; or, for scenes
    /// meant to be run at many n, at least `separation_per_spacing` times the mean spacing
    /// √(area of the region / n), so the same file places 10⁵ or 10⁶ particles alike.
    Uniform {
        region: RegionSpec,
        separation: Option<f64>,
        separation_per_spacing: Option<f64>,
        max_attempts: Option<u64>,
    },
    /// A regular square grid filling the rectangle.
    Grid { min: [f64; 2], max: [f64; 2] },
    /// Exactly these positions (their number must equal n).
    Points { positions: Vec<[f64; 2]> },
}

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "rule", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ColourSpec {
    /// Red when |x° − center| < radius, blue otherwise.
    Disk { center: [f64; 2], radius: f64 },
    /// Red when the initial height x°₂ is above `height`, blue otherwise.
    Above { height: f64 },
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViewSpec {
    /// Drawn radius of a particle; by default a fraction of the typical spacing.
    pub point_radius: Option<f64>,
    /// x range over which unbounded walls are drawn (extended to what the particles visit).
    pub x_range: Option<[f64; 2]>,
}

// ---------------------------------------------------------------------------------------------
// The validated scene.

/// Run parameters after overrides and validation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunParams {
    pub n: usize,
    pub dt: f64,
    pub t_end: f64,
    pub seed: u64,
    pub log_every: u64,
    pub method: Method,
    /// The most steps the run may take (see [`DEFAULT_MAX_STEPS`]).
    pub max_steps: u64,
}

/// Runs of more steps than this are refused unless the limit is raised (`--max-steps`): a Δt or
/// t_end off by orders of magnitude would otherwise run until the disk is full. Ten million
/// steps are over a thousand times the paper's longest run.
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;

impl RunParams {
    /// Number of steps; the last one is shortened so the run ends exactly at `t_end`.
    pub fn steps(&self) -> u64 {
        let whole = self.t_end / self.dt;
        let rounded = whole.round();
        if (whole - rounded).abs() <= 1e-9 * whole.max(1.0) {
            rounded as u64
        } else {
            whole.ceil() as u64
        }
    }

    /// Time at the start of step `k`.
    pub fn time_of(&self, k: u64) -> f64 {
        (k as f64 * self.dt).min(self.t_end)
    }
}

/// Overrides of the run parameters from the command line.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Overrides {
    pub n: Option<usize>,
    pub dt: Option<f64>,
    pub t_end: Option<f64>,
    pub seed: Option<u64>,
    pub log_every: Option<u64>,
    pub method: Option<Method>,
    pub forces: Option<ForcesChoice>,
    pub theta: Option<f64>,
    pub max_steps: Option<u64>,
}

/// More particles than this are refused: 10⁶ is the largest n the tree code is measured and
/// tested at (about a second per force evaluation on 2 cores), and a typo such as n = 1e9 would
/// otherwise first exhaust memory while the initial data are placed.
pub const MAX_PARTICLES: usize = 1_000_000;

/// Class ids of the two colour groups (0 is left unused so an unset id shows as such).
pub const RED: u16 = 1;
pub const BLUE: u16 = 2;

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ColourRule {
    Disk { center: Vec2, radius: f64 },
    Above { height: f64 },
}

impl ColourRule {
    pub fn class_of(&self, initial: Vec2) -> u16 {
        let red = match *self {
            ColourRule::Disk { center, radius } => (initial - center).norm() < radius,
            ColourRule::Above { height } => initial.y > height,
        };
        if red {
            RED
        } else {
            BLUE
        }
    }

    /// Legend text for the red and the blue group.
    pub fn legend(&self) -> (String, String) {
        match *self {
            ColourRule::Disk { center, radius } => (
                format!(
                    "red: |x° − ({}, {})| < {}",
                    Num(center.x),
                    Num(center.y),
                    Num(radius)
                ),
                "blue: the others".to_string(),
            ),
            ColourRule::Above { height } => (
                format!("red: started above x₂ = {}", Num(height)),
                format!("blue: started below x₂ = {}", Num(height)),
            ),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Initial {
    Uniform {
        region: Region,
        separation: f64,
        max_attempts: u64,
    },
    Grid {
        min: Vec2,
        max: Vec2,
    },
    Points(Vec<Vec2>),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    pub name: String,
    pub description: String,
    pub domain: Domain,
    pub energy: Energy,
    pub run: RunParams,
    pub initial: Initial,
    pub colours: ColourRule,
    pub point_radius: f64,
    pub wall_x_range: (f64, f64),
}

fn finite(field: &str, value: f64) -> Result<f64, SceneError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(invalid(
            field,
            format!("{} is not a finite number", Num(value)),
        ))
    }
}

fn positive(field: &str, value: f64) -> Result<f64, SceneError> {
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

fn finite_vector(field: &str, p: [f64; 2]) -> Result<Vec2, SceneError> {
    finite(field, p[0])?;
    finite(field, p[1])?;
    Ok(vec2(p))
}

/// A point of the plane: finite and within ±[`MAX_COORDINATE`].
fn finite_point(field: &str, p: [f64; 2]) -> Result<Vec2, SceneError> {
    let v = finite_vector(field, p)?;
    if v.x.abs().max(v.y.abs()) > MAX_COORDINATE {
        return Err(invalid(
            field,
            format!(
                "({}, {}) is farther out than ±{MAX_COORDINATE:e}, beyond the precision of the wall geometry",
                Num(v.x),
                Num(v.y)
            ),
        ));
    }
    Ok(v)
}

/// A length in the plane: positive and at most [`MAX_COORDINATE`].
fn length(field: &str, value: f64) -> Result<f64, SceneError> {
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
fn wall_length(field: &str, value: f64) -> Result<f64, SceneError> {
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

fn closed_role(index: usize, role: RoleSpec) -> Result<Role, SceneError> {
    match role {
        RoleSpec::Outer => Ok(Role::Outer),
        RoleSpec::Hole => Ok(Role::Hole),
        RoleSpec::Wall => Err(invalid(
            format!("boundary #{index}.role"),
            "a closed curve is an `outer` boundary or a `hole`; `wall` is for paths with ends = \"infinite\"",
        )),
    }
}

fn boundary_curve(index: usize, spec: &BoundarySpec) -> Result<(Contour, Role), SceneError> {
    let field = |name: &str| format!("boundary #{index}.{name}");
    match spec {
        BoundarySpec::Circle {
            center,
            radius,
            role,
        } => {
            let center = finite_point(&field("center"), *center)?;
            let radius = wall_length(&field("radius"), *radius)?;
            Ok((Contour::circle(center, radius), closed_role(index, *role)?))
        }
        BoundarySpec::Polygon {
            vertices,
            fillet,
            role,
        } => {
            if vertices.len() < 3 {
                return Err(invalid(
                    field("vertices"),
                    "a polygon needs at least 3 vertices",
                ));
            }
            let points = vertices
                .iter()
                .map(|v| finite_point(&field("vertices"), *v))
                .collect::<Result<Vec<_>, _>>()?;
            let path = PathSpec {
                start: points[0],
                edges: points[1..]
                    .iter()
                    .map(|&to| (Edge::Line { to }, None))
                    .collect(),
                fillet: Some(wall_length(&field("fillet"), *fillet)?),
                closure: Closure::Closed,
            };
            Ok((
                geometry::build_path(index, &path)?,
                closed_role(index, *role)?,
            ))
        }
        BoundarySpec::Path {
            start,
            edges,
            fillet,
            ends,
            role,
            interior,
        } => {
            let mut path_edges = Vec::with_capacity(edges.len());
            for (k, edge) in edges.iter().enumerate() {
                let edge_field = |name: &str| format!("boundary #{index}.edges[{}].{name}", k + 1);
                let corner = edge
                    .fillet
                    .map(|r| wall_length(&edge_field("fillet"), r))
                    .transpose()?;
                let parsed = match (edge.line_to, edge.arc_to) {
                    (Some(to), None) => {
                        if edge.center.is_some() || edge.ccw.is_some() {
                            return Err(invalid(
                                edge_field("line_to"),
                                "a straight edge takes no `center` or `ccw`",
                            ));
                        }
                        Edge::Line {
                            to: finite_point(&edge_field("line_to"), to)?,
                        }
                    }
                    (None, Some(to)) => {
                        let (Some(center), Some(ccw)) = (edge.center, edge.ccw) else {
                            return Err(invalid(
                                edge_field("arc_to"),
                                "an arc edge needs `center` and `ccw` (true: counter-clockwise)",
                            ));
                        };
                        Edge::Arc {
                            to: finite_point(&edge_field("arc_to"), to)?,
                            center: finite_point(&edge_field("center"), center)?,
                            ccw,
                        }
                    }
                    _ => {
                        return Err(invalid(
                            format!("boundary #{index}.edges[{}]", k + 1),
                            "give exactly one of `line_to` or `arc_to`",
                        ))
                    }
                };
                path_edges.push((parsed, corner));
            }
            let fillet = fillet
                .map(|r| wall_length(&field("fillet"), r))
                .transpose()?;
            // One straight edge and the closing edge back along it enclose nothing; said plainly
            // rather than as the cusp the geometry would find.
            if *ends == EndsSpec::Closed
                && edges.len() < 2
                && edges.iter().all(|e| e.arc_to.is_none())
            {
                return Err(GeometryError::TooFewEdges { contour: index }.into());
            }
            let closure = match ends {
                EndsSpec::Closed => Closure::Closed,
                EndsSpec::Infinite => Closure::InfiniteEnds,
            };
            let role = match (closure, role, interior) {
                (Closure::Closed, role, None) => closed_role(index, *role)?,
                (Closure::InfiniteEnds, RoleSpec::Wall, Some(SideSpec::Left)) => Role::WallLeft,
                (Closure::InfiniteEnds, RoleSpec::Wall, Some(SideSpec::Right)) => Role::WallRight,
                (Closure::InfiniteEnds, _, _) => {
                    return Err(invalid(
                        field("role"),
                        "a path with ends = \"infinite\" is a wall: set role = \"wall\" and interior = \"left\" or \"right\" (the side of Ω when walking along the path)",
                    ))
                }
                (Closure::Closed, _, Some(_)) => {
                    return Err(invalid(
                        field("interior"),
                        "`interior` is only for walls (ends = \"infinite\"); a closed path uses role = \"outer\" or \"hole\"",
                    ))
                }
            };
            let path = PathSpec {
                start: finite_point(&field("start"), *start)?,
                edges: path_edges,
                fillet,
                closure,
            };
            Ok((geometry::build_path(index, &path)?, role))
        }
    }
}

/// Scene files larger than this are refused: even 10⁶ explicit positions take about 40 MB, and a
/// device such as /dev/zero would otherwise be read until memory runs out.
pub const MAX_SCENE_FILE_BYTES: u64 = 64 << 20;

/// The longest excerpt of a scene file line that an error message quotes.
const QUOTED_LINE_CHARS: usize = 80;

/// `text` cut to at most `max` characters, with "…" where it was cut.
pub fn clipped(text: &str, max: usize) -> String {
    match text.char_indices().nth(max) {
        Some((cut, _)) => format!("{}…", &text[..cut]),
        None => text.to_string(),
    }
}

/// A TOML error in the parser's own layout (position, the line with a caret under the place,
/// the problem), with the quoted line cut to a window around the place: a line of a hundred
/// megabytes is not echoed back whole.
fn parse_error_message(text: &str, error: &toml::de::Error) -> String {
    let Some(span) = error.span() else {
        return error.message().to_string();
    };
    let mut start = span.start.min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let line_number = text[..line_start].matches('\n').count() + 1;
    let column = text[line_start..start].chars().count() + 1;
    let line = &text[line_start..line_end];
    // A window of the line that holds the column, with the caret under it.
    let skip = (column - 1).saturating_sub(QUOTED_LINE_CHARS / 2);
    let window: String = line.chars().skip(skip).take(QUOTED_LINE_CHARS).collect();
    let cut_before = if skip > 0 { "…" } else { "" };
    let cut_after = if line.chars().count() > skip + QUOTED_LINE_CHARS {
        "…"
    } else {
        ""
    };
    let caret_at = column - 1 - skip + cut_before.chars().count();
    let gutter = " ".repeat(line_number.to_string().len());
    format!(
        "TOML parse error at line {line_number}, column {column}\n{gutter} |\n{line_number} | {cut_before}{window}{cut_after}\n{gutter} | {}^\n{}",
        " ".repeat(caret_at),
        clipped(error.message().trim_end(), 4 * QUOTED_LINE_CHARS)
    )
}

/// Whether `name` can name the default recording `<name>.rrd` in the working folder: one plain
/// file name of letters, digits, `-`, `_`, `.` and `+`, not starting with a dot.
pub fn is_safe_name(name: &str) -> bool {
    !name.is_empty()
        && name.chars().count() <= 100
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | '.' | '+'))
}

/// A file stem made safe as a scene name: every other character becomes `-`.
fn safe_name_from(stem: &str) -> String {
    let name: String = clipped(stem, 100)
        .trim_end_matches('…')
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || matches!(c, '-' | '_' | '.' | '+') {
                c
            } else {
                '-'
            }
        })
        .collect();
    let name = name.trim_start_matches('.');
    if name.is_empty() {
        "scene".to_string()
    } else {
        name.to_string()
    }
}

impl SceneFile {
    pub fn parse(text: &str, origin: &str) -> Result<SceneFile, SceneError> {
        toml::from_str(text).map_err(|e| SceneError::Parse {
            path: origin.to_string(),
            message: parse_error_message(text, &e),
        })
    }

    /// Reads a scene file: a regular file or a pipe, at most [`MAX_SCENE_FILE_BYTES`] long.
    pub fn read(path: &Path) -> Result<SceneFile, SceneError> {
        use std::io::Read;
        let shown = path.display().to_string();
        let read_error = |source: std::io::Error| SceneError::Read {
            path: shown.clone(),
            source,
        };
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .map_err(read_error)?
            .take(MAX_SCENE_FILE_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(read_error)?;
        if bytes.len() as u64 > MAX_SCENE_FILE_BYTES {
            return Err(SceneError::TooLarge {
                path: shown,
                limit_mib: MAX_SCENE_FILE_BYTES >> 20,
            });
        }
        let text = String::from_utf8(bytes).map_err(|e| SceneError::Parse {
            path: shown.clone(),
            message: format!(
                "it is not UTF-8 text (invalid byte at offset {})",
                e.utf8_error().valid_up_to()
            ),
        })?;
        let mut file = SceneFile::parse(&text, &shown)?;
        if file.name.is_none() {
            file.name = path
                .file_stem()
                .map(|s| safe_name_from(&s.to_string_lossy()));
        }
        Ok(file)
    }

    /// Applies the overrides and validates everything.
    pub fn into_scene(self, overrides: &Overrides) -> Result<Scene, SceneError> {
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
        let run = RunParams {
            n: overrides.n.unwrap_or(self.run.n),
            dt: overrides.dt.unwrap_or(self.run.dt),
            t_end: overrides.t_end.unwrap_or(self.run.t_end),
            seed: overrides.seed.unwrap_or(self.run.seed),
            log_every: overrides.log_every.unwrap_or(self.run.log_every),
            method: overrides.method.unwrap_or(Method::Rk4Projection),
            max_steps: overrides.max_steps.unwrap_or(DEFAULT_MAX_STEPS),
        };
        match run.method {
            Method::Penalty { k } => {
                positive("penalty k", k)?;
            }
            Method::Adaptive { tolerance } => {
                positive("tolerance", tolerance)?;
            }
            Method::Rk4Projection | Method::ProjectedEuler => {}
        }
        if run.n > MAX_PARTICLES {
            return Err(invalid(
                "n",
                format!(
                    "{} particles are more than the {MAX_PARTICLES} the all-pairs forces can step in any reasonable time",
                    run.n
                ),
            ));
        }
        if run.n < 2 {
            return Err(invalid(
                "n",
                format!(
                    "need at least 2 particles for an interaction energy, got {}",
                    run.n
                ),
            ));
        }
        positive("dt", run.dt)?;
        positive("t_end", run.t_end)?;
        if run.dt > run.t_end {
            return Err(invalid(
                "dt",
                format!(
                    "the time step {} is longer than the whole run t_end = {}",
                    Num(run.dt),
                    Num(run.t_end)
                ),
            ));
        }
        if run.max_steps == 0 {
            return Err(invalid("max_steps", "must be at least 1"));
        }
        let steps = run.t_end / run.dt;
        if !run.method.is_adaptive() && steps > run.max_steps as f64 {
            return Err(invalid(
                "dt",
                format!(
                    "the run to t_end = {} in steps of {} takes {} steps, more than the limit of {}; lengthen the step, shorten the run, or raise the limit with --max-steps",
                    Num(run.t_end),
                    Num(run.dt),
                    Num(steps.ceil()),
                    run.max_steps
                ),
            ));
        }
        if run.log_every == 0 {
            return Err(invalid(
                "log_every",
                "must be at least 1 (log positions every K steps)",
            ));
        }
        if self.boundary.is_empty() {
            return Err(GeometryError::NoBoundary.into());
        }
        let curves = self
            .boundary
            .iter()
            .enumerate()
            .map(|(k, spec)| boundary_curve(k + 1, spec))
            .collect::<Result<Vec<_>, _>>()?;
        let domain = Domain::new(curves)?;
        if let Method::Adaptive { tolerance } = run.method {
            // Positions carry about 16 digits: a displacement error far below their round-off
            // cannot be met, and the step would shrink until time stands still.
            let (lo, hi) = domain.finite_bounding_box();
            let scale = lo.abs().max().max(hi.abs().max()).max(1.0);
            let floor = 1e3 * f64::EPSILON * scale;
            if tolerance < floor {
                return Err(invalid(
                    "tolerance",
                    format!(
                        "{} is below what the positions can resolve in this domain ({} at coordinates up to {}); ask for at least that",
                        Num(tolerance),
                        Approx(floor),
                        Num(scale)
                    ),
                ));
            }
        }

        let forces = overrides.forces.unwrap_or(self.run.forces);
        let theta = overrides.theta.or(self.run.theta);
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
        let summation = forces.resolve(run.n, theta.unwrap_or(crate::tree::DEFAULT_THETA));
        let energy = Energy {
            summation,
            drive: self
                .drive
                .map(|d| -> Result<Drive, SceneError> {
                    Ok(Drive {
                        force: finite_vector("drive.force", d.force)?,
                        weight: match d.normalisation {
                            Normalisation::PerParticle => 1.0,
                            Normalisation::Paper => 1.0 / run.n as f64,
                        },
                    })
                })
                .transpose()?,
        };

        let initial = match self.initial {
            InitialSpec::Uniform {
                region,
                separation,
                separation_per_spacing,
                max_attempts,
            } => {
                let region = match region {
                    RegionSpec::Disk { center, radius } => Region::Disk {
                        center: finite_point("initial.region.center", center)?,
                        radius: length("initial.region.radius", radius)?,
                    },
                    RegionSpec::Rectangle { min, max } => {
                        let (min, max) = (
                            finite_point("initial.region.min", min)?,
                            finite_point("initial.region.max", max)?,
                        );
                        if min.x >= max.x || min.y >= max.y {
                            return Err(invalid(
                                "initial.region",
                                "min must lie below and left of max",
                            ));
                        }
                        Region::Rectangle { min, max }
                    }
                };
                let separation = match (separation, separation_per_spacing) {
                    (Some(separation), None) => length("initial.separation", separation)?,
                    (None, Some(fraction)) => {
                        positive("initial.separation_per_spacing", fraction)?
                            * (region.area() / run.n as f64).sqrt()
                    }
                    _ => {
                        return Err(invalid(
                            "initial",
                            "give exactly one of separation (a distance) and separation_per_spacing (a multiple of the mean spacing)",
                        ))
                    }
                };
                Initial::Uniform {
                    region,
                    separation,
                    max_attempts: max_attempts.unwrap_or(2000 * run.n as u64),
                }
            }
            InitialSpec::Grid { min, max } => {
                let (min, max) = (
                    finite_point("initial.min", min)?,
                    finite_point("initial.max", max)?,
                );
                if min.x >= max.x || min.y >= max.y {
                    return Err(invalid("initial", "min must lie below and left of max"));
                }
                // The grid has about extent/spacing cells per side; degenerate or astronomically
                // stretched rectangles give no sensible count.
                let (width, height) = (max.x - min.x, max.y - min.y);
                let spacing = (width * height / run.n as f64).sqrt();
                let cells = (width / spacing).max(height / spacing);
                if !(spacing > 0.0 && spacing.is_finite() && cells < 1e9) {
                    return Err(invalid(
                        "initial",
                        format!(
                            "a {width} × {height} rectangle gives no usable grid for {} particles",
                            run.n
                        ),
                    ));
                }
                Initial::Grid { min, max }
            }
            InitialSpec::Points { positions } => {
                if positions.len() != run.n {
                    return Err(invalid(
                        "initial.positions",
                        format!("lists {} points but n = {}", positions.len(), run.n),
                    ));
                }
                let points = positions
                    .iter()
                    .map(|&p| finite_point("initial.positions", p))
                    .collect::<Result<Vec<_>, _>>()?;
                Initial::Points(initial::check_points(&domain, &points)?)
            }
        };

        let colours = match self.colour {
            ColourSpec::Disk { center, radius } => ColourRule::Disk {
                center: finite_point("colour.center", center)?,
                radius: length("colour.radius", radius)?,
            },
            ColourSpec::Above { height } => ColourRule::Above {
                height: finite("colour.height", height)?,
            },
        };

        let initial_area = match &initial {
            Initial::Uniform { region, .. } => region.area(),
            Initial::Grid { min, max } => (max.x - min.x) * (max.y - min.y),
            Initial::Points(points) => {
                let (lo, hi) = points.iter().fold(
                    (Vec2::repeat(f64::INFINITY), Vec2::repeat(f64::NEG_INFINITY)),
                    |(lo, hi), p| (lo.inf(p), hi.sup(p)),
                );
                ((hi.x - lo.x) * (hi.y - lo.y)).max(f64::MIN_POSITIVE)
            }
        };
        // Area per particle where they are densest: initially, or spread over all of Ω.
        let area_per_particle = domain
            .area()
            .map_or(initial_area, |a| a.min(initial_area))
            .max(0.0)
            / run.n as f64;
        let point_radius = match self.view.point_radius {
            Some(r) => length("view.point_radius", r)?,
            None => 0.3 * area_per_particle.sqrt(),
        };
        // A region so small that its area underflows has no room for particles.
        if !(point_radius.is_finite() && point_radius > 0.0) {
            return Err(invalid(
                "initial",
                format!(
                    "the particles' region has no area to place {} particles in",
                    run.n
                ),
            ));
        }
        let (lo, hi) = domain.finite_bounding_box();
        let wall_x_range = match self.view.x_range {
            Some([a, b]) if finite("view.x_range", a)? < finite("view.x_range", b)? => (a, b),
            Some(_) => {
                return Err(invalid(
                    "view.x_range",
                    "must be [low, high] with low < high",
                ))
            }
            None => (lo.x, hi.x),
        };

        Ok(Scene {
            name,
            description: self.description,
            domain,
            energy,
            run,
            initial,
            colours,
            point_radius,
            wall_x_range,
        })
    }
}

impl Scene {
    /// The initial positions, reproducible from the run's seed.
    pub fn initial_positions(&self) -> Result<Vec<Vec2>, SceneError> {
        let points = match &self.initial {
            Initial::Uniform {
                region,
                separation,
                max_attempts,
            } => initial::uniform_separated(
                &self.domain,
                *region,
                self.run.n,
                *separation,
                self.run.seed,
                *max_attempts,
            )?,
            Initial::Grid { min, max } => {
                initial::square_grid(&self.domain, *min, *max, self.run.n)?
            }
            Initial::Points(points) => initial::check_points(&self.domain, points)?,
        };
        Ok(points)
    }

    pub fn classes(&self, initial: &[Vec2]) -> Vec<u16> {
        initial.iter().map(|&p| self.colours.class_of(p)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert_eq!(scene.run.steps(), 20);
        assert_eq!(scene.initial_positions().unwrap().len(), 50);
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
            max_steps: DEFAULT_MAX_STEPS,
        };
        assert_eq!(run.steps(), 4);
        assert_eq!(run.time_of(4), 1.0);
    }
}
