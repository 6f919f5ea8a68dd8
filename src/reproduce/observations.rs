//! The paper's observations, each measured on the runs: one row of the table per observation,
//! and the named numbers behind it.

use super::collect::Finished;
use super::figures::round_time;
use super::measures::{
    annulus_density, energy_at, on_upstream_face, other_colour_neighbours, percent,
};
use super::plan::n_series;
use super::plan::FLUX_LINE;
use super::report::Report;
use crate::physics::geometry::{BoundaryQuery, ON_WALL_TOLERANCE};
use crate::physics::vectors::{Vec2, Vector};
use crate::scene::Group;

/// The table of observations: every observation of the paper, measured on the finished runs.
pub(super) fn observations(finished: &[Finished], quick: bool, report: &mut Report) {
    let find = |key: &str| finished.iter().find(|f| f.plan.key == key);
    mixing(finished, report);
    for key in ["circle-case1", "circle-case2"] {
        let Some(f) = find(key) else { continue };
        let inner = annulus_density(&f.data.last, Vec2::zeros(), 0.0, 0.5);
        let outer = annulus_density(&f.data.last, Vec2::zeros(), 0.9, 1.0);
        let on_wall = f
            .data
            .last
            .iter()
            .filter(|p| f.scene.setup.domain.signed_distance(**p) >= -ON_WALL_TOLERANCE)
            .count();
        report.value(format!("{key}.density.inner"), inner);
        report.value(format!("{key}.density.outer"), outer);
        let ratio = report.value(format!("{key}.density.ratio"), outer / inner);
        report.value(format!("{key}.on_boundary"), on_wall as f64);
        report.push(
            key,
            "density higher near the boundary",
            &format!(
                "particles per unit area at t = {}: 0.9 ≤ r ≤ 1 / r < 0.5 (on ∂Ω)",
                round_time(f.summary.time)
            ),
            format!(
                "{outer:.0} / {inner:.0} = {ratio:.2} ({on_wall} of {} on ∂Ω)",
                f.scene.setup.run.n
            ),
        );
    }
    if let (Some(c1), Some(c2)) = (find("circle-case1"), find("circle-case2")) {
        let (e1, e2) = (
            report.value("circle-case1.final_energy", c1.summary.final_energy),
            report.value("circle-case2.final_energy", c2.summary.final_energy),
        );
        report.push(
            "circle case 1 vs case 2",
            "the positions at t = 3000 are comparable",
            &format!("E at t = {} (case 1, case 2)", round_time(c1.summary.time)),
            format!(
                "{e1:.5}, {e2:.5} (differ by {})",
                percent((e2 - e1).abs() / e1)
            ),
        );
    }
    let dt_runs: Vec<&Finished> = finished
        .iter()
        .filter(|f| f.plan.compare.iter().any(|m| m.comparison == 1))
        .collect();
    if !dt_runs.is_empty() {
        let mut parts = Vec::new();
        for f in &dt_runs {
            let rises = report.value(
                format!("dt{}.energy_rises", f.scene.setup.run.dt),
                f.data.rises as f64,
            );
            report.value(
                format!("dt{}.steps", f.scene.setup.run.dt),
                f.summary.steps as f64,
            );
            parts.push(format!(
                "Δt = {}: {} of {}",
                f.scene.setup.run.dt, rises, f.summary.steps
            ));
        }
        report.push(
            "circle case 2, Δt = 0.5 vs 3",
            "Δt = 3 shows energy peaks throughout",
            &format!(
                "steps in which E rose, n = 3000, t ≤ {}",
                dt_runs[0].summary.time
            ),
            parts.join("; "),
        );
    }
    let n_values = n_series(quick);
    let n_runs: Vec<(usize, f64)> = n_values
        .iter()
        .filter_map(|&n| {
            finished
                .iter()
                .find(|f| {
                    f.scene.setup.run.n == n && f.plan.compare.iter().any(|m| m.comparison == 2)
                })
                .map(|f| (n, f.summary.final_energy))
        })
        .collect();
    if n_runs.len() == n_values.len() {
        for &(n, e) in &n_runs {
            report.value(format!("energy_n.{n}"), e);
        }
        let gaps: Vec<f64> = n_runs.windows(2).map(|w| w[1].1 - w[0].1).collect();
        for (k, gap) in gaps.iter().enumerate() {
            report.value(format!("energy_n.gap{k}"), *gap);
        }
        let ratios: Vec<f64> = gaps.windows(2).map(|w| w[1] / w[0]).collect();
        let mean_ratio = ratios.iter().sum::<f64>() / ratios.len() as f64;
        report.value("energy_n.mean_gap_ratio", mean_ratio);
        // Gaps that shrink by a factor ρ per doubling of n fall like n^{−log2(1/ρ)}.
        let rate = report.value("energy_n.gap_exponent", -mean_ratio.log2());
        report.push(
            "circle case 1, five n",
            "E increases with n at fixed t/n; the gaps shrink",
            &format!(
                "E at t/n = 1 for n = {}; the gaps between successive n; their ratio",
                n_runs
                    .iter()
                    .map(|r| r.0.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            format!(
                "{}; gaps {}; ratio {:.2} per doubling of n (gaps ∝ n^−{rate:.2})",
                n_runs
                    .iter()
                    .map(|r| format!("{:.5}", r.1))
                    .collect::<Vec<_>>()
                    .join(", "),
                gaps.iter()
                    .map(|g| format!("{g:.5}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                mean_ratio
            ),
        );
    }
    if let Some(d) = find("dumbbell") {
        let left = d.data.last.iter().filter(|p| p.x < 0.0).count();
        let right = d.scene.setup.run.n - left;
        report.value("dumbbell.left", left as f64);
        report.value("dumbbell.right", right as f64);
        let ratio = report.value("dumbbell.left_over_right", left as f64 / right as f64);
        report.push(
            "dumbbell",
            "comparable numbers in the two lobes at t = 2000",
            &format!(
                "particles with x₁ < 0 / x₁ > 0 at t = {}",
                round_time(d.summary.time)
            ),
            format!("{left} / {right} = {ratio:.2}"),
        );
        if let Some(c2) = find("circle-case2") {
            let times = [0.125, 1.0].map(|s| s * d.summary.time);
            let mut parts = Vec::new();
            for (k, t) in times.iter().enumerate() {
                let (ed, ec) = (energy_at(&d.data, *t), energy_at(&c2.data, *t));
                report.value(format!("dumbbell.energy.{k}"), ed);
                report.value(format!("circle-case2.energy.{k}"), ec);
                parts.push(format!("t = {}: {ed:.5} vs {ec:.5}", round_time(*t)));
            }
            report.push(
                "dumbbell vs circle case 2",
                "the dumbbell's energy decreases more slowly",
                "E (dumbbell vs case 2)",
                parts.join("; "),
            );
        }
    }
    flows(
        finished,
        report,
        &Flow {
            keys: ["channel", "channel-bump", "channel-horseshoe"],
            conduit: "channel",
            names: "channel, bump, horseshoe",
            slowed_by: "the horseshoe slows it",
        },
        |f, points| on_upstream_face(&f.scene, points),
    );
    energy_and_detaches(finished, report);
}

/// No mixing: the colours of every experiment with a figure, at its start and its end.
pub(super) fn mixing<W, const D: usize>(finished: &[Finished<W, D>], report: &mut Report) {
    for f in finished.iter().filter(|f| f.plan.record) {
        let start = f
            .data
            .snapshots
            .first()
            .map(|s| s.1.as_slice())
            .unwrap_or(&[]);
        let before = report.value(
            format!("{}.other_colour_neighbours.start", f.plan.key),
            other_colour_neighbours(start, &f.data.groups),
        );
        let after = report.value(
            format!("{}.other_colour_neighbours.end", f.plan.key),
            other_colour_neighbours(&f.data.last, &f.data.groups),
        );
        // With the colours shuffled at random, a particle's nearest neighbour has the other
        // colour with probability 2p(1 − p) for a red fraction p.
        let red = f.data.groups.iter().filter(|&&g| g == Group::Red).count() as f64
            / f.data.groups.len().max(1) as f64;
        let random = report.value(
            format!("{}.other_colour_neighbours.random", f.plan.key),
            2.0 * red * (1.0 - red),
        );
        report.push(
            &f.plan.key,
            if f.plan.key == "channel-horseshoe" || f.plan.key == "pipe-cup" {
                "a small mixing effect after the obstacle"
            } else {
                "no mixing of red and blue"
            },
            &format!(
                "particles whose nearest neighbour has the other colour, t = 0 → {} (a random mix: {})",
                round_time(f.summary.time),
                percent(random)
            ),
            format!("{} → {}", percent(before), percent(after)),
        );
    }
}

/// Prop. 3.2 and 2.5 along every run at the paper's Δt: E never rises, and particles leave the
/// wall tangentially (in the disk and the ball not at all: the footnote of Section 4.1).
pub(super) fn energy_and_detaches<W, const D: usize>(
    finished: &[Finished<W, D>],
    report: &mut Report,
) {
    for f in finished.iter().filter(|f| f.plan.record) {
        let key = &f.plan.key;
        let rises = report.value(format!("{key}.energy_rises"), f.data.rises as f64);
        let mut angles = f.data.detach_angles.clone();
        angles.sort_by(f64::total_cmp);
        report.value(format!("{key}.detach_events"), angles.len() as f64);
        let detaches = match (angles.get(angles.len() / 2), angles.last()) {
            (Some(&median), Some(&largest)) => {
                report.value(format!("{key}.detach_angle_median"), median);
                report.value(format!("{key}.detach_angle_largest"), largest);
                format!(
                    "{} detaches at {median:.2}° (median), {largest:.2}° (largest)",
                    angles.len()
                )
            }
            _ => "no detach".to_string(),
        };
        report.push(
            key,
            if key.starts_with("circle") {
                "E never increases; nothing leaves the wall of the disk"
            } else if key.starts_with("ball") {
                "E never increases; nothing leaves the wall of the ball"
            } else {
                "E never increases; particles leave the wall tangentially"
            },
            &format!(
                "steps in which E rose; detach events and their angle to the wall, Δt = {}",
                f.scene.setup.run.dt
            ),
            format!("{rises} of {}; {detaches}", f.summary.steps),
        );
    }
}

/// The three runs of a flow past obstacles: the plain conduit, with a bump, with an obstacle in
/// its middle, and how the table names them.
pub(super) struct Flow {
    /// The experiments, plain first, the held obstacle last.
    pub(super) keys: [&'static str; 3],
    /// "channel" or "pipe".
    pub(super) conduit: &'static str,
    /// The three in words, for the energy row.
    pub(super) names: &'static str,
    /// What the paper says of the last obstacle's energy decay.
    pub(super) slowed_by: &'static str,
}

/// The flow through the conduits: particles past [`FLUX_LINE`] and the flux over the second
/// half of the run, the particles `on_face` finds on an obstacle's upstream half at three
/// quarters and at the end, and the energies at half time.
pub(super) fn flows<W, const D: usize>(
    finished: &[Finished<W, D>],
    report: &mut Report,
    flow: &Flow,
    on_face: impl Fn(&Finished<W, D>, &[Vector<D>]) -> Option<usize>,
) {
    let runs: Vec<&Finished<W, D>> = flow
        .keys
        .iter()
        .filter_map(|key| finished.iter().find(|f| f.plan.key == *key))
        .collect();
    let held = flow.keys[2];
    for f in &runs {
        let key = &f.plan.key;
        let end = f.summary.time;
        let passed_end = f.data.passed.last().map_or(0, |p| p.1);
        let passed_half = f
            .data
            .passed
            .iter()
            .find(|p| p.0 >= 0.5 * end - 1e-9)
            .map_or(0, |p| p.1);
        report.value(format!("{key}.passed"), passed_end as f64);
        let flux = report.value(
            format!("{key}.flux"),
            (passed_end - passed_half) as f64 / (0.5 * end),
        );
        report.push(
            key,
            &format!("flow through the {} per unit time", flow.conduit),
            &format!(
                "particles past x₁ = {FLUX_LINE} at t = {}; flux over t ∈ [{}, {}]",
                round_time(end),
                round_time(0.5 * end),
                round_time(end)
            ),
            format!(
                "{passed_end} of {}; {flux:.3} per unit time",
                f.scene.setup.run.n
            ),
        );
        if let Some(stuck) = on_face(f, &f.data.last) {
            let earlier = f
                .data
                .snapshots
                .iter()
                .find(|s| s.0 >= 0.75 * end - 1e-9)
                .and_then(|s| on_face(f, &s.1))
                .unwrap_or(0);
            report.value(format!("{key}.stuck"), stuck as f64);
            report.value(format!("{key}.stuck_three_quarters"), earlier as f64);
            let comparison = format!(
                "(for comparison with the {})",
                held.rsplit('-').next().unwrap_or(held)
            );
            report.push(
                key,
                if key == held {
                    "particles stuck in front of the obstacle"
                } else {
                    &comparison
                },
                &format!(
                    "particles on the obstacle's upstream half at t = {} and {}",
                    round_time(0.75 * end),
                    round_time(end)
                ),
                format!("{earlier}, {stuck}"),
            );
        }
    }
    if runs.len() == 3 {
        let t = 0.5 * runs[0].summary.time;
        let energies: Vec<String> = runs
            .iter()
            .map(|f| {
                let e = report.value(format!("{}.energy_mid", f.plan.key), energy_at(&f.data, t));
                format!("{e:.4}")
            })
            .collect();
        report.push(
            &format!("the three {}s", flow.conduit),
            &format!(
                "the bump hardly changes the energy decay; {}",
                flow.slowed_by
            ),
            &format!("E at t = {} ({})", round_time(t), flow.names),
            energies.join(", "),
        );
    }
}
