use confine::physics::geometry::BoundaryQuery;
use confine::physics::observer::{Frame, Observer, ObserverError};
use confine::physics::simulation;
use confine::scene::catalog;
use confine::scene::{Overrides, Scene};

/// Checks every step as it happens: positions in Ω̄ and, optionally, the energy not rising.
struct Checker<'a> {
    scene: &'a Scene,
    energies: Vec<f64>,
    frames: usize,
    worst_escape: f64,
}

impl Observer for Checker<'_> {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.energies.push(frame.energy);
        let pos = frame.positions.expect("positions every step");
        self.frames += 1;
        for p in pos.iter() {
            self.worst_escape = self
                .worst_escape
                .max(self.scene.setup.domain.signed_distance(p));
        }
        Ok(())
    }
}

fn scene(name: &str, overrides: Overrides) -> Scene {
    catalog::load(name).unwrap().into_scene(&overrides).unwrap()
}

#[test]
fn no_particle_is_ever_outside_the_domain_in_any_scene() {
    for (name, _) in catalog::BUILTIN {
        // Few particles but the scene's own Δt, long enough for many wall contacts.
        let scene = scene(
            name,
            Overrides {
                n: Some(200),
                t_end: Some(200.0),
                log_every: Some(1),
                ..Default::default()
            },
        );
        let mut checker = Checker {
            scene: &scene,
            energies: Vec::new(),
            frames: 0,
            worst_escape: f64::NEG_INFINITY,
        };
        let summary = simulation::run(&scene.setup, &mut checker).unwrap();
        assert_eq!(checker.frames as u64, scene.setup.run.steps() + 1);
        assert!(
            summary.on_boundary > 0,
            "{name}: no particle ever reached the wall"
        );
        assert!(
            checker.worst_escape <= 1e-12,
            "{name}: a particle ended a step {} outside Ω",
            checker.worst_escape
        );
    }
}

#[test]
fn energy_never_rises_on_circle_case1_at_the_papers_time_step() {
    // The paper's n = 3000 and Δt = 0.5; Prop. 3.2: the exact flow never increases E.
    let scene = scene(
        "circle-case1",
        Overrides {
            t_end: Some(15.0),
            log_every: Some(1),
            ..Default::default()
        },
    );
    let mut checker = Checker {
        scene: &scene,
        energies: Vec::new(),
        frames: 0,
        worst_escape: f64::NEG_INFINITY,
    };
    simulation::run(&scene.setup, &mut checker).unwrap();
    let e = &checker.energies;
    assert_eq!(e.len(), 31);
    for k in 1..e.len() {
        assert!(
            e[k] <= e[k - 1] + 1e-14 * e[k - 1].abs(),
            "E rose at step {k}: {} -> {}",
            e[k - 1],
            e[k]
        );
    }
    assert!(e[e.len() - 1] < e[0], "the energy did not decay at all");
    assert!(checker.worst_escape <= 1e-12);
}

#[test]
fn the_disk_keeps_particles_on_its_wall_once_they_arrive() {
    // Paper, Section 4.1 footnote: in a strictly convex domain with a repulsive V, F·ν > 0 on
    // the wall, so the number of particles on ∂Ω never decreases.
    struct Count(Vec<usize>);
    impl Observer for Count {
        fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
            self.0.push(frame.on_boundary);
            Ok(())
        }
    }
    let scene = scene(
        "circle-case2",
        Overrides {
            n: Some(300),
            t_end: Some(300.0),
            ..Default::default()
        },
    );
    let mut count = Count(Vec::new());
    simulation::run(&scene.setup, &mut count).unwrap();
    let counts = count.0;
    assert!(counts[0] == 0 && *counts.last().unwrap() > 0, "{counts:?}");
    for k in 1..counts.len() {
        assert!(
            counts[k] >= counts[k - 1],
            "a particle left the circle at step {k}"
        );
    }
}
