//! Barycentric Lagrange interpolation on Chebyshev points of the second kind (Berrut and
//! Trefethen, SIAM Review 46, 2004): a cluster's particles act on far targets through the
//! (p+1)² proxy points t_kl of its box with weights Q_kl = Σ_j q_j L_k(x_j) L_l(y_j) (in space
//! the (p+1)³ points t_klm with Q_klm = Σ_j q_j L_k(x_j) L_l(y_j) L_m(z_j)), where L_k are the
//! Lagrange polynomials of degree p, evaluated by the barycentric formula
//! L_k(u) = (b_k/(u − s_k)) / Σ_m b_m/(u − s_m), b_k = (−1)^k (halved at the ends).

/// The Chebyshev points of degree p on [−1, 1] and their barycentric weights.
#[derive(Debug, Clone)]
pub(super) struct Chebyshev {
    nodes: Vec<f64>,
    barycentric: Vec<f64>,
}

/// A cluster's proxy points and weights, in the order (k, l) ↦ k (p+1) + l (in space
/// (k, l, m) ↦ (k (p+1) + l)(p+1) + m).
#[derive(Debug, Clone)]
pub(super) struct Proxies<const D: usize> {
    pub(super) coordinates: [Vec<f64>; D],
    pub(super) weight: Vec<f64>,
}

impl<const D: usize> Proxies<D> {
    /// The proxy points' coordinates.
    pub(super) fn points(&self) -> [&[f64]; D] {
        std::array::from_fn(|k| &self.coordinates[k][..])
    }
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

    /// Proxy points per cluster in dimension D, (p+1)^D.
    pub(super) fn points<const D: usize>(&self) -> usize {
        self.nodes.len().pow(D as u32)
    }

    pub(super) fn empty_weights<const D: usize>(&self) -> Vec<f64> {
        vec![0.0; self.points::<D>()]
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

    /// Adds the points with weights `ws` (1 without) to the proxy weights of the box centred
    /// at `centre` with half-widths `half`.
    pub(super) fn accumulate<const D: usize>(
        &self,
        centre: [f64; D],
        half: [f64; D],
        points: [&[f64]; D],
        ws: Option<&[f64]>,
        weights: &mut [f64],
    ) {
        let m = self.nodes.len();
        let mut lagrange: [Vec<f64>; D] = std::array::from_fn(|_| vec![0.0; m]);
        let scale = half.map(|h| 1.0 / h);
        for j in 0..points[0].len() {
            for k in 0..D {
                self.lagrange((points[k][j] - centre[k]) * scale[k], &mut lagrange[k]);
            }
            let q = ws.map_or(1.0, |w| w[j]);
            // The products of the first D − 1 factors, then the last one along a row.
            let last = &lagrange[D - 1];
            let mut row = |offset: usize, factor: f64| {
                for (w, &b) in weights[offset..offset + m].iter_mut().zip(last) {
                    *w += factor * b;
                }
            };
            for (k, &a) in lagrange[0].iter().enumerate() {
                let qa = q * a;
                if D == 2 {
                    row(k * m, qa);
                } else {
                    for (l, &b) in lagrange[1].iter().enumerate() {
                        row((k * m + l) * m, qa * b);
                    }
                }
            }
        }
    }

    /// The proxy points of the box and the given weights.
    pub(super) fn proxies<const D: usize>(
        &self,
        centre: [f64; D],
        half: [f64; D],
        weight: Vec<f64>,
    ) -> Proxies<D> {
        let m = self.nodes.len();
        let count = self.points::<D>();
        let coordinates = std::array::from_fn(|k| {
            // Coordinate k of proxy `index` takes node (index / m^(D−1−k)) mod m.
            let stride = m.pow((D - 1 - k) as u32);
            (0..count)
                .map(|index| centre[k] + half[k] * self.nodes[(index / stride) % m])
                .collect()
        });
        Proxies {
            coordinates,
            weight,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proxy_weights_integrate_polynomials_of_the_degree_exactly() {
        // Σ_kl Q_kl P(t_kl) = Σ_j P(x_j) for every P of degree ≤ p in each variable.
        let chebyshev = Chebyshev::new(6);
        let (centre, half) = ([0.3, -0.2], [0.5, 0.25]);
        let xs: Vec<f64> = (0..50)
            .map(|j| 0.3 + 0.5 * (j as f64 * 0.731).sin())
            .collect();
        let ys: Vec<f64> = (0..50)
            .map(|j| -0.2 + 0.25 * (j as f64 * 1.37).cos())
            .collect();
        let mut weights = chebyshev.empty_weights::<2>();
        chebyshev.accumulate(centre, half, [&xs, &ys], None, &mut weights);
        let proxies = chebyshev.proxies(centre, half, weights);
        let poly = |x: f64, y: f64| x.powi(6) * y.powi(5) - 3.0 * x * y.powi(6) + 2.0;
        let exact: f64 = xs.iter().zip(&ys).map(|(&x, &y)| poly(x, y)).sum();
        let [px, py] = proxies.points();
        let through: f64 = (0..px.len())
            .map(|k| proxies.weight[k] * poly(px[k], py[k]))
            .sum();
        assert!(
            (exact - through).abs() < 1e-12 * exact.abs(),
            "{exact} {through}"
        );
    }

    #[test]
    fn proxy_weights_in_space_integrate_polynomials_of_the_degree_exactly() {
        let chebyshev = Chebyshev::new(5);
        let (centre, half) = ([0.3, -0.2, 0.1], [0.5, 0.25, 0.4]);
        let column = |c: f64, h: f64, f: f64| -> Vec<f64> {
            (0..80).map(|j| c + h * (j as f64 * f).sin()).collect()
        };
        let (xs, ys, zs) = (
            column(0.3, 0.5, 0.731),
            column(-0.2, 0.25, 1.37),
            column(0.1, 0.4, 2.11),
        );
        let mut weights = chebyshev.empty_weights::<3>();
        chebyshev.accumulate(centre, half, [&xs, &ys, &zs], None, &mut weights);
        let proxies = chebyshev.proxies(centre, half, weights);
        let poly =
            |x: f64, y: f64, z: f64| x.powi(5) * y.powi(4) * z.powi(5) - 3.0 * x * z.powi(3) + 2.0;
        let exact: f64 = (0..80).map(|j| poly(xs[j], ys[j], zs[j])).sum();
        let [px, py, pz] = proxies.points();
        assert_eq!(px.len(), 216);
        let through: f64 = (0..px.len())
            .map(|k| proxies.weight[k] * poly(px[k], py[k], pz[k]))
            .sum();
        assert!(
            (exact - through).abs() < 1e-12 * exact.abs(),
            "{exact} {through}"
        );
    }
}
