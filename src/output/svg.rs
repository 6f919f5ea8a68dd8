//! Figures as hand-written SVG: particle snapshots with the walls, and line plots of energies.
//! SVG keeps the figures small and exact (no raster dependency); browsers, GitHub and every
//! image viewer draw them.

use super::palette::{group_rgb, hex, FIGURE_WALL};
use crate::physics::geometry::Domain;
use crate::physics::vectors::Vec2;
use crate::scene::Group;
use std::fmt::Write;

/// One panel of a snapshot figure: the particles at one time.
#[derive(Debug, Clone, Copy)]
pub struct Panel<'a> {
    /// Above the panel.
    pub title: &'a str,
    /// The particles.
    pub points: &'a [Vec2],
    /// Their colour groups.
    pub groups: &'a [Group],
}

/// Where a figure shows the plane: the box [lo, hi] and its width in pixels.
#[derive(Debug, Clone, Copy)]
pub struct View {
    /// Lower left corner.
    pub lo: Vec2,
    /// Upper right corner.
    pub hi: Vec2,
    /// Width of the drawing in pixels.
    pub width_px: f64,
}

impl View {
    fn scale(&self) -> f64 {
        self.width_px / (self.hi.x - self.lo.x)
    }

    fn height_px(&self) -> f64 {
        (self.hi.y - self.lo.y) * self.scale()
    }

    /// Pixel coordinates inside a panel whose top left corner is (x0, y0): x₂ points up.
    fn pixel(&self, p: Vec2, x0: f64, y0: f64) -> (f64, f64) {
        let s = self.scale();
        (x0 + (p.x - self.lo.x) * s, y0 + (self.hi.y - p.y) * s)
    }
}

const TITLE_PX: f64 = 18.0;
const GAP_PX: f64 = 12.0;

/// Panels side by side, `columns` per row, each with the walls of `domain` and the particles
/// drawn as discs of `point_radius` (in domain units, at least one pixel across).
pub fn snapshots(
    domain: &Domain,
    view: View,
    panels: &[Panel<'_>],
    point_radius: f64,
    columns: usize,
) -> String {
    let columns = columns.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(columns);
    let (pw, ph) = (view.width_px, view.height_px());
    let width = columns as f64 * (pw + GAP_PX) + GAP_PX;
    let height = rows as f64 * (ph + TITLE_PX + GAP_PX) + GAP_PX;
    let mut svg = header(width, height);
    let walls = domain.polylines(1e-4, (view.lo.x, view.hi.x));
    // A zero-length path segment with a round cap is a disc: one short command per particle
    // keeps figures of thousands of particles small.
    let dot = (2.0 * point_radius * view.scale()).max(1.0);
    for (k, panel) in panels.iter().enumerate() {
        let x0 = GAP_PX + (k % columns) as f64 * (pw + GAP_PX);
        let y0 = GAP_PX + (k / columns) as f64 * (ph + TITLE_PX + GAP_PX) + TITLE_PX;
        let _ = writeln!(
            svg,
            r#"<text x="{:.1}" y="{:.1}" font-size="13" text-anchor="middle">{}</text>"#,
            x0 + pw / 2.0,
            y0 - 5.0,
            escape(panel.title)
        );
        let _ = writeln!(
            svg,
            r#"<clipPath id="panel{k}"><rect x="{x0:.1}" y="{y0:.1}" width="{pw:.1}" height="{ph:.1}"/></clipPath>"#
        );
        let _ = writeln!(svg, r#"<g clip-path="url(#panel{k})">"#);
        for line in &walls {
            let mut d = String::new();
            for (i, p) in line.iter().enumerate() {
                let (x, y) = view.pixel(*p, x0, y0);
                let _ = write!(d, "{}{x:.1} {y:.1}", if i == 0 { "M" } else { "L" });
            }
            let closed = line.len() > 2 && (line[0] - line[line.len() - 1]).norm() < 1e-9;
            let _ = writeln!(
                svg,
                r#"<path d="{d}{}" fill="none" stroke="{FIGURE_WALL}" stroke-width="1.5"/>"#,
                if closed { "Z" } else { "" }
            );
        }
        for group in [Group::Red, Group::Blue] {
            let colour = hex(group_rgb(group));
            let mut d = String::new();
            for (p, &of) in panel.points.iter().zip(panel.groups) {
                if of == group {
                    let (x, y) = view.pixel(*p, x0, y0);
                    let _ = write!(d, "M{x:.1} {y:.1}h0");
                }
            }
            if !d.is_empty() {
                let _ = writeln!(
                    svg,
                    r#"<path d="{d}" stroke="{colour}" stroke-width="{dot:.2}" stroke-linecap="round"/>"#
                );
            }
        }
        svg.push_str("</g>\n");
    }
    svg.push_str("</svg>\n");
    svg
}

/// One curve of a line plot.
#[derive(Debug, Clone)]
pub struct Series {
    /// In the legend.
    pub label: String,
    /// `#rrggbb`.
    pub colour: &'static str,
    /// (x, y) in order.
    pub points: Vec<(f64, f64)>,
}

const PLOT_W: f64 = 560.0;
const PLOT_H: f64 = 300.0;
const MARGIN_LEFT: f64 = 72.0;
const MARGIN_RIGHT: f64 = 16.0;
const MARGIN_TOP: f64 = 30.0;
const MARGIN_BOTTOM: f64 = 44.0;

/// A line plot of `series` with axes, ticks and a legend.
pub fn line_plot(title: &str, x_label: &str, y_label: &str, series: &[Series]) -> String {
    let all = || series.iter().flat_map(|s| s.points.iter());
    let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = all().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), &(x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
    );
    if !(x_lo.is_finite() && y_lo.is_finite()) {
        (x_lo, x_hi, y_lo, y_hi) = (0.0, 1.0, 0.0, 1.0);
    }
    if x_hi <= x_lo {
        x_hi = x_lo + 1.0;
    }
    if y_hi <= y_lo {
        y_hi = y_lo + 1e-9_f64.max(y_lo.abs() * 1e-6);
    }
    let pad = 0.04 * (y_hi - y_lo);
    let (y_lo, y_hi) = (y_lo - pad, y_hi + pad);
    let mut svg = header(
        MARGIN_LEFT + PLOT_W + MARGIN_RIGHT,
        MARGIN_TOP + PLOT_H + MARGIN_BOTTOM,
    );
    let axes = Axes {
        x0: MARGIN_LEFT,
        width: PLOT_W,
        x: (x_lo, x_hi),
        y: (y_lo, y_hi),
        ticks: [(x_lo, x_hi), (y_lo, y_hi)].map(|(lo, hi)| {
            ticks(lo, hi)
                .into_iter()
                .map(|v| (v, tick_label(v)))
                .collect()
        }),
        clip_id: "plot".into(),
        few_points: false,
        legend_x: MARGIN_LEFT + PLOT_W - 170.0,
    };
    draw_plot(&mut svg, &axes, [title, x_label, y_label], series);
    svg.push_str("</svg>\n");
    svg
}

/// Log–log plots side by side, one per panel (a title and its curves), each over the whole
/// decades around its points, with a tick at every power of ten, a dot at every point and the
/// legend in the upper left corner (which curves that fall with decreasing x leave free). Points
/// a log axis cannot show (x ≤ 0 or y ≤ 0, not finite) are left out.
pub fn log_log_plot(panels: &[(&str, &[Series])], x_label: &str, y_label: &str) -> String {
    // Two panels side by side are about as wide as a line plot and a half.
    let (width, panel_w) = (400.0, MARGIN_LEFT + 400.0 + MARGIN_RIGHT);
    let panels_w = panel_w * panels.len().max(1) as f64;
    let mut svg = header(panels_w, MARGIN_TOP + PLOT_H + MARGIN_BOTTOM);
    for (k, (title, series)) in panels.iter().enumerate() {
        let logs: Vec<Series> = series
            .iter()
            .map(|s| Series {
                points: s
                    .points
                    .iter()
                    .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
                    .map(|(x, y)| (x.log10(), y.log10()))
                    .collect(),
                ..s.clone()
            })
            .collect();
        let decades = |of: fn(&(f64, f64)) -> f64| {
            let values = || logs.iter().flat_map(|s| s.points.iter()).map(of);
            let lo = values().fold(f64::INFINITY, f64::min).floor();
            let hi = values().fold(f64::NEG_INFINITY, f64::max).ceil();
            if lo.is_finite() {
                (lo, hi.max(lo + 1.0))
            } else {
                (0.0, 1.0)
            }
        };
        let (x, y) = (decades(|p| p.0), decades(|p| p.1));
        let x0 = k as f64 * panel_w + MARGIN_LEFT;
        let axes = Axes {
            x0,
            width,
            x,
            y,
            ticks: [decade_ticks(x), decade_ticks(y)],
            clip_id: format!("plot{k}"),
            few_points: true,
            legend_x: x0 + 10.0,
        };
        draw_plot(&mut svg, &axes, [title, x_label, y_label], &logs);
    }
    svg.push_str("</svg>\n");
    svg
}

/// Ticks at the powers of ten of the decades [lo, hi] (base-10 logarithms), labelled 10⁻³.
fn decade_ticks((lo, hi): (f64, f64)) -> Vec<(f64, String)> {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    ((lo as i32)..=(hi as i32))
        .map(|k| {
            let exponent: String = k
                .to_string()
                .chars()
                .map(|c| c.to_digit(10).map_or('⁻', |d| DIGITS[d as usize]))
                .collect();
            (f64::from(k), format!("10{exponent}"))
        })
        .collect()
}

/// Where a plot lies in its figure and what its axes show.
struct Axes {
    /// The left edge of the plotting area, and its width.
    x0: f64,
    width: f64,
    /// The ranges shown, in the coordinates of the series drawn.
    x: (f64, f64),
    y: (f64, f64),
    /// (position, label) along x and along y.
    ticks: [Vec<(f64, String)>; 2],
    /// Of the clip path that keeps the curves inside the frame; unique in the figure.
    clip_id: String,
    /// Curves of a few points: a dot at every point, and none left out (long curves keep the
    /// extremes of every pixel column).
    few_points: bool,
    legend_x: f64,
}

/// A plot's title, frame, ticks, axis labels, curves and legend.
fn draw_plot(svg: &mut String, axes: &Axes, text: [&str; 3], series: &[Series]) {
    let [title, x_label, y_label] = text;
    let (x0, width, bottom) = (axes.x0, axes.width, MARGIN_TOP + PLOT_H);
    let ((x_lo, x_hi), (y_lo, y_hi)) = (axes.x, axes.y);
    let px = |x: f64| x0 + (x - x_lo) / (x_hi - x_lo) * width;
    let py = |y: f64| MARGIN_TOP + (y_hi - y) / (y_hi - y_lo) * PLOT_H;
    let _ = writeln!(
        svg,
        r#"<text x="{:.1}" y="18" font-size="14" text-anchor="middle">{}</text>"#,
        x0 + width / 2.0,
        escape(title)
    );
    let _ = writeln!(
        svg,
        r##"<rect x="{x0}" y="{MARGIN_TOP}" width="{width}" height="{PLOT_H}" fill="none" stroke="#000"/>"##
    );
    for (x, label) in &axes.ticks[0] {
        let _ = writeln!(
            svg,
            r##"<line x1="{0:.1}" y1="{1:.1}" x2="{0:.1}" y2="{2:.1}" stroke="#000"/><text x="{0:.1}" y="{3:.1}" font-size="11" text-anchor="middle">{4}</text>"##,
            px(*x),
            bottom,
            bottom + 5.0,
            bottom + 17.0,
            label
        );
    }
    for (y, label) in &axes.ticks[1] {
        let _ = writeln!(
            svg,
            r##"<line x1="{0:.1}" y1="{1:.1}" x2="{2:.1}" y2="{1:.1}" stroke="#000"/><text x="{3:.1}" y="{4:.1}" font-size="11" text-anchor="end">{5}</text>"##,
            x0 - 5.0,
            py(*y),
            x0,
            x0 - 7.0,
            py(*y) + 4.0,
            label
        );
    }
    let _ = writeln!(
        svg,
        r#"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle">{}</text>"#,
        x0 + width / 2.0,
        bottom + MARGIN_BOTTOM - 8.0,
        escape(x_label)
    );
    let _ = writeln!(
        svg,
        r#"<text transform="translate({:.0} {:.1}) rotate(-90)" font-size="12" text-anchor="middle">{}</text>"#,
        x0 - MARGIN_LEFT + 14.0,
        MARGIN_TOP + PLOT_H / 2.0,
        escape(y_label)
    );
    let clip = &axes.clip_id;
    let _ = writeln!(
        svg,
        r#"<clipPath id="{clip}"><rect x="{x0}" y="{MARGIN_TOP}" width="{width}" height="{PLOT_H}"/></clipPath>"#
    );
    for (k, s) in series.iter().enumerate() {
        let mut d = String::new();
        let mut dots = String::new();
        let points = if axes.few_points {
            s.points.clone()
        } else {
            decimate(&s.points, x_lo, x_hi)
        };
        // Dots shrink with the series index, so that curves that coincide all stay visible.
        let radius = (4.5 - k as f64).max(1.5);
        for (i, &(x, y)) in points.iter().enumerate() {
            let (x, y) = (px(x), py(y));
            let _ = write!(d, "{}{x:.1} {y:.1}", if i == 0 { "M" } else { "L" });
            let _ = write!(dots, r#"<circle cx="{x:.1}" cy="{y:.1}" r="{radius}"/>"#);
        }
        let _ = writeln!(
            svg,
            r#"<path d="{d}" fill="none" stroke="{}" stroke-width="1.3" clip-path="url(#{clip})"/>"#,
            s.colour
        );
        if axes.few_points {
            let _ = writeln!(svg, r#"<g fill="{}">{dots}</g>"#, s.colour);
        }
    }
    for (k, s) in series.iter().enumerate() {
        let (x, y) = (axes.legend_x, MARGIN_TOP + 14.0 + 16.0 * k as f64);
        let _ = writeln!(
            svg,
            r#"<line x1="{x:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{}" stroke-width="2"/><text x="{:.1}" y="{:.1}" font-size="11">{}</text>"#,
            y - 4.0,
            x + 22.0,
            y - 4.0,
            s.colour,
            x + 28.0,
            y,
            escape(&s.label)
        );
    }
}

fn header(width: f64, height: f64) -> String {
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n"
    )
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// About five round tick values covering [lo, hi].
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let raw = (hi - lo) / 5.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * magnitude);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn tick_label(v: f64) -> String {
    let text = format!("{:.6}", v);
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".to_string()
    } else {
        text.to_string()
    }
}

/// At most two points (the lowest and the highest) per pixel column, in time order: long series
/// stay small while every spike still shows.
fn decimate(points: &[(f64, f64)], x_lo: f64, x_hi: f64) -> Vec<(f64, f64)> {
    let columns = PLOT_W as usize;
    if points.len() <= 2 * columns {
        return points.to_vec();
    }
    let mut out = Vec::with_capacity(2 * columns + 2);
    let column = |x: f64| (((x - x_lo) / (x_hi - x_lo)) * columns as f64) as i64;
    let mut start = 0;
    while start < points.len() {
        let c = column(points[start].0);
        let mut end = start;
        while end < points.len() && column(points[end].0) == c {
            end += 1;
        }
        let bucket = &points[start..end];
        let lowest = bucket
            .iter()
            .enumerate()
            .min_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
            .map(|(i, _)| i)
            .unwrap_or(0);
        let highest = bucket
            .iter()
            .enumerate()
            .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
            .map(|(i, _)| i)
            .unwrap_or(0);
        let (a, b) = (lowest.min(highest), lowest.max(highest));
        out.push(bucket[a]);
        if b != a {
            out.push(bucket[b]);
        }
        start = end;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside_the_range() {
        assert_eq!(ticks(0.0, 3000.0), vec![0.0, 1000.0, 2000.0, 3000.0]);
        let t = ticks(0.7512, 0.7831);
        assert!(t.len() >= 3 && t.iter().all(|v| (0.7512..=0.7831).contains(v)));
        assert_eq!(tick_label(0.755), "0.755");
        assert_eq!(tick_label(2000.0), "2000");
    }

    #[test]
    fn a_snapshot_draws_every_particle_once_in_its_colour_inside_its_panel() {
        use crate::physics::geometry::{Contour, Role};
        let disk = Domain::new(vec![(Contour::circle(Vec2::zeros(), 1.0), Role::Outer)]).unwrap();
        let points = [
            Vec2::new(0.0, 0.0),
            Vec2::new(0.5, 0.5),
            Vec2::new(-0.9, 0.0),
        ];
        let groups = [Group::Red, Group::Red, Group::Blue];
        let view = View {
            lo: Vec2::repeat(-1.0),
            hi: Vec2::repeat(1.0),
            width_px: 200.0,
        };
        let panel = Panel {
            title: "t = 0",
            points: &points,
            groups: &groups,
        };
        let svg = snapshots(&disk, view, &[panel, panel], 0.01, 2);
        assert_eq!(svg.matches("h0").count(), 6);
        assert_eq!(svg.matches(&hex(group_rgb(Group::Red))).count(), 2);
        assert_eq!(svg.matches(&hex(group_rgb(Group::Blue))).count(), 2);
        // The centre of the disk is the centre of the first panel (x₂ up: y = top + (1 − 0)·100).
        assert!(svg.contains(&format!(
            "M{:.1} {:.1}h0",
            GAP_PX + 100.0,
            GAP_PX + TITLE_PX + 100.0
        )));
    }

    #[test]
    fn a_log_log_plot_spans_whole_decades_and_leaves_out_what_a_log_axis_cannot_show() {
        let (label, colour) = ("a & b".to_string(), "#1f77b4");
        let points = vec![(0.1, 0.001), (0.0, 1.0), (1.0, 0.02), (10.0, f64::NAN)];
        let series = [Series {
            label,
            colour,
            points,
        }];
        let svg = log_log_plot(&[("panel", &series[..]); 2], "Δt", "error");
        assert_eq!(svg.matches("<circle").count(), 4, "two points per panel");
        assert_eq!(svg.matches("a &amp; b").count(), 2);
        assert!(svg.contains(r#"id="plot0""#) && svg.contains(r#"id="plot1""#));
        // x over 10⁻¹ … 10⁰, y over 10⁻³ … 10⁻¹, in each of the two panels.
        for (decade, n) in [("10⁰", 2), ("10⁻¹", 4), ("10⁻²", 2), ("10⁻³", 2)] {
            assert_eq!(svg.matches(&format!(">{decade}<")).count(), n, "{decade}");
        }
        // (0.1, 0.001) is the lower left corner of the first panel: x and y from whole decades.
        let corner = format!(r#"cx="{MARGIN_LEFT:.1}" cy="{:.1}""#, MARGIN_TOP + PLOT_H);
        assert!(svg.contains(&corner), "{svg}");
    }

    #[test]
    fn decimation_keeps_the_extremes_of_every_column() {
        let points: Vec<(f64, f64)> = (0..10_000)
            .map(|k| (k as f64, if k == 5_003 { 9.0 } else { 0.0 }))
            .collect();
        let kept = decimate(&points, 0.0, 9_999.0);
        assert!(kept.len() <= 2 * PLOT_W as usize + 2);
        assert!(kept.contains(&(5_003.0, 9.0)));
        assert!(kept.windows(2).all(|w| w[0].0 < w[1].0));
    }
}
