//! A tracked particle's path, thinned evenly so that a run of any length draws a bounded line
//! (in the plane or in space).

/// Tracks are drawn from between this many and twice this many points (the whole history,
/// thinned evenly).
pub const TRACK_POINTS: usize = 512;

/// A particle's path, kept evenly thinned so that a run of any length holds at most
/// `2 × TRACK_POINTS` points per track: once full, every other point goes and only every
/// second later step is kept.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory<P = [f32; 2]> {
    points: Vec<P>,
    /// Steps between kept points.
    stride: usize,
    /// Steps seen.
    seen: usize,
}

impl<P: Copy + PartialEq> Trajectory<P> {
    /// The particle's position at the next step.
    pub fn push(&mut self, p: P) {
        let stride = self.stride.max(1);
        if self.seen.is_multiple_of(stride) {
            self.points.push(p);
            if self.points.len() >= 2 * TRACK_POINTS {
                self.points = self.points.iter().step_by(2).copied().collect();
                self.stride = 2 * stride;
            }
        }
        self.seen += 1;
    }

    /// The kept points, ending at `current` (the particle's position now).
    pub fn strip(&self, current: P) -> Vec<P> {
        let mut strip = self.points.clone();
        if strip.last() != Some(&current) {
            strip.push(current);
        }
        strip
    }

    /// How many points are kept.
    pub fn kept(&self) -> usize {
        self.points.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trajectory_stays_bounded_and_evenly_thinned_over_a_long_run() {
        let mut track = Trajectory::default();
        let steps = 1_000_000;
        for k in 0..steps {
            track.push([k as f32, 0.0]);
            assert!(track.kept() < 2 * TRACK_POINTS, "{k}: {}", track.kept());
        }
        assert!(track.kept() >= TRACK_POINTS / 2, "{}", track.kept());
        let strip = track.strip([steps as f32, 0.0]);
        // Starts at the first step, ends at the current position, equal gaps in between.
        assert_eq!(strip[0], [0.0, 0.0]);
        assert_eq!(*strip.last().unwrap(), [steps as f32, 0.0]);
        let gap = strip[1][0] - strip[0][0];
        assert!(strip[..strip.len() - 1]
            .windows(2)
            .all(|w| w[1][0] - w[0][0] == gap));
    }
}
