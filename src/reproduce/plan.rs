//! What the reproduction runs: every experiment of Section 4 as a scene of the catalogue with its
//! overrides, the paper's snapshot times, and the energy comparisons each run belongs to.

use crate::scene::Overrides;
use std::path::PathBuf;

/// What to reproduce and where.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The folder for recordings, figures and tables.
    pub out: PathBuf,
    /// The reduced version: the disk experiments with n = 300 and time scaled by n/3000 (the
    /// time of the same rescaled flow), the Δt comparison over t ≤ 60, smaller values of n; in
    /// space, the balls and the dumbbell with n = 300 and time scaled by n/2000.
    pub quick: bool,
    /// The experiments in space (the scenes of `BUILTIN_IN_SPACE`) instead of the paper's own.
    pub space: bool,
}

/// The paper's n for the disk experiments, and the reduced one of `--quick`.
pub(super) const PAPER_N: usize = 3000;
pub(super) const QUICK_N: usize = 300;

/// Particles past this line have passed every obstacle of the channels (the horseshoe ends at
/// x₁ = 6.0, the bump at 5.4).
pub const FLUX_LINE: f64 = 6.5;

/// A run's membership in one of the energy comparisons.
#[derive(Debug, Clone)]
pub(super) struct Membership {
    pub(super) comparison: usize,
    pub(super) label: String,
    pub(super) time_scale: f64,
}

/// One run of the reproduction.
#[derive(Debug, Clone)]
pub(super) struct Plan {
    /// Name of the experiment (its recording is `<key>.rrd`, its figure `<key>.svg`).
    pub(super) key: String,
    pub(super) scene: &'static str,
    pub(super) overrides: Overrides,
    /// Whether the run gets its own full recording and snapshot figure.
    pub(super) record: bool,
    pub(super) snapshots: Vec<f64>,
    pub(super) compare: Vec<Membership>,
}

/// One energy comparison: a recording and a figure of several runs' energies.
#[derive(Debug, Clone)]
pub(super) struct ComparisonPlan {
    pub(super) key: &'static str,
    pub(super) title: String,
    pub(super) timeline: &'static str,
    pub(super) x_label: &'static str,
}

/// The n of the five-n comparison (the largest is the scene's own run, reused).
pub(super) fn n_series(quick: bool) -> [usize; 5] {
    if quick {
        [75, 150, 300, 600, 1200]
    } else {
        [188, 375, 750, 1500, 3000]
    }
}

/// Every run of the reproduction, and the comparisons their energies go into.
pub(super) fn plans(quick: bool) -> (Vec<ComparisonPlan>, Vec<Plan>) {
    let n = if quick { QUICK_N } else { PAPER_N };
    // Interactions scale like 1/n, so time t at n particles is time t·3000/n of the paper's flow.
    let time = |t: f64| t * n as f64 / PAPER_N as f64;
    let comparisons = vec![
        ComparisonPlan {
            key: "energy-case1-case2",
            title: format!("Circle: case 1 and case 2 (n = {n}, Δt = 0.5)"),
            timeline: "sim_time",
            x_label: "t",
        },
        ComparisonPlan {
            key: "energy-dt",
            title: "Circle case 2: Δt = 0.5 and Δt = 3 (n = 3000)".to_string(),
            timeline: "sim_time",
            x_label: "t",
        },
        ComparisonPlan {
            key: "energy-n",
            title: "Circle case 1: five values of n, time rescaled by n".to_string(),
            timeline: "rescaled_time",
            x_label: "t / n",
        },
        ComparisonPlan {
            key: "energy-dumbbell-case2",
            title: format!("Dumbbell (Δt = 0.25) and circle case 2 (Δt = 0.5), n = {n}"),
            timeline: "sim_time",
            x_label: "t",
        },
        ComparisonPlan {
            key: "energy-channels",
            title: "The three channels (n = 900, Δt = 0.5)".to_string(),
            timeline: "sim_time",
            x_label: "t",
        },
    ];
    let member = |comparison: usize, label: &str, time_scale: f64| Membership {
        comparison,
        label: label.to_string(),
        time_scale,
    };
    let disk = |t_end: f64| Overrides {
        n: Some(n),
        t_end: Some(time(t_end)),
        ..Default::default()
    };
    let mut case2_compare = vec![member(0, "case 2", 1.0), member(3, "circle case 2", 1.0)];
    if !quick {
        // At the paper's n the case-2 run itself is the Δt = 0.5 curve.
        case2_compare.push(member(1, "dt=0.5", 1.0));
    }
    let mut plans = vec![
        Plan {
            key: "circle-case1".into(),
            scene: "circle-case1",
            overrides: disk(3000.0),
            record: true,
            snapshots: vec![0.0, time(3000.0)],
            compare: vec![
                member(0, "case 1", 1.0),
                member(2, &format!("n={n}"), 1.0 / n as f64),
            ],
        },
        Plan {
            key: "circle-case2".into(),
            scene: "circle-case2",
            overrides: disk(3000.0),
            record: true,
            snapshots: vec![0.0, time(200.0), time(500.0), time(3000.0)],
            compare: case2_compare,
        },
    ];
    // The Δt comparison at the paper's n; the quick version over the first 60 time units,
    // where Δt = 3 already raises the energy.
    let dt_t_end = if quick { 60.0 } else { 3000.0 };
    let dt_values: &[f64] = if quick { &[0.5, 3.0] } else { &[3.0] };
    for &dt in dt_values {
        plans.push(Plan {
            key: format!("circle-case2-dt{dt}"),
            scene: "circle-case2",
            overrides: Overrides {
                dt: Some(dt),
                t_end: Some(dt_t_end),
                ..Default::default()
            },
            record: false,
            snapshots: Vec::new(),
            compare: vec![member(1, &format!("dt={dt}"), 1.0)],
        });
    }
    for m in n_series(quick) {
        if m == n {
            continue;
        }
        plans.push(Plan {
            key: format!("circle-case1-n{m}"),
            scene: "circle-case1",
            overrides: Overrides {
                n: Some(m),
                t_end: Some(m as f64),
                ..Default::default()
            },
            record: false,
            snapshots: Vec::new(),
            compare: vec![member(2, &format!("n={m}"), 1.0 / m as f64)],
        });
    }
    plans.push(Plan {
        key: "dumbbell".into(),
        scene: "dumbbell",
        overrides: disk(2000.0),
        record: true,
        snapshots: vec![0.0, time(100.0), time(250.0), time(2000.0)],
        compare: vec![member(3, "dumbbell", 1.0)],
    });
    for channel in ["channel", "channel-bump", "channel-horseshoe"] {
        plans.push(Plan {
            key: channel.into(),
            scene: channel,
            overrides: Overrides::default(),
            record: true,
            snapshots: vec![0.0, 600.0, 1800.0, 2400.0],
            compare: vec![member(4, channel, 1.0)],
        });
    }
    (comparisons, plans)
}

/// The n of the balls and the dumbbell in space, and the reduced one of `--quick`.
pub(super) const SPACE_N: usize = 2000;

/// The experiments of Section 4 in space, each the scene in space of the same name with the
/// planar experiment's snapshot times (the balls' and dumbbell's scaled by n/2000, as the
/// planar disks' are by n/3000), and the energy comparisons of the planar reproduction that
/// carry over: the two balls, the dumbbell against ball case 2, the three pipes.
pub(super) fn space_plans(quick: bool) -> (Vec<ComparisonPlan>, Vec<Plan>) {
    let n = if quick { QUICK_N } else { SPACE_N };
    let time = |t: f64| t * n as f64 / SPACE_N as f64;
    let comparisons = vec![
        ComparisonPlan {
            key: "energy-ball-case1-case2",
            title: format!("Ball: case 1 and case 2 (n = {n}, Δt = 0.5)"),
            timeline: "sim_time",
            x_label: "t",
        },
        ComparisonPlan {
            key: "energy-dumbbell-ball-case2",
            title: format!(
                "Dumbbell of revolution (Δt = 0.25) and ball case 2 (Δt = 0.5), n = {n}"
            ),
            timeline: "sim_time",
            x_label: "t",
        },
        ComparisonPlan {
            key: "energy-pipes",
            title: "The three pipes (n = 1000, Δt = 0.5)".to_string(),
            timeline: "sim_time",
            x_label: "t",
        },
    ];
    let member = |comparison: usize, label: &str| Membership {
        comparison,
        label: label.to_string(),
        time_scale: 1.0,
    };
    let ball =
        |scene: &'static str, t_end: f64, snapshots: &[f64], compare: Vec<Membership>| Plan {
            key: scene.into(),
            scene,
            overrides: Overrides {
                n: Some(n),
                t_end: Some(time(t_end)),
                ..Default::default()
            },
            record: true,
            snapshots: snapshots.iter().map(|&t| time(t)).collect(),
            compare,
        };
    let mut plans = vec![
        ball(
            "ball-case1",
            1500.0,
            &[0.0, 1500.0],
            vec![member(0, "case 1")],
        ),
        ball(
            "ball-case2",
            1500.0,
            &[0.0, 200.0, 500.0, 1500.0],
            vec![member(0, "case 2"), member(1, "ball case 2")],
        ),
        ball(
            "dumbbell-revolution",
            1000.0,
            &[0.0, 100.0, 250.0, 1000.0],
            vec![member(1, "dumbbell")],
        ),
    ];
    for pipe in ["pipe", "pipe-bump", "pipe-cup"] {
        plans.push(Plan {
            key: pipe.into(),
            scene: pipe,
            overrides: Overrides::default(),
            record: true,
            snapshots: vec![0.0, 600.0, 1800.0, 2400.0],
            compare: vec![member(2, pipe)],
        });
    }
    (comparisons, plans)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quick_plan_reuses_runs_and_scales_time_by_n() {
        let (comparisons, plans) = plans(true);
        assert_eq!(comparisons.len(), 5);
        let case2 = plans.iter().find(|p| p.key == "circle-case2").unwrap();
        assert_eq!(case2.overrides.n, Some(QUICK_N));
        assert_eq!(case2.snapshots, vec![0.0, 20.0, 50.0, 300.0]);
        // Five values of n, one of them the case-1 run itself.
        let in_n = plans
            .iter()
            .filter(|p| p.compare.iter().any(|m| m.comparison == 2))
            .count();
        assert_eq!(in_n, 5);
        for (comparison, plan) in comparisons.iter().enumerate() {
            let members = plans
                .iter()
                .filter(|p| p.compare.iter().any(|m| m.comparison == comparison))
                .count();
            assert!(members >= 2, "{}", plan.key);
        }
    }

    #[test]
    fn the_quick_plan_in_space_scales_the_balls_by_n_and_keeps_the_pipes() {
        let (comparisons, plans) = space_plans(true);
        let case2 = plans.iter().find(|p| p.key == "ball-case2").unwrap();
        assert_eq!(case2.overrides.n, Some(QUICK_N));
        assert_eq!(case2.overrides.t_end, Some(225.0));
        assert_eq!(case2.snapshots, vec![0.0, 30.0, 75.0, 225.0]);
        let pipe = plans.iter().find(|p| p.key == "pipe-cup").unwrap();
        assert_eq!(pipe.overrides, Overrides::default());
        for (comparison, plan) in comparisons.iter().enumerate() {
            let members = plans
                .iter()
                .filter(|p| p.compare.iter().any(|m| m.comparison == comparison))
                .count();
            assert!(members >= 2, "{}", plan.key);
        }
        let every = crate::scene::catalog::BUILTIN_IN_SPACE;
        assert!(plans
            .iter()
            .all(|p| every.iter().any(|(name, _)| *name == p.scene)));
    }
}
