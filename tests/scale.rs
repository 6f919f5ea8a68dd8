use confine::bench::{sample_targets, uniform_disk};
use confine::physics::energy::Energy;
use confine::physics::geometry::BoundaryQuery;
use confine::physics::observer::{Frame, Observer, ObserverError};
use confine::physics::pairs::tree::{self, KeptTree, TreeParams};
use confine::physics::pairs::{ForcesChoice, Summation};
use confine::physics::pairs::{Kernel, PairSums};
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
    // The stages and the steps share the tree: four evaluations a step and the last frame's,
    // nearly all of them on the kept tree.
    assert_eq!(summary.tree_builds + summary.tree_refits, 4 * 3 + 1);
    assert!(summary.tree_refits >= 4 * 3 - 2, "{summary:?}");
}

/// Every force and potential of `s`, as bits.
fn bits(s: &PairSums) -> Vec<u64> {
    s.x.iter()
        .chain(&s.y)
        .chain(&s.potential)
        .map(|v| v.to_bits())
        .collect()
}

/// Every particle of `pos` moved by a small swirl about the centre (a rotation by `angle`),
/// as a step of the dynamics moves them all a little.
fn rotated(pos: &Positions, angle: f64) -> Positions {
    let (sin, cos) = angle.sin_cos();
    let mut moved = pos.clone();
    for i in 0..pos.len() {
        moved.x[i] = cos * pos.x[i] - sin * pos.y[i];
        moved.y[i] = sin * pos.x[i] + cos * pos.y[i];
    }
    moved
}

#[test]
fn a_tree_refitted_where_it_was_built_gives_the_built_trees_sums_to_the_bit() {
    let pos = uniform_disk(5000, 3);
    let (params, kernel) = (TreeParams::default(), Kernel::best());
    let mut kept = KeptTree::default();
    let first = tree::sums_keeping(&mut kept, &pos, params, kernel, true);
    let again = tree::sums_keeping(&mut kept, &pos, params, kernel, true);
    assert_eq!((kept.builds(), kept.refits()), (1, 1));
    let built = bits(&tree::sums(&pos, params, kernel, true));
    assert_eq!(bits(&first), built);
    assert_eq!(bits(&again), built);
}

#[test]
fn a_refitted_tree_is_as_accurate_as_one_built_at_the_new_positions() {
    let n = 20_000;
    let pos = uniform_disk(n, 4);
    let (params, kernel) = (TreeParams::default(), Kernel::best());
    let mut kept = KeptTree::default();
    tree::sums_keeping(&mut kept, &pos, params, kernel, false);
    // A leaf of 128 of 20 000 particles spans about a tenth of the disk's radius; a
    // rotation by 0.004 moves the particles by up to 0.004, well within the margin.
    let moved = rotated(&pos, 0.004);
    let refitted = tree::sums_keeping(&mut kept, &moved, params, kernel, false);
    assert_eq!((kept.builds(), kept.refits()), (1, 1));
    let built = tree::sums(&moved, params, kernel, false);
    assert_ne!(
        bits(&refitted),
        bits(&built),
        "the kept structure was not used"
    );
    let targets = sample_targets(n, 2000);
    let reference = tree::direct_sums_for(&moved, &targets, kernel);
    let (refitted_error, built_error) = (
        tree::rms_force_error(&refitted, &targets, &reference),
        tree::rms_force_error(&built, &targets, &reference),
    );
    assert!(
        refitted_error < 1e-6 && refitted_error < 1.5 * built_error,
        "refitted {refitted_error:e} against built {built_error:e}"
    );
}

#[test]
fn a_particle_leaving_its_leaf_has_the_tree_built_anew() {
    let pos = uniform_disk(5000, 5);
    let (params, kernel) = (TreeParams::default(), Kernel::best());
    let mut kept = KeptTree::default();
    tree::sums_keeping(&mut kept, &pos, params, kernel, false);
    // One particle moved across the disk lies far outside its leaf's cell and margin.
    let mut moved = pos.clone();
    (moved.x[17], moved.y[17]) = (-pos.x[17], -pos.y[17]);
    assert!(
        pos.x[17].hypot(pos.y[17]) > 0.2,
        "the particle hardly moves"
    );
    let after = tree::sums_keeping(&mut kept, &moved, params, kernel, false);
    assert_eq!((kept.builds(), kept.refits()), (2, 0));
    assert_eq!(
        bits(&after),
        bits(&tree::sums(&moved, params, kernel, false))
    );
    // So does a change of the leaf size, and of the number of particles.
    let smaller = TreeParams {
        leaf_size: 32,
        ..params
    };
    tree::sums_keeping(&mut kept, &moved, smaller, kernel, false);
    let fewer = uniform_disk(4000, 5);
    let after = tree::sums_keeping(&mut kept, &fewer, smaller, kernel, false);
    assert_eq!((kept.builds(), kept.refits()), (4, 0));
    assert_eq!(
        bits(&after),
        bits(&tree::sums(&fewer, smaller, kernel, false))
    );
}

#[test]
fn the_kept_tree_gives_the_same_bits_on_one_thread_and_on_two() {
    let pos = uniform_disk(20_000, 6);
    let moved = rotated(&pos, 0.002);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        pool.install(|| {
            let (params, kernel) = (TreeParams::default(), Kernel::best());
            let mut kept = KeptTree::default();
            tree::sums_keeping(&mut kept, &pos, params, kernel, true);
            let refitted = tree::sums_keeping(&mut kept, &moved, params, kernel, true);
            assert_eq!(kept.refits(), 1);
            bits(&refitted)
        })
    };
    assert_eq!(run(1), run(2));
}
