//! The layouts the viewer opens with, written as blueprint data: Rerun's `Blueprint` builder takes
//! no view properties from Rust, and without them the contact plot's legend covers its curves and
//! the event log spends its width on an entity path that is always `/events`.

use super::defaults::APP_ID;
use super::paths;
use super::space::Slab;
use crate::output::RecorderOptions;
use crate::physics::num::Approx;
use crate::physics::simulation::Profile;
use crate::physics::vectors::Vec3;
use crate::scene::{Scene, SpaceScene};
use rerun::blueprint::components::{
    ContainerKind, Corner2D, IncludedContent, PanelState, PlayState, QueryExpression,
    RootContainer, TextLogColumn, TimelineColumn, TimelineName, ViewClass,
};
use rerun::blueprint::datatypes::{self as blueprint_data, TextLogColumnKind};
use rerun::external::re_log_types::{BlueprintActivationCommand, LogMsg, RecordingId};
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, EyeControls3D, PanelBlueprint, PlotLegend, TextLogColumns,
    TimePanelBlueprint, ViewBlueprint, ViewContents, ViewportBlueprint,
};
use rerun::external::re_sdk_types::blueprint::components::{AutoViews, ColumnShare, RowShare};
use rerun::external::re_sdk_types::components::Name;
use rerun::external::re_sdk_types::datatypes::{Bool, Float32, Uuid};
use rerun::{RecordingStream, RecordingStreamBuilder, RecordingStreamResult};

/// What a view shows and how.
#[derive(Debug, Clone, PartialEq)]
struct View {
    /// Rerun's view class: "2D", "TimeSeries", "TextLog".
    class: &'static str,
    name: String,
    origin: String,
    /// What it shows, as Rerun's entity queries relative to the origin.
    contents: Vec<String>,
    /// Where a time series puts its legend; `None` hides it (the view's name then says what
    /// the curves are).
    legend: Option<Corner2D>,
    /// A 3D view's camera: where it stands and what it looks at.
    eye: Option<([f32; 3], [f32; 3])>,
}

/// A view, or views side by side (`Row`) or one above the other (`Column`) in these shares.
#[derive(Debug, Clone, PartialEq)]
enum Pane {
    View(View),
    Row(Vec<Pane>, Vec<f32>),
    Column(Vec<Pane>, Vec<f32>),
}

/// A viewer layout: the panes, and the timeline the viewer opens on.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    root: Pane,
    timeline: String,
    play: PlayState,
}

fn view(class: &'static str, name: &str, origin: &str) -> Pane {
    Pane::View(View {
        class,
        name: name.to_string(),
        origin: origin.to_string(),
        contents: vec!["$origin/**".to_string()],
        legend: Some(Corner2D::RightBottom),
        eye: None,
    })
}

fn series_without_legend(name: &str, origin: &str) -> Pane {
    Pane::View(View {
        class: "TimeSeries",
        name: name.to_string(),
        origin: origin.to_string(),
        contents: vec!["$origin/**".to_string()],
        legend: None,
        eye: None,
    })
}

/// With `--track`, the followed particles' distance to ∂Ω and F·ν, each in a view of its own.
fn track_views(options: &RecorderOptions) -> Vec<Pane> {
    let mut series = Vec::new();
    if !options.track.is_empty() {
        // Distances and forces have their own scales: one view each.
        for (name, series_name) in [
            ("Tracked particles: distance to ∂Ω", "distance_to_wall"),
            ("Tracked particles: F·ν", "f_dot_nu"),
        ] {
            series.push(Pane::View(View {
                class: "TimeSeries",
                name: name.to_string(),
                origin: paths::TRACKS_SERIES.to_string(),
                // Entity queries have no wildcard inside a path: one per particle.
                contents: options
                    .track
                    .iter()
                    .map(|id| format!("$origin/{id}/{series_name}"))
                    .collect(),
                legend: Some(Corner2D::RightTop),
                eye: None,
            }));
        }
    }
    series
}

/// The ensemble's views: the density profile, the two fractions and the mean energy, each with
/// its band.
fn ensemble_views<const D: usize>(profile: &Profile<D>) -> Vec<Pane> {
    vec![
        view(
            "BarChart",
            &format!("Ensemble: {}", profile.describe()),
            paths::ENSEMBLE_DENSITY,
        ),
        Pane::View(View {
            class: "TimeSeries",
            name:
                "Ensemble: fraction in the wall layer (blue) and on ∂Ω (yellow), mean and 95 % band"
                    .to_string(),
            origin: paths::ENSEMBLE.to_string(),
            contents: [
                paths::ENSEMBLE_LAYER_FRACTION,
                paths::ENSEMBLE_WALL_FRACTION,
            ]
            .iter()
            .map(|path| format!("/{path}/**"))
            .collect(),
            legend: None,
            eye: None,
        }),
        series_without_legend(
            "Ensemble: energy E, mean and 95 % band",
            paths::ENSEMBLE_ENERGY,
        ),
    ]
}

/// The layout the viewer opens with: the domain with particles and walls, next to (or, for wide
/// domains such as channels, above) the energy, the wall contacts and the event log over time,
/// and with `--track` the followed particles' own series, on the `step` timeline. With `follow`
/// the viewer jumps to the newest step and stays there (the natural choice for a live stream);
/// otherwise it plays the run from the start.
pub fn blueprint(scene: &Scene, follow: bool, options: &RecorderOptions) -> Layout {
    let domain_view = view("2D", "Domain Ω", paths::WORLD);
    let mut series = vec![
        series_without_legend("Energy E(X)", paths::ENERGY),
        series_without_legend(
            "Wall contacts: on ∂Ω (yellow), attached (blue), detached (green)",
            "contacts",
        ),
    ];
    series.extend(track_views(options));
    if options.ensemble {
        series.extend(ensemble_views(&Profile::of(&scene.setup.domain)));
    }
    let events = view("TextLog", "Contact events", paths::EVENTS);
    let (lo, hi) = scene.setup.domain.finite_bounding_box();
    let (width, height) = (
        scene.view.wall_x_range.1.max(hi.x) - scene.view.wall_x_range.0.min(lo.x),
        hi.y - lo.y,
    );
    let root = if !scene.setup.domain.is_bounded() || width > 2.5 * height {
        // Below a wide domain: the series in pairs, one above the other, and the event log
        // widest, since its lines are long.
        let mut below: Vec<Pane> = Vec::new();
        let mut views = series.into_iter();
        while let Some(first) = views.next() {
            below.push(match views.next() {
                Some(second) => Pane::Column(vec![first, second], vec![1.0, 1.0]),
                None => first,
            });
        }
        let mut shares = vec![1.0; below.len()];
        below.push(events);
        shares.push(1.5);
        Pane::Column(vec![domain_view, Pane::Row(below, shares)], vec![3.0, 2.0])
    } else {
        series.push(events);
        let shares = vec![1.0; series.len()];
        Pane::Row(
            vec![domain_view, Pane::Column(series, shares)],
            vec![3.0, 2.0],
        )
    };
    Layout {
        root,
        timeline: "step".to_string(),
        play: if follow {
            PlayState::Following
        } else {
            PlayState::Playing
        },
    }
}

/// The layout of a run in space: the 3D view of Ω above the flat view of the slab through it,
/// next to the energy, the wall contacts and the event log. The camera looks at Ω's middle from
/// the front, a little from the side and above, far enough back to see all of it.
pub fn space_blueprint(
    scene: &SpaceScene,
    slab: &Slab,
    follow: bool,
    options: &RecorderOptions,
) -> Layout {
    let (lo, hi) = scene.setup.domain.finite_bounding_box();
    let (x_lo, x_hi) = scene.view.wall_x_range;
    let (lo, hi) = (
        Vec3::new(lo.x.max(x_lo), lo.y, lo.z),
        Vec3::new(hi.x.min(x_hi), hi.y, hi.z),
    );
    let target = 0.5 * (lo + hi);
    let position = target + 0.7 * (hi - lo).norm() * Vec3::new(0.35, -0.85, 0.4).normalize();
    let f32s = |p: Vec3| [p.x as f32, p.y as f32, p.z as f32];
    let space_view = Pane::View(View {
        class: "3D",
        name: "Ω in space".to_string(),
        origin: paths::SPACE.to_string(),
        contents: vec!["$origin/**".to_string()],
        legend: None,
        eye: Some((f32s(position), f32s(target))),
    });
    let thickness = 2.0 * slab.half_thickness;
    let slab_view = view(
        "2D",
        &format!(
            "Slab through Ω, {} thick: the plane of {} and {}",
            Approx(thickness),
            direction(slab.along),
            direction(slab.up)
        ),
        paths::SLAB,
    );
    let mut panes = vec![
        series_without_legend("Energy E(X)", paths::ENERGY),
        series_without_legend(
            "Wall contacts: on ∂Ω (yellow), attached (blue), detached (green)",
            "contacts",
        ),
    ];
    panes.extend(track_views(options));
    if options.ensemble {
        panes.extend(ensemble_views(&Profile::of(&scene.setup.domain)));
    }
    panes.push(view("TextLog", "Contact events", paths::EVENTS));
    let shares = vec![1.0; panes.len()];
    let series = Pane::Column(panes, shares);
    Layout {
        root: Pane::Row(
            vec![
                Pane::Column(vec![space_view, slab_view], vec![3.0, 2.0]),
                series,
            ],
            vec![3.0, 2.0],
        ),
        timeline: "step".to_string(),
        play: if follow {
            PlayState::Following
        } else {
            PlayState::Playing
        },
    }
}

/// "x₁" for a coordinate direction, the components otherwise.
fn direction(v: Vec3) -> String {
    for (k, name) in ["x₁", "x₂", "x₃"].iter().enumerate() {
        if (v[k].abs() - 1.0).abs() < 1e-12 {
            return name.to_string();
        }
    }
    format!("({}, {}, {})", Approx(v.x), Approx(v.y), Approx(v.z))
}

/// The layout of a `--compare` recording: the energy of every run in one time-series view, and
/// one summary line per run.
pub fn compare_blueprint(title: &str, timeline: &str) -> Layout {
    Layout {
        root: Pane::Column(
            vec![
                view("TimeSeries", title, paths::COMPARE),
                view("TextLog", "Runs", paths::COMPARE_LOG),
            ],
            vec![4.0, 1.0],
        ),
        timeline: timeline.to_string(),
        play: PlayState::Following,
    }
}

/// The `k`-th id of a layout, a well-formed version-4 UUID. Fixed ids (Rerun's builder draws
/// random ones) keep two runs' blueprints alike.
fn id(k: usize) -> Uuid {
    let mut bytes = [0u8; 16];
    bytes[..7].copy_from_slice(b"confine");
    bytes[8..16].copy_from_slice(&(k as u64).to_be_bytes());
    bytes[6] = 0x40 | (bytes[6] & 0x0f);
    bytes[8] = 0x80 | (bytes[8] & 0x3f);
    Uuid { bytes }
}

fn hyphenated(uuid: &Uuid) -> String {
    let hex: String = uuid.bytes.iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "{}-{}-{}-{}-{}",
        &hex[..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..]
    )
}

impl Layout {
    /// Logs `pane` and what it holds under ids from `next`; returns its blueprint path and id.
    fn log_pane(
        stream: &RecordingStream,
        pane: &Pane,
        next: &mut usize,
    ) -> RecordingStreamResult<(String, Uuid)> {
        let uuid = id(*next);
        *next += 1;
        match pane {
            Pane::View(v) => {
                let path = format!("view/{}", hyphenated(&uuid));
                stream.log(
                    format!("{path}/ViewContents"),
                    &ViewContents::new(
                        v.contents
                            .iter()
                            .map(|query| QueryExpression(query.as_str().into())),
                    ),
                )?;
                stream.log(
                    path.as_str(),
                    &ViewBlueprint::new(ViewClass(v.class.into()))
                        .with_display_name(Name(v.name.clone().into()))
                        .with_space_origin(v.origin.as_str()),
                )?;
                if let Some((position, target)) = v.eye {
                    stream.log(
                        format!("{path}/EyeControls3D"),
                        &EyeControls3D::new()
                            .with_position(position)
                            .with_look_target(target)
                            .with_eye_up([0.0, 0.0, 1.0]),
                    )?;
                }
                if v.class == "TimeSeries" {
                    let legend = match v.legend {
                        Some(corner) => PlotLegend::new().with_corner(corner),
                        None => PlotLegend::new().with_visible(false),
                    };
                    stream.log(format!("{path}/PlotLegend"), &legend)?;
                }
                if v.class == "TextLog" {
                    // The step (a button that moves the time cursor there), the level and the
                    // message, without the entity path, the same for every entry. The viewer
                    // sizes the step column to the first entries it shows and then cuts
                    // "#4762" to "#4 …", so every message also starts with its step.
                    let column = |kind, visible| {
                        TextLogColumn(blueprint_data::TextLogColumn {
                            kind,
                            visible: Bool(visible),
                        })
                    };
                    stream.log(
                        format!("{path}/TextLogColumns"),
                        &TextLogColumns::new()
                            .with_timeline_columns([TimelineColumn(
                                blueprint_data::TimelineColumn {
                                    visible: Bool(true),
                                    timeline: "step".into(),
                                },
                            )])
                            .with_text_log_columns([
                                column(TextLogColumnKind::EntityPath, false),
                                column(TextLogColumnKind::LogLevel, true),
                                column(TextLogColumnKind::Body, true),
                            ]),
                    )?;
                }
                Ok((path, uuid))
            }
            Pane::Row(children, shares) | Pane::Column(children, shares) => {
                let mut contents = Vec::with_capacity(children.len());
                for child in children {
                    let (child_path, _) = Self::log_pane(stream, child, next)?;
                    contents.push(IncludedContent(child_path.as_str().into()));
                }
                let path = format!("container/{}", hyphenated(&uuid));
                let shares = shares.iter().map(|&s| Float32(s));
                let container = if matches!(pane, Pane::Row(..)) {
                    ContainerBlueprint::new(ContainerKind::Horizontal)
                        .with_contents(contents)
                        .with_col_shares(shares.map(ColumnShare))
                } else {
                    ContainerBlueprint::new(ContainerKind::Vertical)
                        .with_contents(contents)
                        .with_row_shares(shares.map(RowShare))
                };
                stream.log(path.as_str(), &container)?;
                Ok((path, uuid))
            }
        }
    }

    /// Sends the layout into `rec`'s sinks and makes it the active one, as Rerun's
    /// `with_blueprint` does.
    pub fn send(&self, rec: &RecordingStream) -> RecordingStreamResult<()> {
        let (stream, storage) = RecordingStreamBuilder::new(APP_ID)
            .recording_id(RecordingId::random())
            .blueprint()
            .memory()?;
        // The viewer finds blueprint data on this timeline.
        stream.set_time_sequence("blueprint", 0);
        let mut next = 0;
        let (_, root) = Self::log_pane(&stream, &self.root, &mut next)?;
        stream.log(
            "viewport",
            &ViewportBlueprint::new()
                .with_root_container(RootContainer(root))
                .with_auto_views(AutoViews(Bool(false))),
        )?;
        // The side panels start collapsed: the domain needs the width (a channel is ten times
        // wider than high); one click brings them back.
        for panel in ["blueprint_panel", "selection_panel"] {
            stream.log(
                panel,
                &PanelBlueprint::new().with_state(PanelState::Collapsed),
            )?;
        }
        stream.log(
            "time_panel",
            &TimePanelBlueprint::new()
                .with_timeline(TimelineName(self.timeline.as_str().into()))
                .with_play_state(self.play),
        )?;
        let messages = storage.take();
        let Some(blueprint_id) = messages.iter().find_map(|msg| match msg {
            LogMsg::SetStoreInfo(info) => Some(info.info.store_id.clone()),
            _ => None,
        }) else {
            return Ok(());
        };
        rec.send_blueprint(
            messages,
            BlueprintActivationCommand {
                blueprint_id,
                make_active: true,
                make_default: true,
            },
        );
        Ok(())
    }
}
