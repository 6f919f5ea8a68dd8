//! The kernels against each other: the fast ones against the exact loop and the portable law
//! loop, each pair once against target by target, in the plane and in space.

use super::dispatch::Kernel;
use super::pairwise::{all_pairs, all_pairs_in_space};
use crate::physics::pairs::sums::TargetSums;
use crate::physics::pairs::terms::LawTerms;

fn cloud(n: usize, spread: f64) -> (Vec<f64>, Vec<f64>) {
    (0..n)
        .map(|k| {
            let r = spread * ((k as f64 + 0.5) / n as f64).sqrt();
            let a = k as f64 * 2.399_963_229_728_653;
            (r * a.cos(), r * a.sin())
        })
        .unzip()
}

#[test]
fn fast_kernels_agree_with_the_exact_one_to_1e_13() {
    // Sizes that exercise full blocks and every remainder length; scales from clustered to wide.
    for (n, spread) in [
        (1, 1.0),
        (7, 1.0),
        (16, 1e-3),
        (23, 1.0),
        (1000, 1.0),
        (1001, 50.0),
    ] {
        let (x, y) = cloud(n, spread);
        for kernel in Kernel::available() {
            for i in [0, n / 2, n - 1] {
                let exact = Kernel::Exact.sums(x[i], y[i], &x, &y);
                let fast = kernel.sums(x[i], y[i], &x, &y);
                // Relative to the sum of magnitudes, the scale the round-off lives on.
                let scale: f64 = x
                    .iter()
                    .zip(&y)
                    .map(|(xj, yj)| {
                        let r2 = (x[i] - xj).powi(2) + (y[i] - yj).powi(2);
                        if r2 > 0.0 {
                            1.0 / r2
                        } else {
                            0.0
                        }
                    })
                    .sum::<f64>()
                    .max(f64::MIN_POSITIVE);
                let phi_scale = exact.potential.max(f64::MIN_POSITIVE);
                assert!(
                    (fast.fx - exact.fx).abs() <= 1e-13 * scale,
                    "{kernel:?} n={n}"
                );
                assert!(
                    (fast.fy - exact.fy).abs() <= 1e-13 * scale,
                    "{kernel:?} n={n}"
                );
                assert!(
                    (fast.potential - exact.potential).abs() <= 1e-13 * phi_scale,
                    "{kernel:?} n={n}"
                );
            }
        }
    }
}

#[test]
fn each_pair_once_agrees_with_the_exact_per_target_sums_to_1e_13() {
    if !Kernel::available().contains(&Kernel::Avx512) {
        assert!(all_pairs(Kernel::Avx512, &[0.0, 1.0], &[0.0, 0.0], true).is_none());
        return;
    }
    // Sizes around the tile edges and the 8- and 16-lane blocks.
    for n in [2, 9, 17, 255, 256, 257, 513, 1000] {
        let (x, y) = cloud(n, 1.0);
        for stats in [false, true] {
            let sums = all_pairs(Kernel::Avx512, &x, &y, stats).unwrap();
            for i in 0..n {
                let exact = Kernel::Exact.sums(x[i], y[i], &x, &y);
                let scale: f64 = (0..n)
                    .filter(|&j| j != i)
                    .map(|j| 1.0 / ((x[i] - x[j]).powi(2) + (y[i] - y[j]).powi(2)))
                    .sum();
                assert!((sums.x[i] - exact.fx).abs() <= 1e-13 * scale, "n={n} i={i}");
                assert!((sums.y[i] - exact.fy).abs() <= 1e-13 * scale, "n={n} i={i}");
                if stats {
                    // Each pair's 1/r goes to its earlier particle, twice, and the nearest is
                    // over the later ones (`PairSums`).
                    let later = Kernel::Exact.sums(x[i], y[i], &x[i + 1..], &y[i + 1..]);
                    let phi = 2.0 * later.potential;
                    assert!((sums.potential[i] - phi).abs() <= 1e-13 * exact.potential);
                    assert!(
                        (sums.nearest_inverse[i] - later.nearest_inverse).abs()
                            <= 1e-13 * later.nearest_inverse,
                        "n={n} i={i}"
                    );
                } else {
                    assert_eq!((sums.potential[i], sums.nearest_inverse[i]), (0.0, 0.0));
                }
            }
        }
    }
}

#[test]
fn the_near_field_tile_adds_each_pair_to_both_particles_as_the_near_field_sums_do() {
    let kernel = Kernel::Avx512;
    if !kernel.has_near_field_pairs() {
        assert!(!Kernel::Exact.has_near_field_pairs());
        return;
    }
    // Two leaves of sizes around the 8- and 16-lane blocks and the tile's rows, each with
    // itself and with the other.
    for (m, k) in [(1, 1), (5, 9), (17, 33), (128, 100)] {
        let (x, y) = cloud(m + k, 1.0);
        let n = m + k;
        for stats in [false, true] {
            let mut acc = vec![0.0; if stats { 4 * n } else { 2 * n }];
            kernel.near_field_pairs(&x, &y, 0..m, 0..m, true, stats, &mut acc);
            kernel.near_field_pairs(&x, &y, m..n, m..n, true, stats, &mut acc);
            kernel.near_field_pairs(&x, &y, 0..m, m..n, false, stats, &mut acc);
            let (force_scale, inverse_scale) = Kernel::NEAR_FIELD_SCALES;
            for i in 0..n {
                let want = kernel.near_field_sums(x[i], y[i], &x, &y, stats);
                let exact = Kernel::Exact.sums(x[i], y[i], &x, &y);
                let scale: f64 = (0..n)
                    .filter(|&j| j != i)
                    .map(|j| 1.0 / ((x[i] - x[j]).powi(2) + (y[i] - y[j]).powi(2)))
                    .sum::<f64>()
                    .max(f64::MIN_POSITIVE);
                let (fx, fy) = (acc[i] / force_scale, acc[n + i] / force_scale);
                assert!((fx - want.fx).abs() <= 1e-13 * scale, "m={m} k={k} i={i}");
                assert!((fy - want.fy).abs() <= 1e-13 * scale, "m={m} k={k} i={i}");
                // One Newton step: 4e-9 per pair against the exact sums.
                assert!((fx - exact.fx).abs() <= 1e-8 * scale, "m={m} k={k} i={i}");
                if stats {
                    let (phi, nearest) = (acc[2 * n + i], acc[3 * n + i]);
                    let (phi, nearest) = (phi / inverse_scale, nearest / inverse_scale);
                    assert!((phi - want.potential).abs() <= 1e-13 * want.potential.max(1.0));
                    assert_eq!(nearest, want.nearest_inverse, "m={m} k={k} i={i}");
                }
            }
        }
    }
}

/// n points filling a ball of radius `spread`, on a spiral.
fn ball_cloud(n: usize, spread: f64) -> Vec<[f64; 3]> {
    (0..n)
        .map(|k| {
            let u = (k as f64 + 0.5) / n as f64;
            let (z, a) = (1.0 - 2.0 * u, k as f64 * 2.399_963_229_728_653);
            let r = spread * u.cbrt();
            let rho = (1.0 - z * z).sqrt();
            [r * rho * a.cos(), r * rho * a.sin(), r * z]
        })
        .collect()
}

#[test]
fn each_pair_once_in_space_agrees_with_the_per_target_coulomb_sums_to_1e_13() {
    use crate::physics::interaction::COULOMB;
    use crate::physics::vectors::{Positions, Vec3};
    if !Kernel::available().contains(&Kernel::Avx512) {
        let pos = Positions::new(&[Vec3::zeros(), Vec3::new(1.0, 0.0, 0.0)]);
        assert!(all_pairs_in_space(Kernel::Avx512, &pos, true).is_none());
        return;
    }
    let terms = LawTerms::new(COULOMB);
    // Sizes around the tile edges, the 8- and 16-lane blocks and the rows.
    for n in [2, 3, 9, 17, 255, 256, 257, 513, 700] {
        let points = ball_cloud(n, 1.0);
        let pos = Positions::new(&points.iter().map(|p| Vec3::from(*p)).collect::<Vec<_>>());
        let sources = [&pos.x[..], &pos.y[..], &pos.z[..]];
        for stats in [false, true] {
            let sums = all_pairs_in_space(Kernel::Avx512, &pos, stats).unwrap();
            for (i, target) in points.iter().enumerate() {
                let (force, potential, nearest) =
                    Kernel::Exact.law_sums_in::<3>(&terms, *target, sources, None, true);
                let scale: f64 = points
                    .iter()
                    .map(|p| (0..3).map(|k| (target[k] - p[k]).powi(2)).sum::<f64>())
                    .filter(|&r2| r2 > 0.0)
                    .map(|r2| 1.0 / r2)
                    .sum();
                let got = [sums.x[i], sums.y[i], sums.z[i]];
                for k in 0..3 {
                    assert!((got[k] - force[k]).abs() <= 1e-13 * scale, "n={n} i={i}");
                }
                if stats {
                    // As in the plane: each pair to its earlier particle, twice.
                    let later = [&pos.x[i + 1..], &pos.y[i + 1..], &pos.z[i + 1..]];
                    let (_, phi, near) =
                        Kernel::Exact.law_sums_in::<3>(&terms, *target, later, None, true);
                    assert!((sums.potential[i] - 2.0 * phi).abs() <= 1e-13 * potential);
                    assert!((sums.nearest_inverse[i] - near).abs() <= 1e-13 * nearest);
                } else {
                    assert_eq!((sums.potential[i], sums.nearest_inverse[i]), (0.0, 0.0));
                }
            }
        }
    }
}

#[test]
fn the_coulomb_kernel_in_space_agrees_with_the_portable_law_loop_to_1e_13() {
    use crate::physics::interaction::COULOMB;
    let terms = LawTerms::new(COULOMB);
    assert!(terms.is_coulomb());
    // Sizes that exercise full blocks and every remainder length, from clustered to wide:
    // points filling a ball, the target among them.
    for (n, spread) in [(1, 1.0), (7, 1.0), (16, 1e-3), (23, 1.0), (1001, 50.0)] {
        let points = ball_cloud(n, spread);
        let column = |axis: usize| points.iter().map(|p| p[axis]).collect::<Vec<_>>();
        let (x, y, z) = (column(0), column(1), column(2));
        let weights: Vec<f64> = (0..n).map(|k| 0.5 + (k % 3) as f64).collect();
        for i in [0, n / 2, n - 1] {
            let target = points[i];
            let scale: f64 = points
                .iter()
                .map(|p| (0..3).map(|k| (target[k] - p[k]).powi(2)).sum::<f64>())
                .filter(|&r2| r2 > 0.0)
                .map(|r2| 3.5 / r2)
                .sum::<f64>()
                .max(f64::MIN_POSITIVE);
            for (w, stats) in [(None, true), (None, false), (Some(&weights[..]), true)] {
                let sources = [&x[..], &y[..], &z[..]];
                let want = Kernel::Exact.law_sums_in::<3>(&terms, target, sources, w, stats);
                for kernel in Kernel::available() {
                    let got = kernel.law_sums_in::<3>(&terms, target, sources, w, stats);
                    for k in 0..3 {
                        assert!(
                            (got.0[k] - want.0[k]).abs() <= 1e-13 * scale,
                            "{kernel:?} n={n} i={i} {w:?}: {got:?} against {want:?}"
                        );
                    }
                    if stats {
                        let phi_scale = want.1.abs().max(f64::MIN_POSITIVE);
                        assert!((got.1 - want.1).abs() <= 1e-13 * phi_scale, "n={n}");
                        assert!((got.2 - want.2).abs() <= 1e-13 * want.2.max(1.0), "n={n}");
                    }
                }
            }
        }
    }
}

#[test]
fn the_target_itself_contributes_nothing() {
    for kernel in Kernel::available() {
        assert_eq!(kernel.sums(0.3, 0.4, &[0.3], &[0.4]), TargetSums::default());
        let s = kernel.sums(0.0, 0.0, &[0.0, 2.0, 5.0], &[0.0, 0.0, 0.0]);
        assert!((s.fx + 0.25 + 0.04).abs() < 1e-15 && s.fy == 0.0);
        assert!((s.potential - 0.7).abs() < 1e-15 && (s.nearest_inverse - 0.5).abs() < 1e-15);
    }
}

#[test]
fn a_coincident_pair_adds_no_force_in_every_forces_only_kernel() {
    use crate::physics::interaction::COULOMB;
    // Particle 5 sits on particle 2; the forces-only kernels skip r = 0 by keeping the
    // reciprocal square root finite there, not by a compare.
    let n = 37;
    let (mut x, mut y) = cloud(n, 1.0);
    (x[5], y[5]) = (x[2], y[2]);
    let scale = |i: usize| -> f64 {
        (0..n)
            .map(|j| (x[i] - x[j]).powi(2) + (y[i] - y[j]).powi(2))
            .filter(|&r2| r2 > 0.0)
            .map(|r2| 1.0 / r2)
            .sum()
    };
    let exact: Vec<TargetSums> = (0..n)
        .map(|i| Kernel::Exact.sums(x[i], y[i], &x, &y))
        .collect();
    if let Some(sums) = all_pairs(Kernel::Avx512, &x, &y, false) {
        for (i, want) in exact.iter().enumerate() {
            assert!((sums.x[i] - want.fx).abs() <= 1e-13 * scale(i), "i={i}");
            assert!((sums.y[i] - want.fy).abs() <= 1e-13 * scale(i), "i={i}");
        }
    }
    let terms = LawTerms::new(COULOMB);
    for i in [2, 5, 9] {
        let near = Kernel::Avx512.near_field_sums(x[i], y[i], &x, &y, false);
        assert!((near.fx - exact[i].fx).abs() <= 1e-8 * scale(i), "i={i}");
        assert!((near.fy - exact[i].fy).abs() <= 1e-8 * scale(i), "i={i}");
        // In space, on the plane z = 0.
        let z = vec![0.0; n];
        let (force, _, _) =
            Kernel::Avx512.law_sums_in::<3>(&terms, [x[i], y[i], 0.0], [&x, &y, &z], None, false);
        assert!((force[0] - exact[i].fx).abs() <= 1e-13 * scale(i), "i={i}");
        assert!((force[1] - exact[i].fy).abs() <= 1e-13 * scale(i), "i={i}");
        assert_eq!(force[2], 0.0);
    }
}
