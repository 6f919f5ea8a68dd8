//! Measures of the paper's qualitative observations: mixing of the colours, density near the
//! wall, particles held in front of an obstacle.

use super::collect::Collected;
use crate::physics::geometry::Domain3;
use crate::physics::geometry::{BoundaryQuery, ON_WALL_TOLERANCE};
use crate::physics::vectors::{Vec2, Vec3, Vector};
use crate::scene::{Group, Scene};

/// Fraction of particles whose nearest neighbour has the other colour: a measure of mixing
/// (it stays small when the two groups stay apart, and reaches about 1/2 for a random mix).
pub fn other_colour_neighbours<const D: usize>(points: &[Vector<D>], groups: &[Group]) -> f64 {
    if points.len() < 2 {
        return 0.0;
    }
    let other = (0..points.len())
        .filter(|&i| {
            let nearest = (0..points.len())
                .filter(|&j| j != i)
                .min_by(|&a, &b| {
                    (points[a] - points[i])
                        .norm_squared()
                        .total_cmp(&(points[b] - points[i]).norm_squared())
                })
                .unwrap_or(i);
            groups[nearest] != groups[i]
        })
        .count();
    other as f64 / points.len() as f64
}

/// Particles per unit area in the annulus r_inner ≤ |x − center| ≤ r_outer.
pub fn annulus_density(points: &[Vec2], center: Vec2, r_inner: f64, r_outer: f64) -> f64 {
    let count = points
        .iter()
        .filter(|p| (0.0..=1.0).contains(&(((*p - center).norm() - r_inner) / (r_outer - r_inner))))
        .count();
    count as f64 / (std::f64::consts::PI * (r_outer * r_outer - r_inner * r_inner))
}

/// Particles on ∂Ω of the obstacle's upstream half: on the wall, within the x range of the
/// curved walls up to its middle, and off the straight channel walls x₂ = 0 and x₂ = 1.2.
pub(super) fn on_upstream_face(scene: &Scene, points: &[Vec2]) -> Option<usize> {
    let (x_lo, x_hi) = scene.setup.domain.curved_x_range()?;
    let middle = 0.5 * (x_lo + x_hi);
    let (lo, hi) = scene.setup.domain.finite_bounding_box();
    Some(
        points
            .iter()
            .filter(|p| {
                p.x >= x_lo
                    && p.x <= middle
                    && p.y > lo.y + 1e-3
                    && p.y < hi.y - 1e-3
                    && scene.setup.domain.signed_distance(**p) >= -ON_WALL_TOLERANCE
            })
            .count(),
    )
}

/// Particles per unit volume in the shell r_inner ≤ |x − center| ≤ r_outer of space.
pub fn shell_density(points: &[Vec3], center: Vec3, r_inner: f64, r_outer: f64) -> f64 {
    let count = points
        .iter()
        .filter(|p| (0.0..=1.0).contains(&(((*p - center).norm() - r_inner) / (r_outer - r_inner))))
        .count();
    count as f64 / (4.0 / 3.0 * std::f64::consts::PI * (r_outer.powi(3) - r_inner.powi(3)))
}

/// Particles on ∂Ω of the obstacle's upstream half in a pipe about an axis: on the wall, along
/// the axis within the section's curved walls up to their middle, and off the pipe's straight
/// wall, as [`on_upstream_face`] in the section's own plane.
pub(super) fn on_upstream_face_in_space(domain: &Domain3, points: &[Vec3]) -> Option<usize> {
    let section = domain.outer().section();
    let (x_lo, x_hi) = section.curved_x_range()?;
    let middle = 0.5 * (x_lo + x_hi);
    let (_, hi) = section.finite_bounding_box();
    let crate::physics::geometry::Sweep::Revolution { origin, axis } = domain.outer().sweep()
    else {
        return None;
    };
    Some(
        points
            .iter()
            .filter(|p| {
                let offset = *p - origin;
                let along = offset.dot(&axis);
                let from_axis = (offset - along * axis).norm();
                along >= x_lo
                    && along <= middle
                    && from_axis < hi.y - 1e-3
                    && domain.signed_distance(**p) >= -ON_WALL_TOLERANCE
            })
            .count(),
    )
}

pub(super) fn percent(v: f64) -> String {
    format!("{:.1} %", 100.0 * v)
}

pub(super) fn energy_at<const D: usize>(data: &Collected<D>, t: f64) -> f64 {
    data.energy
        .iter()
        .find(|(time, _)| *time >= t - 1e-9)
        .or(data.energy.last())
        .map_or(f64::NAN, |e| e.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separated_colours_have_few_mixed_neighbours_and_a_checkerboard_has_all() {
        // Columns 1 apart, rows 1.01 apart: nearest neighbours lie along x. The blue half
        // (x ≥ 5) is shifted by −0.1, so the columns either side of the interface are each
        // other's nearest: those 20 of the 100 particles have the other colour next to them.
        let grid: Vec<Vec2> = (0..10)
            .flat_map(|i| {
                let x = if i < 5 { i as f64 } else { i as f64 - 0.1 };
                (0..10).map(move |j| Vec2::new(x, j as f64 * 1.01))
            })
            .collect();
        let halves: Vec<Group> = grid
            .iter()
            .map(|p| if p.x < 4.5 { Group::Red } else { Group::Blue })
            .collect();
        assert_eq!(other_colour_neighbours(&grid, &halves), 0.2);
        let checker: Vec<Group> = (0..100)
            .map(|k| {
                if (k / 10) % 2 == 0 {
                    Group::Red
                } else {
                    Group::Blue
                }
            })
            .collect();
        assert_eq!(other_colour_neighbours(&grid, &checker), 1.0);
    }

    #[test]
    fn annulus_density_of_uniform_rings() {
        let ring: Vec<Vec2> = (0..100)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 100.0;
                0.95 * Vec2::new(a.cos(), a.sin())
            })
            .collect();
        let area = std::f64::consts::PI * (1.0 - 0.81);
        assert!((annulus_density(&ring, Vec2::zeros(), 0.9, 1.0) - 100.0 / area).abs() < 1e-9);
        assert_eq!(annulus_density(&ring, Vec2::zeros(), 0.0, 0.5), 0.0);
    }
}
