//! The laws in space: forces are −∇E in R³ for every law, field and a species table, and the
//! paper's law V = 1/|x| is there the Coulomb law, whose uniform shell pulls nothing inside it
//! (Newton's shell theorem), which it does not do in the plane.

use crate::common::statistics::{kolmogorov_smirnov, ks_critical};
use confine::bench::benchmark_laws;
use confine::physics::energy::{reference_energy_and_forces, reference_sums, Energy};
use confine::physics::geometry::{
    BoundaryQuery, Contour, Domain, Domain3, Role, Solid, Sweep, ON_WALL_TOLERANCE,
};
use confine::physics::integrator::{Integrator, Method};
use confine::physics::interaction::{
    Drive, Field, Interaction, Law, Oscillation, PairTerm, Well, COULOMB,
};
use confine::physics::pairs::{Kernel, KernelChoice};
use confine::physics::{Positions, Vec2, Vec3, Vector};

/// `n` points spread through the unit ball (a Fibonacci sphere per shell radius).
fn cloud(n: usize) -> Vec<Vec3> {
    (0..n)
        .map(|k| {
            let r = ((k as f64 + 0.5) / n as f64).cbrt();
            fibonacci_sphere(k, n) * r
        })
        .collect()
}

/// Point `k` of `n` on the unit sphere, spread evenly by the golden angle.
fn fibonacci_sphere(k: usize, n: usize) -> Vec3 {
    let z = 1.0 - (2.0 * k as f64 + 1.0) / n as f64;
    let a = k as f64 * 2.399_963_229_728_653;
    let s = (1.0 - z * z).sqrt();
    Vec3::new(s * a.cos(), s * a.sin(), z)
}

fn interactions(n: usize) -> Vec<(String, Interaction)> {
    // The benchmark's laws, and a Riesz exponent of space's own range 1 < s < 3.
    let mut laws = benchmark_laws();
    laws.push(Law::Riesz { s: 2.5 });
    let mut all: Vec<(String, Interaction)> = laws
        .iter()
        .map(|&law| (law.formula(), Interaction::single(law)))
        .collect();
    let term = |law, strength| PairTerm { law, strength };
    let (a, b) = (n / 3, n / 4);
    let table = Interaction::species(
        vec![a, b, n - a - b],
        vec![
            vec![term(COULOMB, 1.0), term(COULOMB, 3.0), term(Law::Log, 0.5)],
            vec![
                term(COULOMB, 3.0),
                term(Law::Riesz { s: 0.5 }, 2.0),
                term(COULOMB, 0.0),
            ],
            vec![
                term(Law::Log, 0.5),
                term(COULOMB, 0.0),
                term(Law::Yukawa { length: 0.3 }, 1.5),
            ],
        ],
    )
    .unwrap();
    all.push(("three species".to_string(), table));
    all
}

fn fields() -> Vec<Field<3>> {
    vec![
        Field::Drive(Drive {
            force: Vec3::new(0.002, -0.001, 0.004),
            oscillation: Some(Oscillation {
                amplitude: Vec3::new(0.001, 0.003, -0.002),
                angular_frequency: 1.7,
                phase: 0.3,
            }),
            weight: 1.0,
        }),
        Field::Well(Well {
            stiffness: 2.0,
            centre: Vec3::new(0.1, -0.2, 0.3),
            weight: 0.01,
        }),
    ]
}

#[test]
fn forces_in_space_are_minus_the_gradient_of_the_energy_for_every_law_field_and_species_table() {
    let n = 40;
    let mut points = cloud(n);
    // A close pair: particle 1 moved to 1e-3 from particle 0, off every coordinate axis.
    points[1] = points[0] + Vec3::new(6e-4, 0.0, 8e-4);
    let (t, h) = (0.8, 1e-7);
    let fields = fields();
    for (name, interaction) in interactions(n) {
        let energy = |points: &[Vec3]| reference_sums(&interaction, &fields, t, points).0;
        let (_, forces) = reference_sums(&interaction, &fields, t, &points);
        for i in [0, 1, 7, 39] {
            for axis in 0..3 {
                let (mut plus, mut minus) = (points.clone(), points.clone());
                plus[i][axis] += h;
                minus[i][axis] -= h;
                let derivative = (energy(&plus) - energy(&minus)) / (2.0 * h);
                let fi = forces[i][axis];
                // Truncation O(h²) relative to F, and the round-off of E's difference quotient
                // (E reaches 2e4 with s = 2.5 at the close pair).
                let round_off = 4.0 * f64::EPSILON * energy(&points).abs() / h;
                assert!(
                    (fi + derivative).abs() < 1e-5 * fi.abs().max(1e-3) + round_off,
                    "{name}: particle {i} axis {axis}: F = {fi}, -dE = {}",
                    -derivative
                );
            }
        }
    }
}

/// The force and potential energy of a test particle at `a` e₁ from a unit sphere (a circle in
/// the plane) of `n` equal charges, per charge: the sums with the test particle less those
/// without it, rescaled from the pair prefactor 1/(n(n − 1)).
fn pull_of_a_shell<const D: usize>(shell: &[Vector<D>], a: f64) -> (Vector<D>, f64) {
    let interaction = Interaction::single(COULOMB);
    let mut with = shell.to_vec();
    let mut test = Vector::<D>::zeros();
    test[0] = a;
    with.push(test);
    let m = with.len() as f64;
    let (e_with, forces) = reference_sums::<D>(&interaction, &[], 0.0, &with);
    let (e_without, _) = reference_sums::<D>(&interaction, &[], 0.0, shell);
    let without = shell.len() as f64;
    let per_charge = m * (m - 1.0) / without;
    let potential = (e_with * m * (m - 1.0) - e_without * without * (without - 1.0)) / without;
    (forces[shell.len()] * per_charge, potential)
}

#[test]
fn the_paper_law_is_the_coulomb_law_in_space_a_shell_pulls_nothing_inside_it() {
    let n = 4000;
    let sphere: Vec<Vec3> = (0..n).map(|k| fibonacci_sphere(k, n)).collect();
    // Inside: no force and the potential 1/R = 1 everywhere; outside: the whole charge at the
    // centre, force 1/a² outward and potential 1/a. The shell is a quadrature of the sphere by
    // n golden-angle points; at n = 4000 it misses the force by at most 3.0e-6 and the potential
    // by 4.2e-8 (relative) at these distances, so 3e-5 leaves a margin of 10.
    for a in [0.0, 0.3, 0.6] {
        let (force, potential) = pull_of_a_shell(&sphere, a);
        assert!(force.norm() < 3e-5, "inside at {a}: force {force:?}");
        assert!(
            (potential - 1.0).abs() < 3e-5,
            "inside at {a}: potential {potential}"
        );
    }
    for a in [1.5, 3.0] {
        let (force, potential) = pull_of_a_shell(&sphere, a);
        assert!(
            (force - Vec3::x() / (a * a)).norm() < 3e-5 / (a * a),
            "outside at {a}: {force:?}"
        );
        assert!(
            (potential - 1.0 / a).abs() < 3e-5 / a,
            "outside at {a}: {potential}"
        );
    }
    // In the plane the same law is not harmonic: a ring of charges pushes a charge inside it
    // towards the centre: at a = 0.6 with 0.49, against 0.70 outward at a = 1.5.
    let ring: Vec<Vec2> = (0..n)
        .map(|k| {
            let angle = std::f64::consts::TAU * k as f64 / n as f64;
            Vec2::new(angle.cos(), angle.sin())
        })
        .collect();
    let (inside, _) = pull_of_a_shell(&ring, 0.6);
    assert!(
        inside.x < -0.1,
        "a ring pulls a charge inside it: {inside:?}"
    );
}

#[test]
fn the_direct_sum_in_space_is_the_reference_for_every_law_field_and_species_table() {
    let n = 300;
    let mut points = cloud(n);
    points[1] = points[0] + Vec3::new(6e-4, 0.0, 8e-4);
    let pos = Positions::new(&points);
    let t = 0.8;
    for (name, interaction) in interactions(n) {
        let energy = Energy::<3> {
            interaction,
            fields: fields(),
            ..Default::default()
        };
        let mut forces = Positions::<3>::zeros(n);
        let (e_ref, f_ref) = reference_energy_and_forces(&energy, t, &pos);
        let largest = f_ref.iter().map(|f| f.norm()).fold(0.0, f64::max);
        // Every kernel this CPU has: AVX-512 where it is there, the portable loop for the rest.
        for kernel in Kernel::available() {
            let e = energy
                .evaluate_with(KernelChoice::Use(kernel), t, &pos, &mut forces, true)
                .unwrap();
            let label = format!("{name}, {}", kernel.name());
            assert!(
                (e - e_ref).abs() < 1e-12 * e_ref.abs(),
                "{label}: E {e} vs {e_ref}"
            );
            for (i, fr) in f_ref.iter().enumerate() {
                assert!(
                    (forces.get(i) - fr).norm() < 1e-12 * largest,
                    "{label}: particle {i}: {} vs {fr}",
                    forces.get(i)
                );
            }
        }
        // The closest pair is the one placed 1e-3 apart.
        let full = energy.evaluate_full(Default::default(), t, &pos, &mut forces);
        assert!(
            (full.closest_distance - 1e-3).abs() < 1e-15,
            "{name}: {}",
            full.closest_distance
        );
        assert!(full.closest_particle < 2);
    }
}

/// n particles of one law relaxed in the unit ball by the projected Euler scheme from a start
/// spread through the ball of radius 0.9, to the time `time_per_particle` · n (the pair forces
/// scale like 1/n): their final positions, and which of them are on the sphere.
fn relax_in_the_ball(law: Law, n: usize, dt: f64, time_per_particle: f64) -> Vec<(Vec3, bool)> {
    let section = Domain::new(vec![(Contour::circle(Vec2::zeros(), 1.0), Role::Outer)]).unwrap();
    let ball = Domain3::new(
        Solid::new(1, section, Sweep::about_x_axis()).unwrap(),
        Vec::new(),
    )
    .unwrap();
    let energy = Energy::<3> {
        interaction: Interaction::single(law),
        ..Default::default()
    };
    let start: Vec<Vec3> = cloud(n).into_iter().map(|p| 0.9 * p).collect();
    let mut pos = Positions::new(&start);
    let mut integrator = Integrator::<3>::new(Method::ProjectedEuler, n, dt);
    let steps = (time_per_particle * n as f64 / dt).round() as u64;
    for k in 0..steps {
        integrator.advance(&energy, &ball, k as f64 * dt, &mut pos, dt);
    }
    pos.iter()
        .map(|p| (p, ball.signed_distance(p) > -ON_WALL_TOLERANCE))
        .collect()
}

/// Potential theory in R³: the Coulomb (s = 1) equilibrium of the ball is the uniform measure on
/// its sphere, whose potential is 1 everywhere inside. Measured (n = 500, 1000, 2000): 3.2 %,
/// 3.4 % and 3.05 % of the charges stay inside, where the shell they relax into pulls them by
/// almost nothing (the shell theorem), so they leave it slowly; the z coordinates of those on the
/// sphere are uniform on [−1, 1] (Archimedes) with KS distances 0.011, 0.0089 and 0.0066, below
/// the 1 % critical value of independent samples (0.074, 0.052, 0.037); their potential at three
/// interior points is within 5.5e-4 of 1 at n = 1000 and 9.1e-4 at n = 2000.
#[test]
fn coulomb_charges_in_the_ball_go_to_the_sphere_and_spread_uniformly_over_it() {
    for n in [1000, 2000] {
        let relaxed = relax_in_the_ball(COULOMB, n, 50.0, 10.0);
        let sphere: Vec<Vec3> = relaxed
            .iter()
            .filter(|(_, on)| *on)
            .map(|(p, _)| *p)
            .collect();
        let inside = 1.0 - sphere.len() as f64 / n as f64;
        assert!(inside < 0.05, "n = {n}: {inside} of the charges inside");
        let ks = kolmogorov_smirnov(sphere.iter().map(|p| p.z).collect(), |z| (z + 1.0) / 2.0);
        let critical = ks_critical(sphere.len());
        assert!(
            ks < critical,
            "n = {n}: z on the sphere is not uniform: KS {ks} ≥ {critical}"
        );
        for at in [
            Vec3::new(0.3, 0.0, 0.0),
            Vec3::new(0.0, -0.4, 0.3),
            Vec3::new(0.2, 0.3, -0.5),
        ] {
            let potential =
                sphere.iter().map(|p| 1.0 / (p - at).norm()).sum::<f64>() / sphere.len() as f64;
            assert!(
                (potential - 1.0).abs() < 3e-3,
                "n = {n}: potential {potential} at {at}"
            );
        }
    }
}

/// For 1 < s < 3 the Riesz equilibrium of the ball has the density ∝ (1 − r²)^((s−3)/2); for
/// s = 2 the mass within r is F(r) = (2/π)(asin r − r√(1 − r²)). The density is singular at
/// the wall, and the discrete equilibrium puts its boundary layer of one spacing (0.13 at
/// n = 2000, holding 40 % of the mass) on the sphere, which takes the mass from just inside it:
/// F − F_closed at r = 0.3, 0.5, 0.7 measured −0.006, −0.010, −0.025 at n = 500, −0.007, −0.027,
/// −0.069 at n = 1000 and −0.002, −0.017, −0.053 at n = 2000, hence the tolerance 0.07. The
/// uniform ball (F(0.7) = 0.343) and the sphere of s = 1 (F(0.7) ≈ 0) lie far outside it.
#[test]
fn the_riesz_equilibrium_with_s_2_fills_the_ball_with_the_density_of_potential_theory() {
    let closed = |r: f64| 2.0 / std::f64::consts::PI * (r.asin() - r * (1.0 - r * r).sqrt());
    let n = 2000;
    let relaxed = relax_in_the_ball(Law::Riesz { s: 2.0 }, n, 10.0, 5.0);
    let mut radii: Vec<f64> = relaxed.iter().map(|(p, _)| p.norm()).collect();
    radii.sort_by(f64::total_cmp);
    let fraction = |r: f64| radii.partition_point(|&x| x < r) as f64 / n as f64;
    for r in [0.3, 0.5, 0.7] {
        let (measured, expected) = (fraction(r), closed(r));
        assert!(
            (measured - expected).abs() < 0.07,
            "F({r}) = {measured}, expected {expected}"
        );
    }
    assert!(
        (0.1..0.25).contains(&fraction(0.7)),
        "F(0.7) = {}",
        fraction(0.7)
    );
}
