//! The Cartesian expansions of 1/|x| in the plane: monomials in graded order (of one point, or of
//! eight side by side, one per lane) and the translation tables (multipole to multipole,
//! multipole to local, local to local) as lists of terms; the Taylor coefficients of 1/|x| (the
//! recurrence of Lindsay and Krasny) are in `far.rs`, which converts eight far sources at a time.

use super::params::ORDER;
use std::sync::OnceLock;

/// Number of monomials x^a y^b with a + b ≤ ORDER.
pub(super) const TERMS: usize = (ORDER + 1) * (ORDER + 2) / 2;

/// Index of the monomial x^a y^b in the graded order 1, x, y, x², xy, y², …
pub(super) const fn index(a: usize, b: usize) -> usize {
    let k = a + b;
    k * (k + 1) / 2 + b
}

/// The exponents (a, b) of every index.
pub(super) fn exponents() -> &'static [(usize, usize); TERMS] {
    static TABLE: OnceLock<[(usize, usize); TERMS]> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut table = [(0, 0); TERMS];
        for k in 0..=ORDER {
            for b in 0..=k {
                table[index(k - b, b)] = (k - b, b);
            }
        }
        table
    })
}

pub(super) fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// x^a y^b for every monomial of degree ≤ ORDER.
pub(super) fn monomials(x: f64, y: f64) -> [f64; TERMS] {
    let mut out = [0.0; TERMS];
    out[0] = 1.0;
    for k in 1..=ORDER {
        for b in 0..k {
            // x^(a) y^b = x · x^(a−1) y^b, and the last one of the degree y · y^(k−1).
            out[index(k - b, b)] = x * out[index(k - 1 - b, b)];
        }
        out[index(0, k)] = y * out[index(0, k - 1)];
    }
    out
}

/// Points whose expansions are computed side by side: a register of AVX-512 doubles.
pub(super) const LANES: usize = 8;

/// A quantity of every lane.
pub(super) type Lanes = [f64; LANES];

/// x^a y^b of every monomial of degree ≤ ORDER at every lane's (x, y), by the recurrence of
/// `monomials`.
#[inline(always)]
pub(super) fn monomial_lanes(x: &Lanes, y: &Lanes) -> [Lanes; TERMS] {
    let mut out = [[0.0; LANES]; TERMS];
    out[0] = [1.0; LANES];
    for k in 1..=ORDER {
        for b in 0..k {
            for lane in 0..LANES {
                out[index(k - b, b)][lane] = x[lane] * out[index(k - 1 - b, b)][lane];
            }
        }
        for lane in 0..LANES {
            out[index(0, k)][lane] = y[lane] * out[index(0, k - 1)][lane];
        }
    }
    out
}

/// One term of a translation: out[to] += coefficient · input[from] · other[with].
#[derive(Debug, Clone, Copy)]
pub(super) struct Term {
    pub(super) to: u8,
    pub(super) from: u8,
    pub(super) with: u8,
    pub(super) coefficient: f64,
}

/// Multipole to local: the potential of moments M about c_C at c_T + v is
/// Σ_β L_β v^β with L_β = Σ_α (−1)^|α| C(α+β, α) a_{α+β}(c_T − c_C) M_α, truncated at
/// |α| + |β| ≤ ORDER so the neglected terms are all of one order.
pub(super) fn multipole_to_local_terms() -> &'static [Term] {
    static TERMS_TABLE: OnceLock<Vec<Term>> = OnceLock::new();
    TERMS_TABLE.get_or_init(|| {
        let mut terms = Vec::new();
        for (beta, &(ba, bb)) in exponents().iter().enumerate() {
            for (alpha, &(aa, ab)) in exponents().iter().enumerate() {
                if aa + ab + ba + bb > ORDER {
                    continue;
                }
                let sign = if (aa + ab) % 2 == 0 { 1.0 } else { -1.0 };
                terms.push(Term {
                    to: beta as u8,
                    from: alpha as u8,
                    with: index(aa + ba, ab + bb) as u8,
                    coefficient: sign * binomial(aa + ba, aa) * binomial(ab + bb, ab),
                });
            }
        }
        terms
    })
}

/// Multipole to multipole: moments about a child's centroid shifted by d = c_child − c_parent,
/// M_α(parent) += Σ_{κ ≤ α} C(α, κ) M_κ(child) d^{α−κ}.
pub(super) fn multipole_shift_terms() -> &'static [Term] {
    static TERMS_TABLE: OnceLock<Vec<Term>> = OnceLock::new();
    TERMS_TABLE.get_or_init(|| {
        let mut terms = Vec::new();
        for (alpha, &(aa, ab)) in exponents().iter().enumerate() {
            for (kappa, &(ka, kb)) in exponents().iter().enumerate() {
                if ka > aa || kb > ab {
                    continue;
                }
                terms.push(Term {
                    to: alpha as u8,
                    from: kappa as u8,
                    with: index(aa - ka, ab - kb) as u8,
                    coefficient: binomial(aa, ka) * binomial(ab, kb),
                });
            }
        }
        terms
    })
}

/// out[to] += coefficient · input[from] · other[with] for every term, in the table's order.
/// Each table lists the terms of one `to` together: their sum is kept in a register and stored
/// once, instead of every addition waiting for the store of the one before (the same additions
/// in the same order, so the same bits).
pub(super) fn apply(
    terms: &[Term],
    input: &[f64; TERMS],
    other: &[f64; TERMS],
    out: &mut [f64; TERMS],
) {
    for run in terms.chunk_by(|a, b| a.to == b.to) {
        let to = run[0].to as usize;
        let mut sum = out[to];
        for t in run {
            sum += t.coefficient * input[t.from as usize] * other[t.with as usize];
        }
        out[to] = sum;
    }
}

/// Local to local: the expansion about a parent's centroid re-centred on a child's, s =
/// c_child − c_parent: L_κ(child) += Σ_{β ≥ κ} C(β, κ) L_β(parent) s^{β−κ}.
pub(super) fn local_shift_terms() -> &'static [Term] {
    static TERMS_TABLE: OnceLock<Vec<Term>> = OnceLock::new();
    TERMS_TABLE.get_or_init(|| {
        let mut terms = Vec::new();
        for (kappa, &(ka, kb)) in exponents().iter().enumerate() {
            for (beta, &(ba, bb)) in exponents().iter().enumerate() {
                if ka > ba || kb > bb {
                    continue;
                }
                terms.push(Term {
                    to: kappa as u8,
                    from: beta as u8,
                    with: index(ba - ka, bb - kb) as u8,
                    coefficient: binomial(ba, ka) * binomial(bb, kb),
                });
            }
        }
        terms
    })
}
