//! The far field's multipole-to-local conversions, eight at a time. The walk lists every far
//! pair of a target node; the conversions of eight sources into one target's expansion then run
//! side by side, one source per lane: the Taylor coefficients of 1/|x| at the eight offsets by
//! the recurrence, and every term of the conversion table as one multiply-add across the lanes.
//! The local expansions are then evaluated at a leaf's particles eight at a time, one particle
//! per lane. With AVX-512 the lanes are one register; elsewhere the same arithmetic runs in
//! narrower vectors, to the same bits.

use super::build::Tree;
use super::expansion::{
    exponents, index, monomial_lanes, multipole_to_local_terms, Lanes, LANES, TERMS,
};
use super::params::ORDER;
use crate::physics::pairs::kernel::Kernel;

/// Adds to `local`, the expansion about the centroid of the pairs' target node, the far field
/// of the moments of every pair's source node, eight sources at a time, in the lanes `kernel`
/// computes in. Every pair has the same target.
pub(super) fn add_far_field(
    tree: &Tree,
    pairs: &[(u32, u32)],
    local: &mut [f64; TERMS],
    kernel: Kernel,
) {
    #[cfg(target_arch = "x86_64")]
    if kernel == Kernel::Avx512 && kernel.is_supported() {
        // SAFETY: `is_supported` checked that the CPU has AVX-512F.
        unsafe { add_far_field_avx512(tree, pairs, local) };
        return;
    }
    let _ = kernel;
    add_far_field_lanes(tree, pairs, local);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn add_far_field_avx512(tree: &Tree, pairs: &[(u32, u32)], local: &mut [f64; TERMS]) {
    add_far_field_lanes(tree, pairs, local);
}

#[inline(always)]
fn add_far_field_lanes(tree: &Tree, pairs: &[(u32, u32)], local: &mut [f64; TERMS]) {
    let Some(&(target, _)) = pairs.first() else {
        return;
    };
    let centre = tree.node(target).centre;
    let terms = multipole_to_local_terms();
    for batch in pairs.chunks(LANES) {
        // Lanes without a source convert zero moments at a unit offset: they add nothing.
        let (mut dx, mut dy) = ([1.0; LANES], [0.0; LANES]);
        let mut moments = [[0.0; LANES]; TERMS];
        for (lane, &(_, source)) in batch.iter().enumerate() {
            let node = tree.node(source);
            dx[lane] = centre.0 - node.centre.0;
            dy[lane] = centre.1 - node.centre.1;
            for (alpha, &m) in tree.moments[source as usize].iter().enumerate() {
                moments[alpha][lane] = m;
            }
        }
        let coefficients = taylor_coefficients(&dx, &dy);
        // The table lists the terms of one β together: their sum stays in registers.
        for run in terms.chunk_by(|a, b| a.to == b.to) {
            let mut sum = [0.0; LANES];
            for t in run {
                let (m, a) = (&moments[t.from as usize], &coefficients[t.with as usize]);
                for lane in 0..LANES {
                    sum[lane] += t.coefficient * m[lane] * a[lane];
                }
            }
            local[run[0].to as usize] += sum.iter().sum::<f64>();
        }
    }
}

/// The Taylor coefficients a_α = ∂^α(1/|x|)/α! at every lane's (x, y), |α| ≤ ORDER, by the
/// recurrence k |x|² a_α + (2k − 1) Σ_i x_i a_{α−e_i} + (k − 1) Σ_i a_{α−2e_i} = 0, k = |α|.
#[inline(always)]
pub(super) fn taylor_coefficients(x: &Lanes, y: &Lanes) -> [Lanes; TERMS] {
    let mut a = [[0.0; LANES]; TERMS];
    let mut inverse_r2 = [0.0; LANES];
    for lane in 0..LANES {
        inverse_r2[lane] = 1.0 / (x[lane] * x[lane] + y[lane] * y[lane]);
        a[0][lane] = inverse_r2[lane].sqrt();
    }
    for k in 1..=ORDER {
        let (first, second) = ((2 * k - 1) as f64, (k - 1) as f64);
        for b in 0..=k {
            let i = k - b;
            let mut s = [0.0; LANES];
            if i >= 1 {
                let lower = a[index(i - 1, b)];
                for lane in 0..LANES {
                    s[lane] += first * x[lane] * lower[lane];
                }
            }
            if b >= 1 {
                let lower = a[index(i, b - 1)];
                for lane in 0..LANES {
                    s[lane] += first * y[lane] * lower[lane];
                }
            }
            if i >= 2 {
                let lower = a[index(i - 2, b)];
                for lane in 0..LANES {
                    s[lane] += second * lower[lane];
                }
            }
            if b >= 2 {
                let lower = a[index(i, b - 2)];
                for lane in 0..LANES {
                    s[lane] += second * lower[lane];
                }
            }
            for lane in 0..LANES {
                a[index(i, b)][lane] = -inverse_r2[lane] / k as f64 * s[lane];
            }
        }
    }
    a
}

/// A leaf's local expansion φ(v) = Σ L_β v^β about its centroid, and its particles.
#[derive(Clone, Copy)]
pub(super) struct LeafExpansion<'a> {
    /// The coefficients L_β.
    pub(super) local: &'a [f64; TERMS],
    /// The centroid the expansion is about.
    pub(super) centre: (f64, f64),
    /// The particles' coordinates.
    pub(super) x: &'a [f64],
    pub(super) y: &'a [f64],
}

/// The local expansion and its gradient at every particle (x[k], y[k]) of a leaf, as (φ,
/// ∂φ/∂x, ∂φ/∂y) in `out`; φ is left at zero without `with_potential`. Eight particles run side
/// by side, one per lane, each adding the same products in the same order as one particle at a
/// time would.
pub(super) fn local_field(
    leaf: LeafExpansion,
    with_potential: bool,
    kernel: Kernel,
    out: &mut Vec<(f64, f64, f64)>,
) {
    out.clear();
    #[cfg(target_arch = "x86_64")]
    if kernel == Kernel::Avx512 && kernel.is_supported() {
        // SAFETY: `is_supported` checked that the CPU has AVX-512F.
        unsafe { local_field_avx512(leaf, with_potential, out) };
        return;
    }
    let _ = kernel;
    local_field_lanes(leaf, with_potential, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn local_field_avx512(
    leaf: LeafExpansion,
    with_potential: bool,
    out: &mut Vec<(f64, f64, f64)>,
) {
    local_field_lanes(leaf, with_potential, out);
}

#[inline(always)]
fn local_field_lanes(leaf: LeafExpansion, with_potential: bool, out: &mut Vec<(f64, f64, f64)>) {
    let LeafExpansion {
        local,
        centre,
        x,
        y,
    } = leaf;
    // The gradient as expansions of degree ORDER − 1: ∂φ/∂x has coefficient a L_β at the
    // monomial of (a − 1, b), ∂φ/∂y b L_β at (a, b − 1). Both maps keep the graded order.
    let (mut gradient_x, mut gradient_y) = ([0.0; TERMS], [0.0; TERMS]);
    for (beta, &(a, b)) in exponents().iter().enumerate() {
        if a > 0 {
            gradient_x[index(a - 1, b)] = local[beta] * a as f64;
        }
        if b > 0 {
            gradient_y[index(a, b - 1)] = local[beta] * b as f64;
        }
    }
    let lower = index(0, ORDER);
    for (xs, ys) in x.chunks(LANES).zip(y.chunks(LANES)) {
        let (mut vx, mut vy) = ([0.0; LANES], [0.0; LANES]);
        for lane in 0..xs.len() {
            vx[lane] = xs[lane] - centre.0;
            vy[lane] = ys[lane] - centre.1;
        }
        let powers = monomial_lanes(&vx, &vy);
        let dot = |coefficients: &[f64]| {
            let mut sum = [0.0; LANES];
            for (c, p) in coefficients.iter().zip(&powers) {
                for lane in 0..LANES {
                    sum[lane] += c * p[lane];
                }
            }
            sum
        };
        let phi = if with_potential {
            dot(local)
        } else {
            [0.0; LANES]
        };
        let (gx, gy) = (dot(&gradient_x[..lower]), dot(&gradient_y[..lower]));
        out.extend((0..xs.len()).map(|lane| (phi[lane], gx[lane], gy[lane])));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::pairs::tree::expansion::exponents;

    /// The coefficients at one point, every lane alike.
    fn at(x: f64, y: f64) -> [f64; TERMS] {
        taylor_coefficients(&[x; LANES], &[y; LANES]).map(|lanes| lanes[0])
    }

    #[test]
    fn taylor_coefficients_match_finite_differences_of_lower_ones() {
        // a_{α+e_x} (α_x + 1) = ∂_x a_α: check every coefficient's x and y derivatives.
        let (x, y, h) = (0.7, -0.4, 1e-5);
        let a = at(x, y);
        let (px, mx) = (at(x + h, y), at(x - h, y));
        let (py, my) = (at(x, y + h), at(x, y - h));
        for (i, &(ea, eb)) in exponents().iter().enumerate() {
            if ea + eb == ORDER {
                continue;
            }
            let dx = (px[i] - mx[i]) / (2.0 * h);
            let dy = (py[i] - my[i]) / (2.0 * h);
            let from_x = a[index(ea + 1, eb)] * (ea + 1) as f64;
            let from_y = a[index(ea, eb + 1)] * (eb + 1) as f64;
            assert!(
                (dx - from_x).abs() < 1e-6 * from_x.abs().max(1.0),
                "{ea},{eb}"
            );
            assert!(
                (dy - from_y).abs() < 1e-6 * from_y.abs().max(1.0),
                "{ea},{eb}"
            );
        }
        assert!((a[0] - 1.0 / x.hypot(y)).abs() < 1e-15);
    }

    #[test]
    fn eight_at_a_time_is_one_at_a_time_and_the_same_bits_in_any_lanes() {
        // A tree of 4000 points in the unit square; the target a leaf, its sources 19 nodes
        // (two full batches and a part), far or not: the conversion formula holds for any.
        let points: Vec<_> = (0..4000)
            .map(|k| {
                let t = k as f64;
                crate::physics::Vec2::new((t * 0.618_034).fract(), (t * 0.414_214).fract())
            })
            .collect();
        let tree = Tree::build(&crate::physics::Positions::new(&points), 64);
        let target = *tree.leaves.first().unwrap();
        let pairs: Vec<(u32, u32)> = (1..tree.nodes.len() as u32)
            .filter(|&b| b != target)
            .step_by(7)
            .take(19)
            .map(|b| (target, b))
            .collect();
        assert_eq!(pairs.len(), 19);
        let mut wide = [0.0; TERMS];
        add_far_field(&tree, &pairs, &mut wide, Kernel::Avx512);
        let mut portable = [0.0; TERMS];
        add_far_field(&tree, &pairs, &mut portable, Kernel::Exact);
        assert_eq!(wide.map(f64::to_bits), portable.map(f64::to_bits));
        let mut alone = [0.0; TERMS];
        for pair in &pairs {
            add_far_field(&tree, std::slice::from_ref(pair), &mut alone, Kernel::Exact);
        }
        for (beta, (&w, &a)) in wide.iter().zip(&alone).enumerate() {
            assert!(
                (w - a).abs() <= 1e-13 * a.abs().max(1e-300),
                "β = {beta}: {w} against {a}"
            );
        }
    }

    #[test]
    fn every_lane_computes_its_own_point_to_the_bit() {
        let x: Lanes = std::array::from_fn(|l| 0.3 + 0.2 * l as f64);
        let y: Lanes = std::array::from_fn(|l| -1.1 + 0.35 * l as f64);
        let lanes = taylor_coefficients(&x, &y);
        for lane in 0..LANES {
            let alone = at(x[lane], y[lane]);
            for (alpha, &value) in alone.iter().enumerate() {
                assert_eq!(lanes[alpha][lane].to_bits(), value.to_bits(), "lane {lane}");
            }
        }
    }
}
