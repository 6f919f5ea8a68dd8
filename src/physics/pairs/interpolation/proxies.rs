//! Barycentric Lagrange interpolation on Chebyshev points of the second kind (Berrut and
//! Trefethen, SIAM Review 46, 2004): a cluster's particles act on far targets through the
//! (p+1)² proxy points t_kl of its box with weights Q_kl = Σ_j q_j L_k(x_j) L_l(y_j), where L_k
//! are the Lagrange polynomials of degree p, evaluated by the barycentric formula
//! L_k(u) = (b_k/(u − s_k)) / Σ_m b_m/(u − s_m), b_k = (−1)^k (halved at the ends).

/// The Chebyshev points of degree p on [−1, 1] and their barycentric weights.
#[derive(Debug, Clone)]
pub(super) struct Chebyshev {
    nodes: Vec<f64>,
    barycentric: Vec<f64>,
}

/// A cluster's proxy points and weights, in the order (k, l) ↦ k (p+1) + l.
#[derive(Debug, Clone)]
pub(super) struct Proxies {
    pub(super) x: Vec<f64>,
    pub(super) y: Vec<f64>,
    pub(super) weight: Vec<f64>,
}

impl Chebyshev {
    /// s_k = cos(kπ/p), k = 0..=p.
    pub(super) fn new(degree: usize) -> Chebyshev {
        let p = degree.max(1);
        let nodes = (0..=p)
            .map(|k| (k as f64 * std::f64::consts::PI / p as f64).cos())
            .collect();
        let barycentric = (0..=p)
            .map(|k| {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                if k == 0 || k == p {
                    0.5 * sign
                } else {
                    sign
                }
            })
            .collect();
        Chebyshev { nodes, barycentric }
    }

    /// Proxy points per cluster, (p+1)².
    pub(super) fn points(&self) -> usize {
        self.nodes.len() * self.nodes.len()
    }

    pub(super) fn empty_weights(&self) -> Vec<f64> {
        vec![0.0; self.points()]
    }

    /// L_0(u) … L_p(u) into `out`.
    fn lagrange(&self, u: f64, out: &mut [f64]) {
        if let Some(k) = self.nodes.iter().position(|&s| s == u) {
            out.fill(0.0);
            out[k] = 1.0;
            return;
        }
        let mut total = 0.0;
        for ((o, &s), &b) in out.iter_mut().zip(&self.nodes).zip(&self.barycentric) {
            *o = b / (u - s);
            total += *o;
        }
        let inverse = 1.0 / total;
        for o in out.iter_mut() {
            *o *= inverse;
        }
    }

    /// Adds the points (xs, ys) with weights `ws` (1 without) to the proxy weights of the box
    /// centred at `centre` with half-widths `half`.
    pub(super) fn accumulate(
        &self,
        centre: (f64, f64),
        half: (f64, f64),
        xs: &[f64],
        ys: &[f64],
        ws: Option<&[f64]>,
        weights: &mut [f64],
    ) {
        let m = self.nodes.len();
        let (mut lx, mut ly) = (vec![0.0; m], vec![0.0; m]);
        let (sx, sy) = (1.0 / half.0, 1.0 / half.1);
        for (j, (&x, &y)) in xs.iter().zip(ys).enumerate() {
            self.lagrange((x - centre.0) * sx, &mut lx);
            self.lagrange((y - centre.1) * sy, &mut ly);
            let q = ws.map_or(1.0, |w| w[j]);
            for (k, &a) in lx.iter().enumerate() {
                let qa = q * a;
                for (w, &b) in weights[k * m..(k + 1) * m].iter_mut().zip(&ly) {
                    *w += qa * b;
                }
            }
        }
    }

    /// The proxy points of the box and the given weights.
    pub(super) fn proxies(
        &self,
        centre: (f64, f64),
        half: (f64, f64),
        weight: Vec<f64>,
    ) -> Proxies {
        let m = self.nodes.len();
        let mut x = Vec::with_capacity(m * m);
        let mut y = Vec::with_capacity(m * m);
        for &sk in &self.nodes {
            for &sl in &self.nodes {
                x.push(centre.0 + half.0 * sk);
                y.push(centre.1 + half.1 * sl);
            }
        }
        Proxies { x, y, weight }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proxy_weights_integrate_polynomials_of_the_degree_exactly() {
        // Σ_kl Q_kl P(t_kl) = Σ_j P(x_j) for every P of degree ≤ p in each variable.
        let chebyshev = Chebyshev::new(6);
        let (centre, half) = ((0.3, -0.2), (0.5, 0.25));
        let xs: Vec<f64> = (0..50)
            .map(|j| 0.3 + 0.5 * (j as f64 * 0.731).sin())
            .collect();
        let ys: Vec<f64> = (0..50)
            .map(|j| -0.2 + 0.25 * (j as f64 * 1.37).cos())
            .collect();
        let mut weights = chebyshev.empty_weights();
        chebyshev.accumulate(centre, half, &xs, &ys, None, &mut weights);
        let proxies = chebyshev.proxies(centre, half, weights);
        let poly = |x: f64, y: f64| x.powi(6) * y.powi(5) - 3.0 * x * y.powi(6) + 2.0;
        let exact: f64 = xs.iter().zip(&ys).map(|(&x, &y)| poly(x, y)).sum();
        let through: f64 = (0..proxies.x.len())
            .map(|k| proxies.weight[k] * poly(proxies.x[k], proxies.y[k]))
            .sum();
        assert!(
            (exact - through).abs() < 1e-12 * exact.abs(),
            "{exact} {through}"
        );
    }
}
