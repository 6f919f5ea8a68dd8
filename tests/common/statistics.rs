//! Goodness of fit shared by the statistical tests: the Kolmogorov–Smirnov distance of samples
//! from a distribution function, and its critical value.

/// The Kolmogorov–Smirnov statistic of `samples` against the distribution function `cdf`.
pub fn kolmogorov_smirnov(mut samples: Vec<f64>, cdf: impl Fn(f64) -> f64) -> f64 {
    samples.sort_by(f64::total_cmp);
    let n = samples.len() as f64;
    samples
        .iter()
        .enumerate()
        .map(|(k, &x)| {
            let f = cdf(x);
            (f - k as f64 / n).abs().max((f - (k + 1) as f64 / n).abs())
        })
        .fold(0.0, f64::max)
}

/// The KS statistic's critical value at significance 1 % for `n` samples (Smirnov's limit law).
pub fn ks_critical(n: usize) -> f64 {
    1.628 / (n as f64).sqrt()
}
