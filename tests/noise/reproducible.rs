//! The same seed gives the same run on 1 or 2 threads, a particle's noise does not depend on n,
//! and T → 0 gives the deterministic scheme back.

use super::{after, independent, stochastic, unit_disk};
use confine::physics::integrator::Method;
use confine::physics::observer::{Frame, Observer, ObserverError};
use confine::physics::simulation;
use confine::physics::{Positions, Vec2};
use confine::scene::{catalog, Overrides};

/// The positions at the end of a run of the catalogue's circle case 1 at n = 200.
fn case1_end(overrides: Overrides) -> Positions {
    struct Last(Positions);
    impl Observer for &mut Last {
        fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
            self.0 = frame.current.clone();
            Ok(())
        }
    }
    let scene = catalog::load("circle-case1")
        .unwrap()
        .into_scene(&Overrides {
            n: Some(200),
            t_end: Some(20.0),
            ..overrides
        })
        .unwrap();
    let mut last = Last(Positions::default());
    simulation::run(&scene.setup, &mut last).unwrap();
    last.0
}

fn noisy(temperature: f64, seed: u64, method: &str) -> Overrides {
    Overrides {
        temperature: Some(temperature),
        seed: Some(seed),
        method: Some(stochastic(method)),
        ..Default::default()
    }
}

#[test]
fn a_seed_gives_one_run_on_any_number_of_threads() {
    let on = |threads: usize, overrides: Overrides| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| case1_end(overrides))
    };
    for method in Method::stochastic_names() {
        let one = on(1, noisy(1e-3, 4, method));
        assert_eq!(one, on(2, noisy(1e-3, 4, method)), "{method}");
        assert_ne!(
            one,
            on(2, noisy(1e-3, 5, method)),
            "{method}: the seed changes nothing"
        );
    }
}

#[test]
fn a_particles_noise_does_not_depend_on_how_many_there_are() {
    let domain = unit_disk();
    let path = |n: usize| {
        let start = Positions::new(&vec![Vec2::new(0.2, 0.1); n]);
        let end = after(
            stochastic("em-symmetrized"),
            &domain,
            &independent(Vec::new()),
            &start,
            (0.3, 8),
            0.01,
            200,
        );
        end.get(0)
    };
    let alone = path(2);
    assert_eq!(alone, path(1000));
    assert_ne!(alone, Vec2::new(0.2, 0.1));
}

#[test]
fn without_noise_projected_euler_maruyama_is_the_projected_euler_scheme() {
    // Exactly: T = 0 draws nothing.
    let euler = case1_end(Overrides {
        method: Some(Method::ProjectedEuler),
        seed: Some(4),
        ..Default::default()
    });
    let cold = case1_end(noisy(0.0, 4, "em-projected"));
    assert!(cold == euler, "apart by {}", farthest(&cold, &euler));
    // And as T → 0 the noisy runs approach it like √T over this horizon.
    let distances: Vec<f64> = [1e-6, 1e-8, 1e-10]
        .iter()
        .map(|&t| farthest(&case1_end(noisy(t, 4, "em-projected")), &euler))
        .collect();
    for pair in distances.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((5.0..20.0).contains(&ratio), "{distances:?}");
    }
}

/// The largest distance between a particle in `a` and itself in `b`.
fn farthest(a: &Positions, b: &Positions) -> f64 {
    (0..a.len())
        .map(|i| (a.get(i) - b.get(i)).norm())
        .fold(0.0, f64::max)
}

#[test]
fn the_deterministic_run_is_untouched_by_a_zero_temperature() {
    let paper = case1_end(Overrides::default());
    let zero = case1_end(Overrides {
        temperature: Some(0.0),
        ..Default::default()
    });
    assert!(zero == paper, "apart by {}", farthest(&zero, &paper));
}
