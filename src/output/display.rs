//! Which particles a recording shows (`--display-points N`): every one, or at 10⁵–10⁶ particles
//! a fixed subset that the viewer can hold for a whole run, while the full-precision table keeps
//! them all.
//!
//! The subset is chosen once, from the initial positions, so that the viewer follows the same
//! particles from frame to frame (their trails and hovers stay meaningful). It is stratified
//! along the Morton curve: the particles sorted by Morton code are cut into N runs of equal
//! length and the middle particle of each is kept. Every cell of every quadtree (octree) level
//! then holds its share of the subset to within one particle, so the subset has the particles'
//! density everywhere, with none of the clumps and holes of a random sample.

use crate::physics::contact::ContactState;
use crate::physics::pairs::morton_sorted;
use crate::physics::vectors::Positions;
use rerun::external::arrow::array::UInt64Array;
use rerun::RecordingStream;
use std::sync::Arc;

/// The name of the column, beside a thinned entity's points, of the particle each point is.
pub const PARTICLE_ID_COLUMN: &str = "particle";

/// The particles a recording shows.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Shown {
    /// Every particle, in id order: the viewer's instance k is particle k.
    #[default]
    All,
    /// These particles, ids ascending: the viewer's instance k is particle `ids[k]`.
    Subset(Vec<usize>),
}

/// How many of `n` particles a frame shows with at most `most` asked for: all of them
/// without a limit or when the limit is at least n.
pub fn shown_count(n: usize, most: Option<usize>) -> usize {
    most.map_or(n, |most| most.min(n))
}

impl Shown {
    /// At most `most` particles of `initial` (all of them without a limit or when there are
    /// no more than `most`), stratified along the Morton curve.
    pub fn choose<const D: usize>(initial: &Positions<D>, most: Option<usize>) -> Shown {
        let n = initial.len();
        let most = shown_count(n, most);
        if most == n {
            return Shown::All;
        }
        let coordinates: [&[f64]; D] = std::array::from_fn(|k| initial.component(k));
        let order = morton_sorted(coordinates).order;
        let mut ids: Vec<usize> = (0..most)
            .map(|j| order[((2 * j + 1) * n) / (2 * most)])
            .collect();
        ids.sort_unstable();
        Shown::Subset(ids)
    }

    /// The ids of the shown particles among `n`, ascending.
    pub fn ids(&self, n: usize) -> Box<dyn Iterator<Item = usize> + '_> {
        match self {
            Shown::All => Box::new(0..n),
            Shown::Subset(ids) => Box::new(ids.iter().copied()),
        }
    }

    /// The shown particles on the wall, with their states, ids ascending.
    pub fn on_wall(&self, states: &[ContactState]) -> Vec<(usize, ContactState)> {
        self.ids(states.len())
            .filter(|&i| states[i].on_wall())
            .map(|i| (i, states[i]))
            .collect()
    }

    /// Logs, for a subset, which particle each of `entity`'s points is (a static
    /// [`PARTICLE_ID_COLUMN`] beside the points, shown on hover and read back by Python); with
    /// every particle shown the point's instance is its id and nothing is logged.
    pub fn log_ids(&self, rec: &RecordingStream, entity: &str) -> rerun::RecordingStreamResult<()> {
        let Shown::Subset(ids) = self else {
            return Ok(());
        };
        let column = UInt64Array::from_iter_values(ids.iter().map(|&i| i as u64));
        rec.log_static(
            entity,
            &rerun::AnyValues::default()
                .with_component_from_data(PARTICLE_ID_COLUMN, Arc::new(column)),
        )
    }

    /// How much larger than for all `n` particles in dimension D the shown ones are drawn: as
    /// large as for a run of just as many, (n / shown)^(1/D), so that the subset covers the view
    /// as the whole run would instead of leaving it speckled.
    pub fn radius_scale<const D: usize>(&self, n: usize) -> f64 {
        (n as f64 / self.count(n) as f64).powf(1.0 / D as f64)
    }

    /// How many of `n` particles are shown.
    pub fn count(&self, n: usize) -> usize {
        match self {
            Shown::All => n,
            Shown::Subset(ids) => ids.len(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::vectors::Vec2;

    fn grid(side: usize) -> Positions {
        let points: Vec<Vec2> = (0..side * side)
            .map(|k| Vec2::new((k % side) as f64, (k / side) as f64))
            .collect();
        Positions::new(&points)
    }

    #[test]
    fn a_limit_at_or_above_n_shows_every_particle() {
        let pos = grid(4);
        assert_eq!(Shown::choose(&pos, None), Shown::All);
        assert_eq!(Shown::choose(&pos, Some(16)), Shown::All);
        assert_eq!(Shown::choose(&pos, Some(100)), Shown::All);
        assert_eq!(
            Shown::All.ids(16).collect::<Vec<_>>(),
            (0..16).collect::<Vec<_>>()
        );
        assert_eq!(Shown::All.radius_scale::<2>(16), 1.0);
        assert_eq!(Shown::choose(&pos, Some(4)).radius_scale::<2>(16), 2.0);
        assert!((Shown::choose(&pos, Some(2)).radius_scale::<3>(16) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn the_subset_has_its_share_in_every_quadrant_at_every_level() {
        // A 64 × 64 grid thinned to 256: every aligned 16 × 16 block holds 16 of them, every
        // 8 × 8 block 4 and every 4 × 4 block 1, which a random sample misses by several.
        let side = 64;
        let pos = grid(side);
        let shown = Shown::choose(&pos, Some(256));
        let ids: Vec<usize> = shown.ids(side * side).collect();
        assert_eq!(ids.len(), 256);
        assert!(
            ids.windows(2).all(|w| w[0] < w[1]),
            "ids ascending and distinct"
        );
        for block in [16, 8, 4] {
            let per_side = side / block;
            let mut counts = vec![0; per_side * per_side];
            for &id in &ids {
                let (x, y) = (id % side / block, id / side / block);
                counts[y * per_side + x] += 1;
            }
            let share = 256 / (per_side * per_side);
            assert!(
                counts.iter().all(|&c| c == share),
                "{block} × {block} blocks hold {counts:?}, not {share} each"
            );
        }
    }

    #[test]
    fn the_subset_of_a_ball_keeps_its_density_in_space() {
        // 8000 points on a 20³ grid thinned to 1000: each octant, 1000 consecutive points of
        // the curve, holds exactly an eighth.
        let side = 20;
        let points: Vec<_> = (0..side * side * side)
            .map(|k| {
                crate::physics::vectors::Vec3::new(
                    (k % side) as f64,
                    (k / side % side) as f64,
                    (k / (side * side)) as f64,
                )
            })
            .collect();
        let pos = Positions::<3>::new(&points);
        let shown = Shown::choose(&pos, Some(1000));
        assert_eq!(shown.count(pos.len()), 1000);
        let mut octants = [0; 8];
        for id in shown.ids(pos.len()) {
            let p = pos.get(id);
            let octant = (0..3).fold(0, |o, k| o | (usize::from(p[k] >= 10.0) << k));
            octants[octant] += 1;
        }
        assert_eq!(octants, [125; 8]);
    }
}
