//! `confine reproduce`: every experiment of the paper's Section 4 in one command (with `--space`,
//! their counterparts in space, from `super::space`). Each run is a scene of the catalog run by
//! `super::runner::run_plans`, recorded by the same observers as a single run (`RerunRecorder`,
//! `CompareRecorder`), with a collector that keeps what the figures and the table of
//! observations need. Writes one `.rrd` per experiment, SVG figures (snapshots at the paper's
//! times, the energy plots and the convergence study's `convergence.svg`), `table.md` and
//! `observations.csv`.

use super::convergence::{convergence_figure, convergence_observations, convergence_studies};
use super::error::ReproduceError;
use super::figures::snapshot_figure;
use super::observations::observations;
use super::plan::{plans, Options};
use super::report::Report;
use super::runner::{run_plans, write_figures, write_file, Difference};
use super::space::run_space;
use crate::output::palette::SERIES_COLOURS;
use crate::output::svg::{self, Series};
use crate::physics::geometry::Domain;
use std::sync::atomic::AtomicBool;

/// Runs every experiment, writing recordings and figures into `options.out` (created if
/// missing; files there are replaced). `progress` gets one line per finished run.
pub fn run(
    options: &Options,
    stop: &AtomicBool,
    progress: &mut dyn FnMut(&str),
) -> Result<Report, ReproduceError> {
    let out = &options.out;
    std::fs::create_dir_all(out).map_err(|source| ReproduceError::CreateDir {
        path: out.display().to_string(),
        source,
    })?;
    if options.space {
        return run_space(options, stop, progress);
    }
    let (comparisons, plans) = plans(options.quick);
    let mut report = Report::default();
    let finished = run_plans::<Domain, 2>(out, &comparisons, plans, stop, progress, &mut report)?;
    if report.interrupted.is_some() {
        return Ok(report);
    }
    // The drive's term dominates the channels' energies (they fall almost linearly and lie on
    // top of each other): the difference to the plain channel shows what an obstacle costs.
    write_figures(
        out,
        &finished,
        &comparisons,
        snapshot_figure,
        &Difference {
            plain: "channel",
            others: ["channel-bump", "channel-horseshoe"],
            title: "Channels with an obstacle: E minus E of the plain channel",
            file: "energy-channels-difference.svg",
        },
        &mut report,
    )?;
    if let Some(case2) = finished.iter().find(|f| f.plan.key == "circle-case2") {
        let path = out.join("energy-case2.svg");
        let series = vec![Series {
            label: "case 2".into(),
            colour: SERIES_COLOURS[0],
            points: case2.data.energy.clone(),
        }];
        write_file(
            &path,
            &svg::line_plot(
                &format!("Circle case 2 (n = {}, Δt = 0.5)", case2.scene.setup.run.n),
                "t",
                "E(X(t))",
                &series,
            ),
        )?;
        report.figures.push(path);
    }
    // The convergence study runs its own scenes; none of the runs above is one of them.
    let Some(studies) = convergence_studies(stop, progress)? else {
        report.interrupted = Some("the convergence study".to_string());
        return Ok(report);
    };
    let path = out.join("convergence.svg");
    write_file(&path, &convergence_figure(&studies))?;
    report.figures.push(path);
    observations(&finished, options.quick, &mut report);
    convergence_observations(&studies, &mut report);
    write_file(&out.join("table.md"), &report.markdown())?;
    write_file(&out.join("observations.csv"), &report.csv())?;
    Ok(report)
}
