//! The cell list of short-range laws (the Gaussian core): sources binned into square cells at
//! least the cut-off distance r_c wide, so that every source within r_c of a target lies in the
//! 3 × 3 cells around the target's, three contiguous ranges of the binned order. Pairs in those
//! cells are summed exactly, farther ones are dropped.
//!
//! For V = ε exp(−r²/(2σ²)) the cut-off r_c = σ √(2 ln(1/δ)) drops only pairs with
//! V < δ ε; their force, ε (r/σ²) exp(−r²/(2σ²)), is below (ε/σ) √(2 ln(1/δ)) δ, since
//! r e^(−r²/(2σ²)) falls beyond r = σ. At δ = [`TRUNCATION`] = 1e-16, r_c = 8.6 σ, and both
//! lie at the round-off of V(0) = ε, so the cell list and the direct sum agree to round-off.

use super::kernel::Kernel;
use super::plan::{PairPlan, PlannedTerm};
use super::sums::{PairSums, TargetSums};
use crate::physics::interaction::Law;
use crate::physics::vectors::Positions;
use rayon::prelude::*;

/// δ: a pair is dropped where its V is below δ V(0).
pub const TRUNCATION: f64 = 1e-16;

/// The distance beyond which the law's pairs are dropped, if it has one.
pub fn cutoff(law: &Law) -> Option<f64> {
    match *law {
        Law::Gaussian { width, .. } => Some(width * (2.0 * (1.0 / TRUNCATION).ln()).sqrt()),
        _ => None,
    }
}

/// One species' particles binned into cells.
struct Grid {
    origin: (f64, f64),
    size: f64,
    columns: usize,
    rows: usize,
    /// Sources of cell c: sorted[offsets[c]..offsets[c + 1]], cells row by row.
    offsets: Vec<usize>,
    x: Vec<f64>,
    y: Vec<f64>,
}

impl Grid {
    fn new(x: &[f64], y: &[f64], reach: f64) -> Grid {
        let bounds = |v: &[f64]| {
            v.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &a| {
                    (lo.min(a), hi.max(a))
                })
        };
        let ((x0, x1), (y0, y1)) = (bounds(x), bounds(y));
        // Cells at least r_c wide, and not many more cells than sources.
        let mut size = reach.max(f64::MIN_POSITIVE);
        let span = |lo: f64, hi: f64, size: f64| (((hi - lo) / size).floor() as usize + 1).max(1);
        while span(x0, x1, size) * span(y0, y1, size) > 4 * x.len() + 16 {
            size *= 2.0;
        }
        let (columns, rows) = (span(x0, x1, size), span(y0, y1, size));
        let cell_of = |px: f64, py: f64| {
            let cx = (((px - x0) / size) as usize).min(columns - 1);
            let cy = (((py - y0) / size) as usize).min(rows - 1);
            cy * columns + cx
        };
        let cells: Vec<usize> = x.iter().zip(y).map(|(&a, &b)| cell_of(a, b)).collect();
        let mut offsets = vec![0usize; columns * rows + 1];
        for &c in &cells {
            offsets[c + 1] += 1;
        }
        for c in 0..columns * rows {
            offsets[c + 1] += offsets[c];
        }
        let mut next = offsets.clone();
        let (mut sx, mut sy) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        for (j, &c) in cells.iter().enumerate() {
            sx[next[c]] = x[j];
            sy[next[c]] = y[j];
            next[c] += 1;
        }
        Grid {
            origin: (x0, y0),
            size,
            columns,
            rows,
            offsets,
            x: sx,
            y: sy,
        }
    }

    /// The ranges of sorted sources in the 3 × 3 cells around the cell of (px, py).
    fn neighbourhood(&self, px: f64, py: f64) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        let clamp = |v: f64, cells: usize| (v.max(0.0) as usize).min(cells - 1);
        let cx = clamp((px - self.origin.0) / self.size, self.columns);
        let cy = clamp((py - self.origin.1) / self.size, self.rows);
        let (first, last) = (cx.saturating_sub(1), (cx + 1).min(self.columns - 1));
        (cy.saturating_sub(1)..=(cy + 1).min(self.rows - 1)).map(move |row| {
            self.offsets[row * self.columns + first]..self.offsets[row * self.columns + last + 1]
        })
    }
}

/// Targets per parallel work item.
const BLOCK: usize = 256;

/// The per-target sums of every species pair of `plan` by cell lists (laws without a cut-off are
/// summed over all sources).
pub fn sums(plan: &PairPlan, pos: &Positions, kernel: Kernel, stats: bool) -> PairSums {
    let n = pos.len();
    let k = plan.species_count();
    let grids: Vec<Option<Grid>> = (0..k)
        .map(|b| {
            let reach = (0..k)
                .filter_map(|a| cutoff(&plan.term(a, b).law))
                .fold(None, |m: Option<f64>, r| Some(m.map_or(r, |m| m.max(r))))?;
            let range = plan.ranges[b].clone();
            Some(Grid::new(&pos.x[range.clone()], &pos.y[range], reach))
        })
        .collect();
    let target = |i: usize| -> TargetSums {
        let a = plan.species_of(i);
        let (xi, yi) = (pos.x[i], pos.y[i]);
        let mut total = TargetSums::default();
        for (b, range) in plan.ranges.iter().enumerate() {
            let term: &PlannedTerm = plan.term(a, b);
            if term.strength == 0.0 {
                continue;
            }
            let mut add = |x: &[f64], y: &[f64]| {
                let s = kernel.law_sums(&term.terms, xi, yi, x, y, None, stats);
                total.fx += term.strength * s.fx;
                total.fy += term.strength * s.fy;
                total.potential += term.strength * s.potential;
                total.nearest_inverse = total.nearest_inverse.max(s.nearest_inverse);
            };
            match (&grids[b], cutoff(&term.law)) {
                (Some(grid), Some(_)) => {
                    for cells in grid.neighbourhood(xi, yi) {
                        add(&grid.x[cells.clone()], &grid.y[cells]);
                    }
                }
                _ => add(&pos.x[range.clone()], &pos.y[range.clone()]),
            }
            if stats && a == b && term.law.is_smooth_at_origin() {
                // The target met itself at r = 0.
                total.potential -= term.strength * term.law.potential(0.0);
            }
        }
        total
    };
    let mut result = PairSums::zeros(n);
    let sums: Vec<TargetSums> = (0..n)
        .into_par_iter()
        .with_min_len(BLOCK)
        .map(target)
        .collect();
    for (i, s) in sums.into_iter().enumerate() {
        result.x[i] = s.fx;
        result.y[i] = s.fy;
        result.potential[i] = s.potential;
        result.nearest_inverse[i] = s.nearest_inverse;
    }
    result
}
