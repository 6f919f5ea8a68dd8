//! The Cartesian expansions of 1/|x| in the plane: monomials in graded order, the Taylor
//! coefficients of 1/|x| by the recurrence of Lindsay and Krasny, and the translation tables
//! (multipole to multipole, multipole to local, local to local) as lists of terms.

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

/// Taylor coefficients a_α = ∂^α(1/|x|)/α! at (x, y), |α| ≤ ORDER, by the recurrence above.
pub(super) fn taylor_coefficients(x: f64, y: f64) -> [f64; TERMS] {
    let mut a = [0.0; TERMS];
    let inv_r2 = 1.0 / (x * x + y * y);
    a[0] = inv_r2.sqrt();
    for k in 1..=ORDER {
        let (first, second) = ((2 * k - 1) as f64, (k - 1) as f64);
        let scale = -inv_r2 / k as f64;
        for b in 0..=k {
            let i = k - b;
            let mut s = 0.0;
            if i >= 1 {
                s += first * x * a[index(i - 1, b)];
            }
            if b >= 1 {
                s += first * y * a[index(i, b - 1)];
            }
            if i >= 2 {
                s += second * a[index(i - 2, b)];
            }
            if b >= 2 {
                s += second * a[index(i, b - 2)];
            }
            a[index(i, b)] = scale * s;
        }
    }
    a
}

/// One term of a translation: out[to] += coefficient · input[from] · other[with].
#[derive(Debug, Clone, Copy)]
pub(super) struct Term {
    to: u8,
    from: u8,
    with: u8,
    coefficient: f64,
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

pub(super) fn apply(
    terms: &[Term],
    input: &[f64; TERMS],
    other: &[f64; TERMS],
    out: &mut [f64; TERMS],
) {
    for t in terms {
        out[t.to as usize] += t.coefficient * input[t.from as usize] * other[t.with as usize];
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

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn taylor_coefficients_match_finite_differences_of_lower_ones() {
        // a_{α+e_x} (α_x + 1) = ∂_x a_α: check every coefficient's x and y derivatives.
        let (x, y, h) = (0.7, -0.4, 1e-5);
        let a = taylor_coefficients(x, y);
        let (px, mx) = (taylor_coefficients(x + h, y), taylor_coefficients(x - h, y));
        let (py, my) = (taylor_coefficients(x, y + h), taylor_coefficients(x, y - h));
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
}
