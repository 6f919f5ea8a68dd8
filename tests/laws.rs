//! The class of models: every interaction law, field and species table against the direct sum,
//! its derivatives and the closed forms of potential theory; the new scenes, `--compare` over a
//! law's parameter and the scene keys' errors through the binary; the laws in space (`space`).

mod octree;
mod space;

use crate::common::{assert_verifies, confine, confine_ok, read_recording, scratch, text, DISK};
use confine::bench::{energy_error, rms_pair_force_error, sample_targets, uniform_disk};
use confine::output::paths;
use confine::physics::energy::{energy_rose, reference_energy_and_forces, Energy};
use confine::physics::geometry::{BoundaryQuery, Contour, Domain, Role, ON_WALL_TOLERANCE};
use confine::physics::initial::Region;
use confine::physics::integrator::Method;
use confine::physics::interaction::{
    Drive, Field, Interaction, Law, Oscillation, PairTerm, Well, COULOMB,
};
use confine::physics::observer::{Frame, Observer, ObserverError};
use confine::physics::pairs::tree::TreeParams;
use confine::physics::pairs::{cells, KernelChoice, Summation};
use confine::physics::{simulation, Initial, Positions, RunParams, Setup, Vec2};

const N: usize = 20_000;

/// The long-range laws the fast summation serves, with parameters that make them differ.
fn long_range_laws() -> Vec<Law> {
    vec![
        Law::Riesz { s: 0.5 },
        Law::Riesz { s: 1.5 },
        Law::Log,
        Law::Yukawa { length: 0.2 },
        // Not the scene's a = 2: the uniform disk is the equilibrium of |x|²/2 − log|x|, where
        // the forces nearly cancel and a relative error says little.
        Law::AttractRepel { a: 3.0, b: 0.0 },
    ]
}

/// Half the particles on the unit circle, the rest just inside it: the hardest case for a
/// tree, whose clusters are then thin and crowded.
fn crowding_the_wall(n: usize) -> Positions {
    let points: Vec<Vec2> = (0..n)
        .map(|k| {
            let angle = k as f64 * 2.399_963_229_728_653;
            let r = if k % 2 == 0 {
                1.0
            } else {
                1.0 - 0.01 * ((k as f64 * 0.618_033_988_749_895) % 1.0)
            };
            Vec2::new(r * angle.cos(), r * angle.sin())
        })
        .collect();
    Positions::new(&points)
}

/// rms-normalised force error and relative energy error of `summation` against the direct sum,
/// the forces on sampled targets; the energy error as the energy alarm measures it.
fn errors(energy: &Energy, summation: Summation, pos: &Positions) -> (f64, f64) {
    let fast = Energy {
        summation,
        ..energy.clone()
    };
    let mut f = Positions::zeros(pos.len());
    let fast_energy = fast
        .evaluate_full(KernelChoice::Best, 0.0, pos, &mut f)
        .energy;
    let targets = sample_targets(pos.len(), 1000);
    (
        rms_pair_force_error(&fast, pos, &targets, &f),
        energy_error(&fast, fast_energy, pos),
    )
}

fn single(law: Law) -> Energy {
    Energy {
        interaction: Interaction::single(law),
        ..Default::default()
    }
}

/// The stated bound: the interpolation treecode at its defaults keeps the rms force error
/// below 1e-5 and the energy error below the bound the energy alarm allows for.
#[test]
fn interpolation_treecode_matches_the_direct_sum_for_every_long_range_law() {
    let bound = Energy::<2> {
        summation: Summation::Tree(TreeParams::interpolation()),
        interaction: Interaction::single(Law::Log),
        ..Default::default()
    }
    .rise_tolerance();
    for (name, pos) in [
        ("uniform disk", uniform_disk(N, 5)),
        ("crowding the wall", crowding_the_wall(N)),
    ] {
        for law in long_range_laws() {
            let (force, energy) = errors(
                &single(law),
                Summation::Tree(TreeParams::interpolation()),
                &pos,
            );
            eprintln!(
                "{name}, {}: rms force error {force:.1e}, energy error {energy:.1e}",
                law.formula()
            );
            assert!(force < 1e-5, "{name}, {law:?}: rms force error {force:.1e}");
            assert!(energy < bound, "{name}, {law:?}: energy error {energy:.1e}");
        }
    }
}

#[test]
fn raising_the_interpolation_degree_converges_to_the_direct_sum() {
    let pos = uniform_disk(N, 6);
    for law in [Law::Riesz { s: 0.5 }, Law::Log, Law::Yukawa { length: 0.2 }] {
        let energy = single(law);
        let by_degree: Vec<f64> = [2, 4, 6, 8]
            .iter()
            .map(|&degree| {
                errors(
                    &energy,
                    Summation::Tree(TreeParams {
                        degree,
                        ..TreeParams::interpolation()
                    }),
                    &pos,
                )
                .0
            })
            .collect();
        eprintln!(
            "{}: rms force errors at degree 2, 4, 6, 8: {by_degree:?}",
            law.formula()
        );
        // Each two degrees gain at least a factor 5, down to round-off.
        for pair in by_degree.windows(2) {
            assert!(
                pair[1] < 0.2 * pair[0] || pair[1] < 1e-13,
                "{law:?}: {by_degree:?}"
            );
        }
        // θ = 0 opens every cluster: the direct sum to round-off.
        let (force, energy_error) = errors(
            &energy,
            Summation::Tree(TreeParams {
                theta: 0.0,
                ..TreeParams::interpolation()
            }),
            &pos,
        );
        assert!(
            force < 1e-13 && energy_error < 1e-12,
            "{law:?}: {force:.1e}, {energy_error:.1e}"
        );
    }
}

/// A table of three species with different laws and strengths (one of them the Gaussian core,
/// finite where a target meets itself), by the treecode, against the direct sum; and both fast
/// summations give bit-identical results on one and two threads.
#[test]
fn fast_summations_of_species_tables_match_the_direct_sum_on_any_thread_count() {
    let n = N;
    let pos = uniform_disk(n, 7);
    let term = |law, strength| PairTerm { law, strength };
    let table = Interaction::species(
        vec![n / 2, n / 4, n - n / 2 - n / 4],
        vec![
            vec![term(COULOMB, 1.0), term(COULOMB, 3.0), term(Law::Log, 0.5)],
            vec![
                term(COULOMB, 3.0),
                term(Law::Riesz { s: 0.5 }, 1.0),
                term(COULOMB, 0.0),
            ],
            vec![
                term(Law::Log, 0.5),
                term(COULOMB, 0.0),
                // Finite at r = 0: each target's own pair must not count.
                term(
                    Law::Gaussian {
                        strength: 1.0,
                        width: 0.05,
                    },
                    2.0,
                ),
            ],
        ],
    )
    .unwrap();
    let energy = Energy {
        interaction: table,
        ..Default::default()
    };
    let (force, energy_error) = errors(&energy, Summation::Tree(TreeParams::interpolation()), &pos);
    eprintln!("three species: rms force error {force:.1e}, energy error {energy_error:.1e}");
    assert!(force < 1e-5 && energy_error < 1e-6);
    let gaussian = single(Law::Gaussian {
        strength: 1.0,
        width: 0.01,
    });
    for (name, energy) in [
        (
            "species by the treecode",
            Energy {
                summation: Summation::Tree(TreeParams::interpolation()),
                ..energy
            },
        ),
        (
            "gaussian by cells",
            Energy {
                summation: Summation::Cells,
                ..gaussian
            },
        ),
    ] {
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    let mut f = Positions::zeros(n);
                    let e = energy.evaluate_full(KernelChoice::Best, 0.0, &pos, &mut f);
                    (e.energy.to_bits(), f)
                })
        };
        assert!(run(1) == run(2), "{name}");
    }
}

/// The cell list drops only pairs beyond r_c = σ √(2 ln 10¹⁶), whose terms lie at round-off:
/// it agrees with the direct sum to round-off at every width, from cells far smaller than the
/// disk to one cell.
#[test]
fn cell_list_of_the_gaussian_core_agrees_with_the_direct_sum_to_round_off() {
    let pos = uniform_disk(N, 8);
    for width in [0.002, 0.01, 0.05, 0.5] {
        let law = Law::Gaussian {
            strength: 2.0,
            width,
        };
        let (force, energy) = errors(&single(law), Summation::Cells, &pos);
        eprintln!(
            "σ = {width}: cut-off {:.3}, rms force error {force:.1e}, energy error {energy:.1e}",
            cells::cutoff(&law).unwrap()
        );
        assert!(
            force < 1e-13 && energy < 1e-13,
            "σ = {width}: {force:.1e} {energy:.1e}"
        );
    }
}

/// Central differences of E against F for every law, both fields and a species table, for a
/// state with particles within 1e-9 of the wall and a pair 1e-4 apart.
#[test]
fn forces_are_minus_the_gradient_of_the_energy_near_walls_and_for_close_pairs() {
    let n = 60;
    let mut points: Vec<Vec2> = uniform_disk(n, 9).iter().map(|p| 0.9 * p).collect();
    for (k, p) in points.iter_mut().take(10).enumerate() {
        let angle = k as f64 * 0.7;
        *p = (1.0 - 1e-9) * Vec2::new(angle.cos(), angle.sin());
    }
    points[11] = points[10] + Vec2::new(6e-5, -8e-5);
    let pos = Positions::new(&points);
    let domain = disk(1.0);
    assert!(pos.iter().all(|p| domain.signed_distance(p) < 0.0));
    let fields = vec![
        Field::Drive(Drive {
            force: Vec2::new(0.01, -0.02),
            oscillation: Some(Oscillation {
                amplitude: Vec2::new(0.03, 0.01),
                angular_frequency: 2.0,
                phase: 0.5,
            }),
            weight: 1.0,
        }),
        Field::Well(Well {
            stiffness: 3.0,
            centre: Vec2::new(0.2, 0.1),
            weight: 1.0 / n as f64,
        }),
    ];
    let term = |law, strength| PairTerm { law, strength };
    let mut energies: Vec<(String, Energy)> = [
        COULOMB,
        Law::Riesz { s: 0.5 },
        Law::Riesz { s: 2.0 },
        Law::Log,
        Law::Yukawa { length: 0.3 },
        Law::Gaussian {
            strength: 1.0,
            width: 0.1,
        },
        Law::AttractRepel { a: 2.0, b: 0.0 },
        Law::AttractRepel { a: 1.5, b: -0.5 },
    ]
    .into_iter()
    .map(|law| (law.formula(), single(law)))
    .collect();
    energies.push((
        "two species".to_string(),
        Energy {
            interaction: Interaction::species(
                vec![20, n - 20],
                vec![
                    vec![term(COULOMB, 1.0), term(Law::Log, 4.0)],
                    vec![term(Law::Log, 4.0), term(Law::Riesz { s: 0.5 }, 0.5)],
                ],
            )
            .unwrap(),
            ..Default::default()
        },
    ));
    let t = 0.3;
    for (name, mut energy) in energies {
        energy.fields = fields.clone();
        let mut f = Positions::zeros(n);
        energy.evaluate(t, &pos, &mut f, false);
        let (_, reference) = reference_energy_and_forces(&energy, t, &pos);
        for i in [0, 5, 10, 11, 30] {
            assert!((f.get(i) - reference[i]).norm() <= 1e-11 * reference[i].norm().max(1e-6));
            // A step of 1e-3 of the distance to the nearest other particle: the central
            // difference's error is then about 1e-6 relative, and the round-off of E, which
            // the close pair makes large for the singular laws, stays below that.
            let nearest = (0..n)
                .filter(|&j| j != i)
                .map(|j| (pos.get(i) - pos.get(j)).norm())
                .fold(f64::INFINITY, f64::min);
            let h = 1e-3 * nearest;
            for axis in 0..2 {
                let mut e = Vec2::zeros();
                e[axis] = h;
                let (mut plus, mut minus) = (pos.clone(), pos.clone());
                plus.set(i, pos.get(i) + e);
                minus.set(i, pos.get(i) - e);
                let derivative = (energy.energy(t, &plus) - energy.energy(t, &minus)) / (2.0 * h);
                let fi = f.get(i)[axis];
                assert!(
                    (fi + derivative).abs() <= 1e-4 * fi.abs().max(1.0),
                    "{name}: particle {i} axis {axis}: F = {fi:e}, −∂E = {:e}",
                    -derivative
                );
            }
        }
    }
}

/// The circular law: a log gas in the well (k/2)|x|² with the mean-field weight 1/n fills the
/// disk of radius 1/√k uniformly, with density k/π, when the walls are far (here a wall of
/// radius 3). The measured radial distribution deviates from k r² by at most 0.006 at
/// n = 2000 (0.009 at 1000, 0.037 at 500: about n^(−1)); the tolerance 0.02 allows for the
/// random start.
#[test]
fn a_log_gas_in_a_quadratic_well_fills_a_disk_uniformly() {
    let k = 1.0;
    let result = Equilibrium::of(Law::Log, 3.0, Some(k), 2000, 20.0, 20.0).run();
    let radius = 1.0 / k.sqrt();
    for r in [0.2, 0.4, 0.6, 0.8, 0.9] {
        let (measured, expected) = (result.radial_fraction(r), k * r * r);
        assert!(
            (measured - expected).abs() < 0.02,
            "F({r}) = {measured}, expected {expected}"
        );
    }
    let outermost = result.outermost();
    assert!(
        (outermost - radius).abs() < 0.03 && result.on_wall == 0,
        "outermost particle at {outermost}, {} on the wall",
        result.on_wall
    );
}

/// Confined by a disk of radius a < 1/√k, the log gas keeps the density k/π inside, so the
/// mass k a² fits inside and the rest, 1 − k a², ends on the wall. At a = 0.7 that is 0.51; the
/// measured fraction is 0.5255 at n = 2000 and 0.54 at 500 (a boundary layer of one spacing,
/// about n^(−1/2)); the tolerance 0.03.
#[test]
fn a_log_gas_confined_by_a_smaller_disk_puts_what_does_not_fit_on_the_wall() {
    let (k, a) = (1.0, 0.7);
    let result = Equilibrium::of(Law::Log, a, Some(k), 2000, 20.0, 20.0).run();
    let on_wall = result.on_wall as f64 / 2000.0;
    assert!(
        (on_wall - (1.0 - k * a * a)).abs() < 0.03,
        "on the wall: {on_wall}"
    );
    for r in [0.2, 0.4, 0.6] {
        let (measured, expected) = (result.radial_fraction(r), k * r * r);
        assert!(
            (measured - expected).abs() < 0.02,
            "F({r}) = {measured}, expected {expected}"
        );
    }
}

fn disk(radius: f64) -> Domain {
    Domain::new(vec![(Contour::circle(Vec2::zeros(), radius), Role::Outer)]).unwrap()
}

/// A gas relaxed to equilibrium by the projected Euler scheme: n particles of one law in a
/// disk, optionally in the well (k/2)|x|² with the mean-field weight 1/n, from a uniform start
/// in the disk of radius min(wall, 1), run to the time `time_per_particle` · n (the pair forces
/// scale like 1/n, so relaxing takes a time proportional to n).
struct Equilibrium {
    setup: Setup,
}

/// The final positions of an equilibrium run.
struct Relaxed {
    radii: Vec<f64>,
    on_wall: usize,
}

impl Equilibrium {
    fn of(
        law: Law,
        wall: f64,
        well: Option<f64>,
        n: usize,
        dt: f64,
        time_per_particle: f64,
    ) -> Self {
        let fields = well
            .map(|stiffness| {
                Field::Well(Well {
                    stiffness,
                    centre: Vec2::zeros(),
                    weight: 1.0 / n as f64,
                })
            })
            .into_iter()
            .collect();
        let setup = Setup {
            domain: disk(wall),
            energy: Energy {
                interaction: Interaction::single(law),
                fields,
                ..Default::default()
            },
            run: RunParams {
                n,
                dt,
                t_end: time_per_particle * n as f64,
                seed: 3,
                log_every: u64::MAX,
                method: Method::ProjectedEuler,
                max_steps: confine::physics::DEFAULT_MAX_STEPS,
            },
            initial: Initial::Uniform {
                region: Region::Disk {
                    center: Vec2::zeros(),
                    radius: wall.min(1.0) * 0.99,
                },
                separation: 0.3 / (n as f64).sqrt(),
                max_attempts: 1_000_000_000,
            },
            noise: confine::physics::noise::Noise::off(),
        };
        Equilibrium { setup }
    }

    fn run(&self) -> Relaxed {
        struct Last(Vec<Vec2>);
        impl Observer for &mut Last {
            fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
                if frame.positions.is_some() {
                    self.0 = frame.current.iter().collect();
                }
                Ok(())
            }
        }
        let mut last = Last(Vec::new());
        simulation::run(&self.setup, &mut last).unwrap();
        let domain = &self.setup.domain;
        let on_wall = last
            .0
            .iter()
            .filter(|p| domain.signed_distance(**p) > -ON_WALL_TOLERANCE)
            .count();
        let mut radii: Vec<f64> = last.0.iter().map(|p| p.norm()).collect();
        radii.sort_by(f64::total_cmp);
        assert_eq!(radii.len(), self.setup.run.n);
        Relaxed { radii, on_wall }
    }
}

impl Relaxed {
    /// The fraction of the particles within distance r of the centre.
    fn radial_fraction(&self, r: f64) -> f64 {
        self.radii.partition_point(|&x| x < r) as f64 / self.radii.len() as f64
    }

    fn outermost(&self) -> f64 {
        *self.radii.last().unwrap()
    }
}

/// The Riesz s equilibrium on the unit disk for 0 < s < 2 has the density
/// ∝ (1 − r²)^((s−2)/2), so the mass within r is F(r) = 1 − (1 − r²)^(s/2). Measured at
/// n = 2000, the deviation for r ≤ 0.9 is at most 0.004 for s = 1/2 (0.006 at n = 1000, 0.08
/// at n = 500, whose boundary layer of one spacing holds a larger share) and 0.018 for s = 1,
/// which relaxes slowest (F(0.8) = 0.364 at n = 1000, 0.382 at 2000, closed form 0.400): the
/// tolerance 0.03. The two closed forms differ by 0.175 at r = 0.8, far beyond it.
#[test]
fn riesz_equilibria_on_the_unit_disk_follow_the_closed_form_for_two_exponents() {
    let closed_form = |s: f64, r: f64| 1.0 - (1.0 - r * r).powf(s / 2.0);
    let rs = [0.2, 0.4, 0.6, 0.8, 0.9];
    let mut measured = Vec::new();
    for (s, dt, time_per_particle) in [(0.5, 10.0, 20.0), (1.0, 2.0, 10.0)] {
        let result =
            Equilibrium::of(Law::Riesz { s }, 1.0, None, 2000, dt, time_per_particle).run();
        let fractions: Vec<f64> = rs.iter().map(|&r| result.radial_fraction(r)).collect();
        eprintln!("s = {s}: F at {rs:?} = {fractions:.4?}");
        for (&r, &f) in rs.iter().zip(&fractions) {
            let expected = closed_form(s, r);
            assert!(
                (f - expected).abs() < 0.03,
                "s = {s}: F({r}) = {f}, expected {expected}"
            );
        }
        measured.push(fractions);
    }
    // The radial distributions tell the exponents apart.
    assert!(measured[1][3] - measured[0][3] > 0.1, "{measured:?}");
}

/// The fields' work: with the drive f(t) = f₁ sin(ωt) the energy E(t, X) rises in some steps by
/// far more than the alarm's tolerance, and the alarm, which compares against the work the
/// field can do in a step, never fires; without that allowance it would.
#[test]
fn an_oscillating_drive_raises_the_energy_without_raising_the_alarm() {
    let n = 40;
    let mut setup = Equilibrium::of(COULOMB, 1.0, None, n, 0.05, 1.0).setup;
    setup.run.method = Method::Rk4Projection;
    setup.run.log_every = 1;
    setup.energy.fields = vec![Field::Drive(Drive {
        force: Vec2::zeros(),
        oscillation: Some(Oscillation {
            amplitude: Vec2::new(0.05, 0.02),
            angular_frequency: 0.5,
            phase: 0.0,
        }),
        weight: 1.0,
    })];
    let tolerance = setup.energy.rise_tolerance();
    struct Watch {
        rises: Vec<(f64, f64)>,
        alarms: usize,
    }
    impl Observer for &mut Watch {
        fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
            if let Some(change) = frame.energy_change {
                self.rises.push((frame.energy - change, frame.energy));
            }
            self.alarms += usize::from(frame.energy_rose);
            Ok(())
        }
    }
    let mut watch = Watch {
        rises: Vec::new(),
        alarms: 0,
    };
    simulation::run(&setup, &mut watch).unwrap();
    let genuine = watch
        .rises
        .iter()
        .filter(|&&(before, after)| energy_rose(before, after, tolerance))
        .count();
    assert!(
        genuine > watch.rises.len() / 10,
        "{genuine} of {} steps raise E beyond the tolerance",
        watch.rises.len()
    );
    assert_eq!(watch.alarms, 0, "the alarm fired on the field's work");
}

/// Short runs of the scenes of the model class: each verifies and stays in Ω (checked by the
/// cli tests for every scene); the species scene logs one class per species and a legend
/// naming them, and `--n` rescales its species in proportion.
#[test]
fn the_species_scene_logs_a_class_and_a_legend_entry_per_species() {
    let dir = scratch("species-scene");
    let file = dir.join("species.rrd");
    confine_ok(
        &[
            "--scene",
            "species-horseshoe",
            "--n",
            "101",
            "--t-end",
            "5",
            "--quiet",
            "--save",
            file.to_str().unwrap(),
        ],
        &dir,
    );
    assert_verifies(&file);
    let recording = read_recording(&file);
    let classes: Vec<u64> = recording["static"][format!("/{}", paths::PARTICLES)]
        ["Points2D:class_ids"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_u64().unwrap())
        .collect();
    // 450 and 450 scaled to 101: 51 and 50, the left-over particle to the first.
    assert_eq!(classes.len(), 101);
    let first = classes[0];
    assert_eq!(classes.iter().filter(|&&c| c == first).count(), 51);
    assert!(classes[..51].iter().all(|&c| c == first));
    assert!(classes[51..].iter().all(|&c| c == first + 1));
    let legend =
        recording["static"][format!("/{}", paths::WORLD)]["AnnotationContext:context"].to_string();
    assert!(
        legend.contains("upper") && legend.contains("lower"),
        "{legend}"
    );
    let too_few = confine(&["--scene", "species-horseshoe", "--n", "1"], &dir);
    assert!(!too_few.status.success());
    assert!(
        text(&too_few).contains("fewer than the 2 species"),
        "{}",
        text(&too_few)
    );
}

/// `--compare s=0.5,1,1.5`: one energy curve per exponent in one recording, each run with its
/// own law; the energies differ, and at t = 0 they are the closed sums of |x|^(−s) of the same
/// start. A parameter the scene's laws do not have is an error naming it.
#[test]
fn compare_over_the_riesz_exponent_gives_one_energy_curve_per_value() {
    let dir = scratch("compare-s");
    let file = dir.join("s.rrd");
    let out = confine_ok(
        &[
            "--scene",
            "circle-case1",
            "--n",
            "100",
            "--t-end",
            "5",
            "--compare",
            "s=0.5,1,1.5",
            "--save",
            file.to_str().unwrap(),
        ],
        &dir,
    );
    assert_verifies(&file);
    let initial: Vec<f64> = ["s=0.5", "s=1", "s=1.5"]
        .iter()
        .map(|label| {
            let line = out
                .lines()
                .find(|l| l.contains(&format!(" {label}:")))
                .unwrap_or_else(|| panic!("no line for {label}: {out}"));
            let from = line.split("(from ").nth(1).unwrap();
            from.split(' ').next().unwrap().parse().unwrap()
        })
        .collect();
    // On the same start, |x|^(−s) grows with s wherever |x| < 1, which is every pair here but
    // few: the mean energies are ordered.
    assert!(
        initial[0] < initial[1] && initial[1] < initial[2],
        "{initial:?}"
    );
    let recording = read_recording(&file);
    let series = recording["series"].as_object().unwrap();
    for label in ["s_0.5", "s_1", "s_1.5"] {
        assert!(
            series.keys().any(|k| k.ends_with(&format!("/{label}"))),
            "no energy curve for {label}: {:?}",
            series.keys().collect::<Vec<_>>()
        );
    }
    let wrong = confine(
        &[
            "--scene",
            "circle-case1",
            "--compare",
            "lambda=0.1,0.2",
            "--n",
            "50",
        ],
        &dir,
    );
    assert!(!wrong.status.success());
    assert!(
        text(&wrong).contains("lambda") && text(&wrong).contains("no interaction law"),
        "{}",
        text(&wrong)
    );
}

/// Bad parameters of the model are errors naming the key, through the binary.
#[test]
fn bad_model_parameters_are_errors_naming_the_key() {
    let dir = scratch("bad-model");
    let two_species = |interaction: &str, counts: (usize, usize), n: Option<usize>| {
        let head = DISK.split("[[boundary]]").next().unwrap().replace(
            "n = 20\n",
            &n.map(|n| format!("n = {n}\n")).unwrap_or_default(),
        );
        format!(
            "{head}{interaction}\n[[boundary]]\nshape = \"circle\"\ncenter = [0.0, 0.0]\nradius = 1.0\n\
             [[species]]\nname = \"a\"\ncount = {}\ninitial = {{ kind = \"uniform\", region = {{ shape = \"disk\", center = [0.0, 0.0], radius = 0.9 }}, separation = 0.01 }}\n\
             [[species]]\nname = \"b\"\ncount = {}\ninitial = {{ kind = \"uniform\", region = {{ shape = \"disk\", center = [0.0, 0.0], radius = 0.9 }}, separation = 0.01 }}\n",
            counts.0, counts.1
        )
    };
    let one_law =
        |interaction: &str| DISK.replace("[[boundary]]", &format!("{interaction}\n[[boundary]]"));
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "s = 0",
            one_law("[interaction]\nlaw = \"riesz\"\ns = 0.0"),
            "interaction.s",
        ),
        (
            "s < 0",
            one_law("[interaction]\nlaw = \"riesz\"\ns = -1.0"),
            "interaction.s",
        ),
        (
            "a = b",
            one_law("[interaction]\nlaw = \"attract-repel\"\na = 1.0\nb = 1.0"),
            "interaction.a",
        ),
        (
            "σ = 0",
            one_law("[interaction]\nlaw = \"gaussian\"\nsigma = 0.0"),
            "interaction.sigma",
        ),
        (
            "λ < 0",
            one_law("[interaction]\nlaw = \"yukawa\"\nlambda = -0.5"),
            "interaction.lambda",
        ),
        (
            "a strength matrix that is not symmetric",
            two_species(
                "[interaction]\nstrength = [[1.0, 2.0], [3.0, 1.0]]",
                (10, 10),
                None,
            ),
            "interaction.strength",
        ),
        (
            "a strength matrix that is not square",
            two_species(
                "[interaction]\nstrength = [[1.0, 2.0], [2.0]]",
                (10, 10),
                None,
            ),
            "interaction.strength",
        ),
        (
            "a strength matrix of the wrong size",
            two_species("[interaction]\nstrength = [[1.0]]", (10, 10), None),
            "interaction.strength",
        ),
        (
            "counts that do not add up to run.n",
            two_species("", (10, 10), Some(25)),
            "run.n",
        ),
        (
            "a species without particles",
            two_species("", (10, 0), None),
            "species #2.count",
        ),
        (
            "an interpolation degree of 0",
            one_law("[interaction]\nlaw = \"log\"")
                .replace("t_end = 2.0", "t_end = 2.0\ndegree = 0"),
            "degree",
        ),
        (
            "an interpolation degree for the paper's law",
            DISK.replace("t_end = 2.0", "t_end = 2.0\ndegree = 4"),
            "degree",
        ),
        (
            "a Gaussian width whose square underflows",
            one_law("[interaction]\nlaw = \"gaussian\"\nsigma = 1e-300"),
            "interaction.sigma",
        ),
        (
            "an oscillating drive sampled less than twice per period",
            one_law("[drive]\nforce = [0.0, 0.0]\namplitude = [0.1, 0.0]\nangular_frequency = 7.0"),
            "drive.angular_frequency",
        ),
        (
            "a law that overflows at the start",
            one_law("[interaction]\nlaw = \"riesz\"\ns = 1e300"),
            "the energy of the initial state is inf",
        ),
        (
            "an infinite exponent",
            one_law("[interaction]\nlaw = \"riesz\"\ns = inf"),
            "must be a finite number",
        ),
        (
            "a subnormal exponent",
            one_law("[interaction]\nlaw = \"riesz\"\ns = 1e-310"),
            "interaction.s",
        ),
        (
            "two laws for one pair of species",
            two_species(
                "[interaction]\n[[interaction.pair]]\nspecies = [\"a\", \"b\"]\nlaw = \"log\"\n\
                 [[interaction.pair]]\nspecies = [\"b\", \"a\"]\nlaw = \"gaussian\"\nsigma = 0.1",
                (10, 10),
                None,
            ),
            "interaction.pair #2.species",
        ),
        (
            "a strength of NaN",
            two_species("[interaction]\nstrength = [[nan, 1.0], [1.0, 1.0]]", (10, 10), None),
            "must be finite",
        ),
        (
            "an attraction whose force is unbounded",
            two_species(
                "[interaction]\nlaw = \"attract-repel\"\na = 2.0\nb = 0.5\nstrength = [[-1.0, 1.0], [1.0, 1.0]]",
                (10, 10),
                None,
            ),
            "interaction.strength",
        ),
        (
            "a third coordinate of the well's centre",
            one_law("[well]\nstiffness = 1.0\ncenter = [0.5, 0.0, 7.0]"),
            "invalid length 3, expected 2",
        ),
        (
            "a fourth colour channel",
            two_species("", (10, 10), None).replacen(
                "count = 10",
                "count = 10\ncolour = [1, 2, 3, 4]",
                1,
            ),
            "invalid length 4, expected 3",
        ),
        (
            "an interpolation degree for the direct sum",
            one_law("[interaction]\nlaw = \"log\"")
                .replace("t_end = 2.0", "t_end = 2.0\nforces = \"direct\"\ndegree = 8"),
            "degree",
        ),
        (
            "a species whose region misses the domain",
            {
                let scene = two_species("", (10, 10), None);
                let last = scene.rfind("center = [0.0, 0.0], radius = 0.9").unwrap();
                format!("{}center = [5.0, 0.0]{}", &scene[..last], &scene[last + "center = [0.0, 0.0]".len()..])
            },
            "species #2: could place only 0",
        ),
        (
            "a parameter the law does not have",
            one_law("[interaction]\nlaw = \"log\"\ns = 1.5"),
            "interaction.s",
        ),
    ];
    for (what, scene, key) in cases {
        let path = dir.join("bad.toml");
        std::fs::write(&path, &scene).unwrap();
        let output = confine(&["--scene", path.to_str().unwrap(), "--quiet"], &dir);
        let message = text(&output);
        assert_eq!(output.status.code(), Some(1), "{what}: {message}\n{scene}");
        assert!(
            message.contains(key) && !message.contains("panicked"),
            "{what}: the error does not name {key}: {message}"
        );
    }
    assert!(std::fs::read_dir(&dir).unwrap().all(|e| {
        let name = e.unwrap().file_name();
        !name.to_string_lossy().ends_with(".rrd")
    }));
}

/// The cells of one Markdown table row, `\|` inside a cell kept.
fn cells_of(row: &str) -> Vec<String> {
    row.trim()
        .trim_matches('|')
        .split(" | ")
        .map(|cell| cell.trim().to_string())
        .collect()
}

/// The rows of the Markdown table whose header starts with `header`.
fn table_rows(out: &str, header: &str) -> Vec<Vec<String>> {
    let mut lines = out.lines().skip_while(|l| !l.starts_with(header));
    assert!(lines.next().is_some(), "no table {header:?} in:\n{out}");
    lines
        .skip(1)
        .take_while(|l| l.starts_with('|'))
        .map(cells_of)
        .collect()
}

/// A number of a table cell such as `4.26 G`, `1.2e-7` or `0.52`.
fn number(cell: &str) -> f64 {
    cell.split(' ')
        .next()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{cell:?} is not a number"))
}

/// `confine bench` with the law and fast-summation tables: a row for every law and method,
/// every direct sum within round-off of the naive loop, every fast summation within its bound,
/// and the paper's law at rate 1 of itself. Sizes it cannot measure are refused.
#[test]
fn bench_reports_every_law_and_every_fast_summation() {
    let dir = scratch("bench-laws");
    let out = confine_ok(
        &[
            "bench",
            "--sizes",
            "300",
            "--seconds",
            "0.02",
            "--tree-sizes",
            "--octree-sizes",
            "--law-sizes",
            "500",
            "--fast-sizes",
            "4000",
        ],
        &dir,
    );
    let laws = confine::bench::benchmark_laws();
    let law_rows = table_rows(&out, "| law | method | n | forces");
    for law in &laws {
        let formula = law.formula().replace('|', "\\|");
        let rows: Vec<_> = law_rows.iter().filter(|r| r[0] == formula).collect();
        // In the plane the naive loop, per target and (on AVX-512) each pair once; in space
        // the naive loop and per target.
        let in_space = rows.iter().filter(|r| r[1].starts_with("space: ")).count();
        assert!(rows.len() - in_space >= 2, "{formula}: {rows:?}");
        assert_eq!(in_space, 2, "{formula}: {rows:?}");
        for row in rows {
            assert!(number(&row[3]) > 0.0 && number(&row[5]) > 0.0, "{row:?}");
            assert!(number(&row[8]) < 1e-12, "{formula}: force error {}", row[8]);
            if *law == COULOMB {
                assert_eq!(row[4], "1.00", "{row:?}");
            }
            // The AVX-512 kernels of the counted laws, in the plane and in space, have a
            // roofline for the forces and one with the energy, which bounds their rates; the
            // naive loop and the laws whose loops branch have none.
            let counted = row[1].trim_start_matches("space: ").starts_with("AVX-512")
                && confine::bench::roofline::law_counts(*law).is_some();
            if counted {
                let fractions: Vec<f64> = row[7]
                    .split(", ")
                    .map(|f| number(f.trim_end_matches(" %")))
                    .collect();
                assert_eq!(fractions.len(), 2, "{row:?}");
                assert!(fractions.iter().all(|f| *f > 0.0 && *f <= 100.0), "{row:?}");
            } else {
                assert_eq!(row[7], "–", "{row:?}");
            }
        }
    }
    let fast_rows = table_rows(&out, "| law | summation | n |");
    assert_eq!(fast_rows.len(), laws.len(), "{fast_rows:?}");
    for row in &fast_rows {
        assert_eq!(row[2], "4000");
        assert!(number(&row[5]) < 1e-4, "{row:?}");
        assert!(number(&row[6]) < 1e-6, "{row:?}");
        let expected = if row[0].contains("exp(−\\|x\\|²") {
            "cell list"
        } else {
            "tree"
        };
        assert!(row[1].contains(expected), "{row:?}");
    }
    for bad in [["--law-sizes", "1"], ["--fast-sizes", "2000000"]] {
        let output = confine(&["bench", bad[0], bad[1]], &dir);
        assert_eq!(output.status.code(), Some(1), "{bad:?}: {}", text(&output));
        assert!(text(&output).contains("bench"), "{}", text(&output));
    }
}

/// `--forces cells` sums a short-range law by the cell list to the direct sum's result (the
/// final energies agree to the nine digits printed), and is refused for a long-range law.
#[test]
fn forces_cells_matches_the_direct_sum_and_is_refused_for_long_range_laws() {
    let dir = scratch("forces-cells");
    let scene = dir.join("soft.toml");
    std::fs::write(
        &scene,
        DISK.replace(
            "[[boundary]]",
            "[interaction]\nlaw = \"gaussian\"\nsigma = 0.05\n[[boundary]]",
        )
        .replace("n = 20", "n = 400")
        .replace("separation = 0.05", "separation = 0.02"),
    )
    .unwrap();
    let final_energy = |forces: &str| {
        let out = confine_ok(
            &[
                "--scene",
                scene.to_str().unwrap(),
                "--forces",
                forces,
                "--quiet",
                "--save",
                dir.join(format!("{forces}.rrd")).to_str().unwrap(),
            ],
            &dir,
        );
        out.split("energy E = ")
            .nth(1)
            .and_then(|rest| rest.split(' ').next())
            .map(str::to_string)
            .unwrap_or_else(|| panic!("no energy in {out}"))
    };
    assert_eq!(final_energy("cells"), final_energy("direct"));
    let refused = confine(&["--scene", "circle-case1", "--forces", "cells"], &dir);
    assert_eq!(refused.status.code(), Some(1));
    assert!(text(&refused).contains("cell list"), "{}", text(&refused));
}

/// Two particles may start on one point only where the law between them is bounded: under the
/// Gaussian core the run goes on, under 1/|x| it is refused naming that law. `--n` cannot
/// rescale a species whose positions are listed, and `--compare` refuses a value given twice.
#[test]
fn coincident_starts_depend_on_the_law_and_rescaling_needs_free_counts() {
    let dir = scratch("coincident");
    let scene = |law: &str| {
        DISK.replace("n = 20", "n = 3")
            .replace(
                "[[boundary]]",
                &format!("[interaction]\nlaw = \"{law}\"\nsigma = 0.1\n[[boundary]]"),
            )
            .replace(
                "kind = \"uniform\"\nregion = { shape = \"disk\", center = [0.0, 0.0], radius = 1.0 }\nseparation = 0.05",
                "kind = \"points\"\npositions = [[0.1, 0.2], [0.1, 0.2], [0.5, 0.0]]",
            )
    };
    let path = dir.join("soft.toml");
    std::fs::write(&path, scene("gaussian")).unwrap();
    let out = confine_ok(&["--scene", path.to_str().unwrap(), "--quiet"], &dir);
    assert!(
        out.contains("3 particles") || out.contains("of 3 particles"),
        "{out}"
    );
    std::fs::write(&path, scene("riesz").replace("sigma = 0.1\n", "")).unwrap();
    let refused = confine(&["--scene", path.to_str().unwrap(), "--quiet"], &dir);
    assert_eq!(refused.status.code(), Some(1));
    assert!(
        text(&refused).contains("both at (0.1, 0.2)") && text(&refused).contains("V = 1/|x|"),
        "{}",
        text(&refused)
    );

    let species = DISK.split("[[boundary]]").next().unwrap().replace("n = 20\n", "")
        + "[[boundary]]\nshape = \"circle\"\ncenter = [0.0, 0.0]\nradius = 1.0\n\
           [[species]]\nname = \"fixed\"\ncount = 2\ninitial = { kind = \"points\", positions = [[0.1, 0.0], [0.2, 0.0]] }\n\
           [[species]]\nname = \"free\"\ncount = 10\ninitial = { kind = \"uniform\", region = { shape = \"disk\", center = [0.0, 0.0], radius = 0.9 }, separation = 0.01 }\n";
    std::fs::write(&path, species).unwrap();
    confine_ok(&["--scene", path.to_str().unwrap(), "--quiet"], &dir);
    let rescaled = confine(&["--scene", path.to_str().unwrap(), "--n", "40"], &dir);
    assert_eq!(rescaled.status.code(), Some(1));
    assert!(
        text(&rescaled).contains("species #1 lists its initial positions"),
        "{}",
        text(&rescaled)
    );

    let twice = confine(&["--scene", "circle-case1", "--compare", "s=1,1.0"], &dir);
    assert_eq!(twice.status.code(), Some(1));
    assert!(text(&twice).contains("the same run"), "{}", text(&twice));
}
