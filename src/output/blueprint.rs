//! The layouts the viewer opens with.

use super::paths;
use crate::scene::Scene;
use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Horizontal, SelectionPanel, Spatial2DView,
    TextLogView, TimePanel, TimeSeriesView, Vertical,
};

/// The layout the viewer opens with: the domain with particles and walls, next to (or, for wide
/// domains such as channels, above) the energy and the wall contacts over time, on the `step`
/// timeline. With `follow` the viewer jumps to the newest step and stays there (the natural
/// choice for a live stream); otherwise it plays the run from the start.
pub fn blueprint(scene: &Scene, follow: bool) -> Blueprint {
    let domain_view = Spatial2DView::new("Domain Ω").with_origin(paths::WORLD);
    let energy_view = TimeSeriesView::new("Energy E(X)").with_origin(paths::ENERGY);
    let contact_view = TimeSeriesView::new("Wall contacts").with_origin("contacts");
    let event_view = TextLogView::new("Contact events").with_origin(paths::EVENTS);
    let (lo, hi) = scene.setup.domain.finite_bounding_box();
    let (width, height) = (
        scene.view.wall_x_range.1.max(hi.x) - scene.view.wall_x_range.0.min(lo.x),
        hi.y - lo.y,
    );
    let root: ContainerLike = if !scene.setup.domain.is_bounded() || width > 2.5 * height {
        Vertical::new([
            domain_view.into(),
            Horizontal::new([energy_view.into(), contact_view.into(), event_view.into()]).into(),
        ])
        .with_row_shares([3.0, 2.0])
        .into()
    } else {
        Horizontal::new([
            domain_view.into(),
            Vertical::new([energy_view.into(), contact_view.into(), event_view.into()]).into(),
        ])
        .with_column_shares([3.0, 2.0])
        .into()
    };
    let play = if follow {
        PlayState::Following
    } else {
        PlayState::Playing
    };
    // The side panels start collapsed: the domain needs the width (a channel is ten times wider
    // than high); one click brings them back.
    Blueprint::new(root)
        .with_auto_views(false)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_timeline("step").with_play_state(play))
}

/// The layout of a `--compare` recording: the energy of every run in one time-series view, and
/// one summary line per run.
pub fn compare_blueprint(title: &str, timeline: &str) -> Blueprint {
    Blueprint::new(
        Vertical::new([
            TimeSeriesView::new(title)
                .with_origin(paths::COMPARE)
                .into(),
            TextLogView::new("Runs")
                .with_origin(paths::COMPARE_LOG)
                .into(),
        ])
        .with_row_shares([4.0, 1.0]),
    )
    .with_auto_views(false)
    .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
    .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
    .with_time_panel(
        TimePanel::new()
            .with_timeline(timeline)
            .with_play_state(PlayState::Following),
    )
}
