//! The Morton (Z-order) curve: particles sorted by interleaving the bits of their quantised
//! coordinates, so that every node of a quadtree is a contiguous range of the sorted order.

use rayon::prelude::*;

/// Deepest level of a quadtree: 31 bits per axis in the Morton code.
pub const MAX_LEVEL: u32 = 31;

/// Spreads the low 32 bits of v to the even bits of a u64.
fn spread_bits(v: u64) -> u64 {
    let mut v = v & 0xFFFF_FFFF;
    v = (v | (v << 16)) & 0x0000_FFFF_0000_FFFF;
    v = (v | (v << 8)) & 0x00FF_00FF_00FF_00FF;
    v = (v | (v << 4)) & 0x0F0F_0F0F_0F0F_0F0F;
    v = (v | (v << 2)) & 0x3333_3333_3333_3333;
    v = (v | (v << 1)) & 0x5555_5555_5555_5555;
    v
}

/// Points in Morton order: sorted position k is point `order[k]`, with Morton code `codes[k]`
/// and coordinates (`x[k]`, `y[k]`).
pub struct MortonOrder {
    /// The codes, ascending.
    pub codes: Vec<u64>,
    /// The original index of each sorted position.
    pub order: Vec<usize>,
    /// The x coordinates in sorted order.
    pub x: Vec<f64>,
    /// The y coordinates in sorted order.
    pub y: Vec<f64>,
}

/// The points sorted along the Morton curve. The codes quantise the points' bounding square to
/// 2³¹ cells per side; ties are broken by the index, so the order is the same for any thread
/// count.
pub fn morton_order(x: &[f64], y: &[f64]) -> MortonOrder {
    let n = x.len();
    let (mut xmin, mut xmax, mut ymin, mut ymax) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (&x, &y) in x.iter().zip(y) {
        xmin = xmin.min(x);
        xmax = xmax.max(x);
        ymin = ymin.min(y);
        ymax = ymax.max(y);
    }
    let side = (xmax - xmin).max(ymax - ymin);
    let cells = (1u64 << MAX_LEVEL) as f64;
    let scale = if side > 0.0 { cells / side } else { 0.0 };
    let quantise = |v: f64, low: f64| ((v - low) * scale).clamp(0.0, cells - 1.0) as u64;
    let mut keyed: Vec<(u64, usize)> = (0..n)
        .into_par_iter()
        .map(|i| {
            let code = spread_bits(quantise(x[i], xmin)) | (spread_bits(quantise(y[i], ymin)) << 1);
            (code, i)
        })
        .collect();
    keyed.par_sort_unstable();
    let (codes, order): (Vec<u64>, Vec<usize>) = keyed.into_iter().unzip();
    MortonOrder {
        x: order.iter().map(|&i| x[i]).collect(),
        y: order.iter().map(|&i| y[i]).collect(),
        codes,
        order,
    }
}

/// The children of the node sorted[start..end] at `level`: the ranges of its particles that
/// share the next Morton digit, in order (within the node every higher digit is equal, so the
/// codes are sorted by this one).
pub fn child_ranges(codes: &[u64], start: usize, end: usize, level: u32) -> Vec<(usize, usize)> {
    let shift = 2 * (MAX_LEVEL - 1 - level);
    let mut children = Vec::with_capacity(4);
    let mut from = start;
    for d in 0..4u64 {
        let to = from + codes[from..end].partition_point(|&c| (c >> shift) & 3 <= d);
        if to > from {
            children.push((from, to));
        }
        from = to;
    }
    children
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_bits_interleaves() {
        assert_eq!(spread_bits(0b1011), 0b1000101);
        assert_eq!(spread_bits(u32::MAX as u64), 0x5555_5555_5555_5555);
    }
}
