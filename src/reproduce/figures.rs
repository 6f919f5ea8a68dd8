//! The SVG figures of the reproduction: snapshots at the paper's times and the energy plots.

use super::collect::Collected;
use super::collect::Finished;
use super::plan::{ComparisonPlan, Membership};
use crate::output::palette::SERIES_COLOURS;
use crate::output::svg::{self, Panel, Series, View};
use crate::physics::geometry::Domain;
use crate::physics::vectors::Vec2;

/// Drawn width of one snapshot panel of the unit disk (or the unit ball's section), in pixels.
const DISK_PANEL_PX: f64 = 250.0;

/// The snapshots of a run at the paper's times, with the walls.
pub(super) fn snapshot_figure(f: &Finished) -> String {
    let domain = &f.scene.setup.domain;
    let (view, columns) = snapshot_view(
        domain,
        f.scene.view.wall_x_range,
        f.data.snapshots.iter().flat_map(|s| s.1.iter().copied()),
        f.data.snapshots.len(),
    );
    let titles: Vec<String> = f
        .data
        .snapshots
        .iter()
        .map(|(t, _)| format!("{}: t = {}", f.plan.key, round_time(*t)))
        .collect();
    let panels: Vec<Panel<'_>> = f
        .data
        .snapshots
        .iter()
        .zip(&titles)
        .map(|((_, points), title)| Panel {
            title,
            points,
            groups: &f.data.groups,
        })
        .collect();
    svg::snapshots(domain, view, &panels, f.scene.view.point_radius, columns)
}

/// Where `panels` snapshots of `domain` show the plane, and in how many columns: a bounded
/// domain's box, one panel per column (two for a wide one); an unbounded one's walls over
/// `wall_x_range` widened to wherever `points` went, one wide panel per row.
pub(super) fn snapshot_view(
    domain: &Domain,
    wall_x_range: (f64, f64),
    points: impl Iterator<Item = Vec2>,
    panels: usize,
) -> (View, usize) {
    let (mut lo, mut hi) = domain.finite_bounding_box();
    if !domain.is_bounded() {
        lo.x = wall_x_range.0;
        hi.x = wall_x_range.1;
        for p in points {
            lo.x = lo.x.min(p.x);
            hi.x = hi.x.max(p.x);
        }
    }
    let pad = 0.04 * (hi.y - lo.y);
    let (lo, hi) = (lo - Vec2::repeat(pad), hi + Vec2::repeat(pad));
    let aspect = (hi.x - lo.x) / (hi.y - lo.y);
    let (width_px, columns) = if !domain.is_bounded() {
        (1000.0, 1)
    } else if aspect > 1.5 {
        (DISK_PANEL_PX * aspect * 0.8, 2)
    } else {
        (DISK_PANEL_PX, panels)
    };
    (View { lo, hi, width_px }, columns)
}

pub(super) fn round_time(t: f64) -> String {
    let rounded = (t * 1000.0).round() / 1000.0;
    format!("{rounded}")
}

pub(super) fn energy_figure<W, const D: usize>(
    finished: &[Finished<W, D>],
    index: usize,
    plan: &ComparisonPlan,
) -> String {
    let mut curves: Vec<(&Membership, &Collected<D>)> = finished
        .iter()
        .flat_map(|f| {
            f.plan
                .compare
                .iter()
                .filter(|m| m.comparison == index)
                .map(move |m| (m, &f.data))
        })
        .collect();
    if plan.timeline == "rescaled_time" {
        // In the order of n (time scale 1/n), which is the order of the curves from the bottom.
        curves.sort_by(|a, b| b.0.time_scale.total_cmp(&a.0.time_scale));
    }
    let series: Vec<Series> = curves
        .iter()
        .enumerate()
        .map(|(k, (m, data))| Series {
            label: m.label.replace('=', " = "),
            colour: SERIES_COLOURS[k % SERIES_COLOURS.len()],
            points: data
                .energy
                .iter()
                .map(|&(t, e)| (t * m.time_scale, e))
                .collect(),
        })
        .collect();
    svg::line_plot(&plan.title, plan.x_label, "E(X(t))", &series)
}

/// The energies of the runs `others` less that of the run `plain`, against t: what an obstacle
/// costs, where the drive's term dominates every energy and the curves lie on top of each other.
/// `None` unless `plain` finished.
pub(super) fn difference_figure<W, const D: usize>(
    finished: &[Finished<W, D>],
    plain: &str,
    others: &[&str],
    title: &str,
) -> Option<String> {
    let plain = finished.iter().find(|f| f.plan.key == plain)?;
    let series: Vec<Series> = others
        .iter()
        .filter_map(|key| finished.iter().find(|f| f.plan.key == *key))
        .enumerate()
        .map(|(k, f)| Series {
            label: format!("{} − {}", f.plan.key, plain.plan.key),
            colour: SERIES_COLOURS[k + 1],
            points: f
                .data
                .energy
                .iter()
                .zip(&plain.data.energy)
                .map(|(&(t, e), &(_, e_plain))| (t, e - e_plain))
                .collect(),
        })
        .collect();
    Some(svg::line_plot(
        title,
        "t",
        &format!("E − E({})", plain.plan.key),
        &series,
    ))
}
