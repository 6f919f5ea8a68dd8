//! Geometry of every scene's domain, and of the walls of space (`space`).

mod space;

use crate::common::persisted_failures;
use confine::physics::geometry::{BoundaryQuery, Domain};
use confine::physics::Vec2;
use confine::scene::catalog;
use confine::scene::{Overrides, Scene};
use proptest::prelude::*;

fn scenes() -> Vec<Scene> {
    catalog::BUILTIN
        .iter()
        .map(|(name, _)| {
            catalog::load(name)
                .unwrap()
                .into_scene(&Overrides::default())
                .unwrap()
        })
        .collect()
}

/// Where to sample: the finite part of the boundary, widened; for channels also the walls'
/// drawn range.
fn sampling_box(scene: &Scene) -> (Vec2, Vec2) {
    let (mut lo, mut hi) = scene.setup.domain.finite_bounding_box();
    lo.x = lo.x.min(scene.view.wall_x_range.0);
    hi.x = hi.x.max(scene.view.wall_x_range.1);
    (lo - Vec2::repeat(0.5), hi + Vec2::repeat(0.5))
}

/// Even-odd point-in-polygon against a fine polyline of the boundary: an independent check of
/// the sign of the signed distance. Open walls are joined into one ring (each is oriented with Ω
/// on its left, so walking one wall and then the other goes round Ω).
fn inside_by_ray_casting(domain: &Domain, p: Vec2, x_range: (f64, f64)) -> bool {
    let lines = domain.polylines(1e-8, (x_range.0 - 50.0, x_range.1 + 50.0));
    let mut rings: Vec<Vec<Vec2>> = Vec::new();
    let mut open = Vec::new();
    for (line, contour) in lines.into_iter().zip(domain.contours()) {
        if contour.closed {
            rings.push(line);
        } else {
            open.extend(line);
        }
    }
    if !open.is_empty() {
        rings.push(open);
    }
    let mut inside = false;
    for ring in &rings {
        for k in 0..ring.len() {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            if (a.y > p.y) != (b.y > p.y) {
                let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
                if x > p.x {
                    inside = !inside;
                }
            }
        }
    }
    inside
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: persisted_failures("geometry-nearest-point.txt"),
        ..ProptestConfig::with_cases(400)
    })]

    #[test]
    fn nearest_point_normal_and_projection(scene_index in 0..6usize, u in 0.0..1.0f64, v in 0.0..1.0f64) {
        let scene = &scenes()[scene_index];
        let (lo, hi) = sampling_box(scene);
        let p = Vec2::new(lo.x + u * (hi.x - lo.x), lo.y + v * (hi.y - lo.y));
        let b = scene.setup.domain.nearest(p);
        // Unit outward normal, and p = nearest point + signed distance · normal.
        prop_assert!((b.normal.norm() - 1.0).abs() < 1e-14);
        prop_assert!((p - b.point - b.signed_distance * b.normal).norm() < 1e-12,
            "{}: p {p:?}, nearest {:?}, sd {}", scene.name, b.point, b.signed_distance);
        // The nearest point is on ∂Ω.
        prop_assert!(scene.setup.domain.signed_distance(b.point).abs() < 1e-12);
        // Projection lands on ∂Ω when p is outside, leaves p alone inside, and is idempotent.
        let q = scene.setup.domain.project(p);
        if b.signed_distance > 0.0 {
            prop_assert!(scene.setup.domain.signed_distance(q).abs() < 1e-12);
        } else {
            prop_assert_eq!(q, p);
        }
        prop_assert!((scene.setup.domain.project(q) - q).norm() < 1e-15);
        // The sign agrees with an independent inside test, away from the wall.
        if b.signed_distance.abs() > 1e-6 {
            prop_assert_eq!(
                b.signed_distance < 0.0,
                inside_by_ray_casting(&scene.setup.domain, p, scene.view.wall_x_range),
                "{}: {:?} sd {}", scene.name, p, b.signed_distance
            );
        }
    }

    #[test]
    fn points_along_the_normal_find_their_foot_to_round_off(
        scene_index in 0..6usize, along in 0.0..1.0f64, offset in -0.02..0.02f64
    ) {
        let scene = &scenes()[scene_index];
        let lines = scene.setup.domain.polylines(1e-3, scene.view.wall_x_range);
        let all: Vec<Vec2> = lines.into_iter().flatten().collect();
        let foot = all[((along * all.len() as f64) as usize).min(all.len() - 1)];
        let normal = scene.setup.domain.nearest(foot).normal;
        let p = foot + offset * normal;
        let b = scene.setup.domain.nearest(p);
        // Within the smallest radius of curvature (0.05 here) the foot is the unique nearest point.
        prop_assert!((b.point - foot).norm() < 1e-12, "{}: {:?} vs {:?}", scene.name, b.point, foot);
        prop_assert!((b.signed_distance - offset).abs() < 1e-12);
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: persisted_failures("geometry-normal-tangent.txt"),
        ..ProptestConfig::with_cases(300)
    })]

    #[test]
    fn the_normal_is_orthogonal_to_the_boundary_tangent(
        scene_index in 0..6usize, u in 0.0..1.0f64, v in 0.0..1.0f64
    ) {
        let scene = &scenes()[scene_index];
        let (lo, hi) = sampling_box(scene);
        let p = Vec2::new(lo.x + u * (hi.x - lo.x), lo.y + v * (hi.y - lo.y));
        let b = scene.setup.domain.nearest(p);
        // The chord between the wall points a distance h either side of b along the candidate
        // tangent: parallel to the wall's tangent at b up to O(κh) (κ ≤ 20, the 0.05 fillets).
        let h = 1e-6;
        let tangent = Vec2::new(-b.normal.y, b.normal.x);
        let ahead = scene.setup.domain.nearest(b.point + h * tangent).point;
        let behind = scene.setup.domain.nearest(b.point - h * tangent).point;
        let chord = ahead - behind;
        prop_assert!(chord.norm() > 1.9 * h, "{}: chord {chord:?}", scene.name);
        prop_assert!(chord.normalize().dot(&b.normal).abs() < 1e-4,
            "{}: at {:?}, chord {chord:?}, normal {:?}", scene.name, b.point, b.normal);
    }

    #[test]
    fn the_signed_distance_is_one_lipschitz(
        scene_index in 0..6usize, u in 0.0..1.0f64, v in 0.0..1.0f64,
        angle in 0.0..std::f64::consts::TAU, log_length in -6.0..0.5f64
    ) {
        let scene = &scenes()[scene_index];
        let (lo, hi) = sampling_box(scene);
        let p = Vec2::new(lo.x + u * (hi.x - lo.x), lo.y + v * (hi.y - lo.y));
        // Pairs from 1e-6 apart (near and across the wall) to about 3 apart.
        let q = p + 10f64.powf(log_length) * Vec2::new(angle.cos(), angle.sin());
        let (dp, dq) = (scene.setup.domain.signed_distance(p), scene.setup.domain.signed_distance(q));
        prop_assert!((dp - dq).abs() <= (p - q).norm() * (1.0 + 1e-12) + 1e-15,
            "{}: |sd(p) − sd(q)| = {} > |p − q| = {}", scene.name, (dp - dq).abs(), (p - q).norm());
    }
}

#[test]
fn every_scene_has_smooth_walls_within_its_stated_geometry() {
    for scene in scenes() {
        // Every corner is rounded: no radius of curvature below the smallest fillet used (0.05).
        if let Some(r) = scene.setup.domain.min_curvature_radius() {
            assert!(r >= 0.05 - 1e-12, "{}: radius {r}", scene.name);
        }
    }
    let dumbbell = catalog::load("dumbbell")
        .unwrap()
        .into_scene(&Overrides::default())
        .unwrap();
    // The dumbbell contains B_{1/2}((1/2, 0)) and lies inside B₁(0), as the paper requires.
    for k in 0..720 {
        let a = k as f64 * std::f64::consts::TAU / 720.0;
        let on_small = Vec2::new(0.5, 0.0) + 0.5 * (1.0 - 1e-9) * Vec2::new(a.cos(), a.sin());
        assert!(dumbbell.setup.domain.contains(on_small), "{on_small:?}");
        let on_unit = (1.0 + 1e-9) * Vec2::new(a.cos(), a.sin());
        assert!(!dumbbell.setup.domain.contains(on_unit), "{on_unit:?}");
    }
    assert!(
        !dumbbell.setup.domain.contains(Vec2::new(0.0, 0.4)),
        "the neck is narrower than the lobes"
    );
}
