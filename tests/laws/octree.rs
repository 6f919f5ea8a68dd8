//! The octree in space: the interpolation treecode over an octree against the direct sum for every
//! long-range law, in the ball and with the particles crowding its sphere; θ = 0 is the direct
//! sum, the error falls with the degree, and one and two threads give the same bits.

use confine::bench::space::uniform_ball;
use confine::physics::energy::Energy;
use confine::physics::interaction::{Interaction, Law, COULOMB};
use confine::physics::pairs::tree::TreeParams;
use confine::physics::pairs::{KernelChoice, Summation};
use confine::physics::{Positions, Vec3};

const N: usize = 8000;

/// The long-range laws, with the Riesz exponents of space's range (s = 1 the Coulomb law).
fn long_range_laws() -> Vec<Law> {
    vec![
        COULOMB,
        Law::Riesz { s: 0.5 },
        Law::Riesz { s: 2.5 },
        Law::Log,
        Law::Yukawa { length: 0.2 },
        Law::AttractRepel { a: 3.0, b: 0.0 },
    ]
}

/// Half the particles on the unit sphere, the rest just inside it: thin, crowded clusters.
fn crowding_the_sphere(n: usize) -> Positions<3> {
    let points: Vec<Vec3> = (0..n)
        .map(|k| {
            let z = 1.0 - (2.0 * k as f64 + 1.0) / n as f64;
            let a = k as f64 * 2.399_963_229_728_653;
            let s = (1.0 - z * z).sqrt();
            let r = if k % 2 == 0 {
                1.0
            } else {
                1.0 - 0.01 * ((k as f64 * 0.618_033_988_749_895) % 1.0)
            };
            r * Vec3::new(s * a.cos(), s * a.sin(), z)
        })
        .collect();
    Positions::new(&points)
}

/// E and the forces of `law` by `summation`.
fn evaluated(law: Law, summation: Summation, pos: &Positions<3>) -> (f64, Positions<3>) {
    let energy = Energy::<3> {
        interaction: Interaction::single(law),
        summation,
        ..Default::default()
    };
    let mut force = Positions::<3>::zeros(pos.len());
    let value = energy
        .evaluate_full(KernelChoice::Best, 0.0, pos, &mut force)
        .energy;
    (value, force)
}

/// The rms force error relative to the rms force, and the relative energy error, of `summation`
/// against the direct sum.
fn errors(law: Law, summation: Summation, pos: &Positions<3>) -> (f64, f64) {
    let (exact_energy, exact) = evaluated(law, Summation::Direct, pos);
    let (energy, force) = evaluated(law, summation, pos);
    let (mut error, mut norm) = (0.0, 0.0);
    for (f, g) in force.iter().zip(exact.iter()) {
        error += (f - g).norm_squared();
        norm += g.norm_squared();
    }
    (
        (error / norm).sqrt(),
        (energy - exact_energy).abs() / exact_energy.abs(),
    )
}

fn octree(theta: f64, degree: usize) -> Summation {
    Summation::Tree(TreeParams {
        theta,
        degree,
        ..TreeParams::interpolation()
    })
}

/// The bound the scenes rely on: at its defaults the octree keeps the rms force error below 1e-5
/// and the energy error below what the energy alarm allows for, as the quadtree does in the
/// plane.
#[test]
fn the_octree_matches_the_direct_sum_for_every_long_range_law() {
    for (name, pos) in [
        ("uniform ball", uniform_ball(N, 5)),
        ("crowding the sphere", crowding_the_sphere(N)),
    ] {
        for law in long_range_laws() {
            let bound = Energy::<3> {
                interaction: Interaction::single(law),
                summation: Summation::Tree(TreeParams::interpolation()),
                ..Default::default()
            }
            .rise_tolerance();
            let (force, energy) = errors(law, Summation::Tree(TreeParams::interpolation()), &pos);
            eprintln!(
                "octree, {name}, {}: rms force error {force:.1e}, energy error {energy:.1e}",
                law.formula()
            );
            assert!(force < 1e-5, "{name}, {law:?}: rms force error {force:.1e}");
            assert!(energy < bound, "{name}, {law:?}: energy error {energy:.1e}");
        }
    }
}

#[test]
fn the_octree_converges_to_the_direct_sum_with_the_degree_and_is_it_at_theta_zero() {
    let pos = uniform_ball(N, 6);
    for law in [COULOMB, Law::Log, Law::Yukawa { length: 0.2 }] {
        let by_degree: Vec<f64> = [2, 4, 6, 8]
            .iter()
            .map(|&degree| errors(law, octree(TreeParams::interpolation().theta, degree), &pos).0)
            .collect();
        eprintln!(
            "octree, {}: rms force errors at degree 2, 4, 6, 8: {by_degree:?}",
            law.formula()
        );
        // Each two degrees gain at least a factor 5, down to round-off.
        for pair in by_degree.windows(2) {
            assert!(
                pair[1] < 0.2 * pair[0] || pair[1] < 1e-13,
                "{law:?}: {by_degree:?}"
            );
        }
        // θ = 0 opens every cluster: the direct sum, to round-off.
        let (force, energy) = errors(law, octree(0.0, 6), &pos);
        assert!(
            force < 1e-13 && energy < 1e-12,
            "{law:?}: {force:.1e}, {energy:.1e}"
        );
    }
}

#[test]
fn the_octree_gives_the_same_bits_on_one_and_two_threads() {
    let pos = crowding_the_sphere(N);
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| evaluated(COULOMB, Summation::Tree(TreeParams::interpolation()), &pos))
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one.0.to_bits(), two.0.to_bits());
    assert_eq!(one.1, two.1);
}
