use confine::bench::uniform_disk;
use confine::physics::energy::Energy;
use confine::physics::geometry::BoundaryQuery;
use confine::physics::observer::{Frame, Observer, ObserverError};
use confine::physics::pairs::tree::{self, TreeParams};
use confine::physics::pairs::Kernel;
use confine::physics::pairs::{ForcesChoice, Summation};
use confine::physics::simulation;
use confine::physics::Positions;
use confine::physics::Vec2;
use confine::scene::catalog;
use confine::scene::Overrides;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: usize = 20_000;

/// Half the particles exactly on the unit circle, the rest in a shell of width 0.01 inside it:
/// what a disk looks like once the wall has caught most of the particles.
fn clustered_on_the_boundary(n: usize) -> Positions {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let points: Vec<Vec2> = (0..n)
        .map(|k| {
            let angle = rng.random_range(0.0..std::f64::consts::TAU);
            let r = if k % 2 == 0 {
                1.0
            } else {
                1.0 - 0.01 * rng.random::<f64>()
            };
            Vec2::new(r * angle.cos(), r * angle.sin())
        })
        .collect();
    Positions::new(&points)
}

/// The channel scene's regular grid.
fn channel_grid(n: usize) -> Positions {
    let scene = catalog::load("channel")
        .unwrap()
        .into_scene(&Overrides {
            n: Some(n),
            ..Default::default()
        })
        .unwrap();
    Positions::new(&scene.setup.initial_positions().unwrap())
}

fn distributions() -> [(&'static str, Positions); 3] {
    [
        ("uniform disk", uniform_disk(N, 5)),
        ("clustered on the boundary", clustered_on_the_boundary(N)),
        ("channel grid", channel_grid(N)),
    ]
}

/// rms-normalised force error and rms relative potential error of the tree against the direct
/// sum, on every target.
fn tree_errors(pos: &Positions, params: TreeParams) -> (f64, f64) {
    let targets: Vec<usize> = (0..pos.len()).collect();
    let reference = tree::direct_sums_for(pos, &targets, Kernel::best());
    let sums = tree::sums(pos, params, Kernel::best(), true);
    let potential = (reference
        .iter()
        .zip(&sums.potential)
        .map(|(r, p)| ((p - r.potential) / r.potential).powi(2))
        .sum::<f64>()
        / pos.len() as f64)
        .sqrt();
    (
        tree::rms_force_error(&sums, &targets, &reference),
        potential,
    )
}

#[test]
fn tree_matches_the_direct_sum_to_1e_4_on_three_distributions() {
    for (name, pos) in distributions() {
        let (force, potential) = tree_errors(&pos, TreeParams::default());
        eprintln!("{name}: rms force error {force:.2e}, rms potential error {potential:.2e}");
        assert!(force <= 1e-4, "{name}: rms force error {force:.2e}");
        assert!(
            potential <= 1e-4,
            "{name}: rms potential error {potential:.2e}"
        );
    }
}

#[test]
fn tightening_the_opening_angle_converges_to_the_direct_sum() {
    for (name, pos) in [
        ("uniform disk", uniform_disk(N, 6)),
        ("clustered on the boundary", clustered_on_the_boundary(N)),
        ("channel grid", channel_grid(N)),
    ] {
        let errors: Vec<(f64, f64)> = [0.8, 0.6, 0.5, 0.4, 0.2]
            .iter()
            .map(|&theta| {
                tree_errors(
                    &pos,
                    TreeParams {
                        theta,
                        ..Default::default()
                    },
                )
            })
            .collect();
        eprintln!("{name}: (force, potential) errors at θ = 0.8, 0.6, 0.5, 0.4, 0.2: {errors:?}");
        // Each tightening at least halves the error, down to the near-field kernel's floor
        // (reached first where close neighbours dominate the forces).
        let floor = 1e-8;
        for pair in errors.windows(2) {
            assert!(
                pair[1].0 < 0.5 * pair[0].0 || pair[1].0 <= floor,
                "{name}: {errors:?}"
            );
            assert!(
                pair[1].1 < 0.5 * pair[0].1 || pair[1].1 <= floor,
                "{name}: {errors:?}"
            );
        }
        // θ = 0 opens every node: only the near-field kernel is left, whose single Newton step
        // leaves a relative error of about 4e-9 per pair.
        let (force, potential) = tree_errors(
            &pos,
            TreeParams {
                theta: 0.0,
                ..Default::default()
            },
        );
        assert!(
            force <= 1e-8 && potential <= 1e-8,
            "{name}, θ = 0: {force:.2e}, {potential:.2e}"
        );
    }
}

#[test]
fn tree_gives_bit_identical_results_on_one_and_two_threads() {
    let pos = clustered_on_the_boundary(N);
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| tree::sums(&pos, TreeParams::default(), Kernel::best(), true))
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn tree_energy_and_closest_pair_agree_with_the_direct_evaluation() {
    assert!(matches!(
        ForcesChoice::Auto.resolve(N, TreeParams::default(), false),
        Summation::Tree(_)
    ));
    for (name, pos) in distributions() {
        let evaluate = |summation| {
            let energy = Energy {
                summation,
                ..Default::default()
            };
            let mut force = Positions::zeros(N);
            (
                energy.evaluate_full(Default::default(), 0.0, &pos, &mut force),
                energy.rise_tolerance(),
            )
        };
        let (direct, _) = evaluate(Summation::Direct);
        let (by_tree, tolerance) =
            evaluate(ForcesChoice::Auto.resolve(N, TreeParams::default(), false));
        let relative = (by_tree.energy - direct.energy).abs() / direct.energy;
        eprintln!("{name}: energy relative error {relative:.2e}");
        // The simulator counts energy rises only above this bound.
        assert!(
            relative <= tolerance,
            "{name}: {relative:.2e} > {tolerance:.2e}"
        );
        // The closest pair lies in neighbouring leaves, so the tree finds it, to the near-field
        // kernel's precision.
        let closest = (by_tree.closest_distance - direct.closest_distance).abs();
        assert!(
            closest <= 1e-8 * direct.closest_distance,
            "{name}: {closest:.2e}"
        );
        assert_eq!(by_tree.closest_particle, direct.closest_particle, "{name}");
    }
}

/// Checks every step: positions in Ω̄, energy not rising beyond the tree's error.
struct Inside<'a> {
    domain: &'a confine::physics::geometry::Domain,
    energies: Vec<f64>,
    worst_escape: f64,
}

impl Observer for Inside<'_> {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.energies.push(frame.energy);
        for p in frame.current.iter() {
            self.worst_escape = self.worst_escape.max(self.domain.signed_distance(p));
        }
        Ok(())
    }
}

#[test]
fn circle_case1_with_100000_particles_runs_by_the_tree_and_stays_inside() {
    // The paper's case 1 at n = 10⁵ (scene disk-large), three steps of Δt = 5.
    let scene = catalog::load("disk-large")
        .unwrap()
        .into_scene(&Overrides {
            n: Some(100_000),
            t_end: Some(15.0),
            ..Default::default()
        })
        .unwrap();
    assert!(matches!(scene.setup.energy.summation, Summation::Tree(_)));
    let mut check = Inside {
        domain: &scene.setup.domain,
        energies: Vec::new(),
        worst_escape: f64::NEG_INFINITY,
    };
    let summary = simulation::run(&scene.setup, &mut check).unwrap();
    assert_eq!(summary.steps, 3);
    assert!(check.worst_escape <= 1e-12, "{}", check.worst_escape);
    let e = &check.energies;
    assert_eq!(e.len(), 4);
    for k in 1..e.len() {
        assert!(e[k] < e[k - 1], "E rose at step {k}: {e:?}");
    }
    assert!(summary.on_boundary > 0);
}
