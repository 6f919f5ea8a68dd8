//! Reflected Brownian motion in space: free particles released at one point fill a ball and a
//! torus uniformly, with the schemes whose wall rule has no atom on the wall; every particle stays
//! in Ω̄ after every step.

use super::stochastic;
use crate::common::statistics::{kolmogorov_smirnov, ks_critical};
use confine::physics::energy::Energy;
use confine::physics::geometry::{BoundaryQuery, Contour, Domain, Domain3, Role, Solid, Sweep};
use confine::physics::integrator::Integrator;
use confine::physics::interaction::Interaction;
use confine::physics::{Positions, Vec2, Vec3};

fn revolved(centre: Vec2, radius: f64) -> Domain3 {
    let section = Domain::new(vec![(Contour::circle(centre, radius), Role::Outer)]).unwrap();
    Domain3::new(
        Solid::new(1, section, Sweep::about_x_axis()).unwrap(),
        Vec::new(),
    )
    .unwrap()
}

/// `n` free particles from `start` at temperature `temperature`, stepped to `time`.
fn diffuse(
    domain: &Domain3,
    start: Vec3,
    name: &str,
    n: usize,
    dt: f64,
    time: f64,
) -> Positions<3> {
    let energy = Energy::<3> {
        interaction: Interaction::without_pairs(),
        ..Default::default()
    };
    let mut pos = Positions::new(&vec![start; n]);
    let mut stepper =
        Integrator::<3>::new(stochastic(name), n, dt).with_noise(&vec![0.5; n], 11, 0);
    for k in 0..(time / dt).round() as u64 {
        stepper.advance(&energy, domain, k as f64 * dt, &mut pos, dt);
        for p in pos.iter() {
            assert!(
                domain.signed_distance(p) <= 1e-12,
                "{name}: {p} outside at step {k}"
            );
        }
    }
    pos
}

#[test]
fn free_diffusion_fills_the_ball_and_the_torus_uniformly() {
    let n = 20_000;
    let critical = ks_critical(n);
    let ball = revolved(Vec2::zeros(), 1.0);
    // A torus: the tube of radius a = 0.4 about the circle of radius 1. Uniform in it, the
    // coordinate along the axis has the semicircle law on [−a, a] (the tube's section weighted
    // by the distance from the axis, which is symmetric about 1 there).
    let a = 0.4;
    let torus = revolved(Vec2::new(0.0, 1.0), a);
    let semicircle = |u: f64| {
        let u = u.clamp(-a, a);
        0.5 + (u * (a * a - u * u).sqrt() + a * a * (u / a).asin()) / (std::f64::consts::PI * a * a)
    };
    // The radial law's KS distance at Δt = 4e-3, 2e-3 and 1e-3 measured 0.0098, 0.0059, 0.0072
    // (em-symmetrized) and 0.0109, 0.0089, 0.0079 (em-half-space): the step's bias at the curved
    // wall shows at 4e-3, so the ball is run at 2e-3.
    for name in ["em-symmetrized", "em-half-space"] {
        let in_ball = diffuse(&ball, Vec3::zeros(), name, n, 2e-3, 4.0);
        // Uniform in the ball: the distance from the centre has the law r³.
        let radial = kolmogorov_smirnov(in_ball.iter().map(|p| p.norm()).collect(), |r| r.powi(3));
        // And no direction is preferred: the height x₃ has the ball's marginal density
        // (3/4)(1 − x₃²), which the third component of the noise has to fill.
        let height = kolmogorov_smirnov(in_ball.iter().map(|p| p.z).collect(), |z| {
            let z = z.clamp(-1.0, 1.0);
            0.5 + 0.75 * (z - z * z * z / 3.0)
        });
        let in_torus = diffuse(&torus, Vec3::new(0.0, 1.0, 0.0), name, n, 4e-3, 2.0);
        let axial = kolmogorov_smirnov(in_torus.iter().map(|p| p.x).collect(), semicircle);
        eprintln!("{name}: KS radial {radial:.4}, height {height:.4}, torus {axial:.4}, critical {critical:.4}");
        assert!(radial < critical, "{name}: radial KS {radial}");
        assert!(height < critical, "{name}: x₃ KS {height}");
        assert!(axial < critical, "{name}: torus KS {axial}");
    }
}
