//! `confine reproduce --space`: the experiments of Section 4 carried into space, run like the
//! planar ones, with snapshots of the slab through the axis and the planar table's observations
//! measured in 3D: no mixing, the density at the sphere, the two lobes, the flow through the
//! pipes and what the cup holds, and E never rising.

use super::collect::Finished;
use super::figures::{round_time, snapshot_view};
use super::measures::{energy_at, on_upstream_face_in_space, shell_density};
use super::observations::{energy_and_detaches, flows, mixing, Flow};
use super::plan::{space_plans, Options};
use super::report::Report;
use super::runner::{run_plans, write_figures, write_file, Difference};
use super::ReproduceError;
use crate::output::svg::{self, Panel};
use crate::output::Slab;
use crate::physics::geometry::{BoundaryQuery, Domain3, ON_WALL_TOLERANCE};
use crate::physics::vectors::{Vec2, Vec3};
use crate::scene::Group;
use std::sync::atomic::AtomicBool;

/// A run in space done.
type FinishedInSpace = Finished<Domain3, 3>;

/// Runs every experiment in space, writing recordings, figures and tables into `options.out`.
pub(super) fn run_space(
    options: &Options,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(&str),
) -> Result<Report, ReproduceError> {
    let out = &options.out;
    let (comparisons, plans) = space_plans(options.quick);
    let mut report = Report::default();
    let finished = run_plans::<Domain3, 3>(out, &comparisons, plans, stop, progress, &mut report)?;
    if report.interrupted.is_some() {
        return Ok(report);
    }
    write_figures(
        out,
        &finished,
        &comparisons,
        slab_figure,
        &Difference {
            plain: "pipe",
            others: ["pipe-bump", "pipe-cup"],
            title: "Pipes with an obstacle: E minus E of the plain pipe",
            file: "energy-pipes-difference.svg",
        },
        &mut report,
    )?;
    observations_in_space(&finished, &mut report);
    write_file(&out.join("table.md"), &report.markdown())?;
    write_file(&out.join("observations.csv"), &report.csv())?;
    Ok(report)
}

/// The snapshots of a run in space: the particles of the slab through the axis, drawn flat in
/// its plane with the section's walls, at the planar experiment's times.
fn slab_figure(f: &FinishedInSpace) -> String {
    let section = f.scene.setup.domain.outer().section();
    let slab = Slab::for_scene(&f.scene);
    let cut: Vec<(f64, Vec<Vec2>, Vec<Group>)> = f
        .data
        .snapshots
        .iter()
        .map(|(t, points)| {
            let (inside, groups): (Vec<Vec2>, Vec<Group>) = points
                .iter()
                .enumerate()
                .filter_map(|(i, p)| {
                    let [u, v] = slab.coordinates(*p)?;
                    let group = f.data.groups.get(i).copied().unwrap_or(Group::Blue);
                    Some((Vec2::new(f64::from(u), f64::from(v)), group))
                })
                .unzip();
            (*t, inside, groups)
        })
        .collect();
    let (view, columns) = snapshot_view(
        section,
        f.scene.view.wall_x_range,
        cut.iter().flat_map(|c| c.1.iter().copied()),
        cut.len(),
    );
    // The slab's thickness is in the recording's slab view; a title holds what fits a panel.
    let titles: Vec<String> = cut
        .iter()
        .map(|(t, points, _)| {
            format!(
                "{}: t = {} ({} in the slab)",
                f.plan.key,
                round_time(*t),
                points.len()
            )
        })
        .collect();
    let panels: Vec<Panel<'_>> = cut
        .iter()
        .zip(&titles)
        .map(|((_, points, groups), title)| Panel {
            title,
            points,
            groups,
        })
        .collect();
    svg::snapshots(section, view, &panels, f.scene.view.point_radius, columns)
}

/// The table of observations in space: the planar table's rows, measured on the runs in space.
fn observations_in_space(finished: &[FinishedInSpace], report: &mut Report) {
    let find = |key: &str| finished.iter().find(|f| f.plan.key == key);
    mixing(finished, report);
    for key in ["ball-case1", "ball-case2"] {
        let Some(f) = find(key) else { continue };
        let inner = shell_density(&f.data.last, Vec3::zeros(), 0.0, 0.5);
        let outer = shell_density(&f.data.last, Vec3::zeros(), 0.9, 1.0);
        let on_wall = f
            .data
            .last
            .iter()
            .filter(|p| f.scene.setup.domain.signed_distance(**p) >= -ON_WALL_TOLERANCE)
            .count();
        report.value(format!("{key}.density.inner"), inner);
        report.value(format!("{key}.density.outer"), outer);
        report.value(format!("{key}.on_boundary"), on_wall as f64);
        let fraction = report.value(
            format!("{key}.on_boundary_fraction"),
            on_wall as f64 / f.scene.setup.run.n as f64,
        );
        report.push(
            key,
            "density higher near the boundary (in space the shell theorem: on the sphere)",
            &format!(
                "particles per unit volume at t = {}: 0.9 ≤ r ≤ 1 / r < 0.5; the fraction on ∂Ω",
                round_time(f.summary.time)
            ),
            format!(
                "{outer:.0} / {inner:.0}; {on_wall} of {} on ∂Ω ({:.1} %)",
                f.scene.setup.run.n,
                100.0 * fraction
            ),
        );
    }
    if let (Some(c1), Some(c2)) = (find("ball-case1"), find("ball-case2")) {
        let (e1, e2) = (
            report.value("ball-case1.final_energy", c1.summary.final_energy),
            report.value("ball-case2.final_energy", c2.summary.final_energy),
        );
        report.push(
            "ball case 1 vs case 2",
            "the positions at the end are comparable",
            &format!("E at t = {} (case 1, case 2)", round_time(c1.summary.time)),
            format!(
                "{e1:.5}, {e2:.5} (differ by {:.1} %)",
                100.0 * (e2 - e1).abs() / e1
            ),
        );
    }
    if let Some(d) = find("dumbbell-revolution") {
        let left = d.data.last.iter().filter(|p| p.x < 0.0).count();
        let right = d.scene.setup.run.n - left;
        report.value("dumbbell-revolution.left", left as f64);
        report.value("dumbbell-revolution.right", right as f64);
        let ratio = report.value(
            "dumbbell-revolution.left_over_right",
            left as f64 / right as f64,
        );
        report.push(
            "dumbbell-revolution",
            "comparable numbers in the two lobes at the end",
            &format!(
                "particles with x₁ < 0 / x₁ > 0 at t = {}",
                round_time(d.summary.time)
            ),
            format!("{left} / {right} = {ratio:.2}"),
        );
        if let Some(c2) = find("ball-case2") {
            let mut parts = Vec::new();
            for (k, share) in [0.125, 1.0].iter().enumerate() {
                let t = share * d.summary.time;
                let (ed, eb) = (energy_at(&d.data, t), energy_at(&c2.data, t));
                report.value(format!("dumbbell-revolution.energy.{k}"), ed);
                report.value(format!("ball-case2.energy.{k}"), eb);
                parts.push(format!("t = {}: {ed:.5} vs {eb:.5}", round_time(t)));
            }
            report.push(
                "dumbbell-revolution vs ball case 2",
                "the dumbbell's energy decreases more slowly",
                "E (dumbbell vs ball case 2)",
                parts.join("; "),
            );
        }
    }
    flows(
        finished,
        report,
        &Flow {
            keys: ["pipe", "pipe-bump", "pipe-cup"],
            conduit: "pipe",
            names: "pipe, bump, cup",
            slowed_by: "the obstacle on the axis slows it",
        },
        |f, points| on_upstream_face_in_space(&f.scene.setup.domain, points),
    );
    energy_and_detaches(finished, report);
}
