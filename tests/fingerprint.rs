//! The plane's behaviour, held fixed: every built-in scene, every integrator and every force
//! summation run a few steps at a fixed seed, and a hash of every bit the run loop reports
//! (positions, energies, steps, contacts) must match `fingerprints/plane.txt`, written by the
//! simulator before it was generalised to space. A change that moves any particle by one unit in
//! the last place fails here.
//!
//! After a change that is meant to alter the planar runs, the file is rewritten with
//! `CONFINE_WRITE_FINGERPRINTS=1 cargo test --release --test tests -- fingerprint::`.

use confine::physics::integrator::Method;
use confine::physics::observer::{Frame, Observer, ObserverError};
use confine::physics::pairs::ForcesChoice;
use confine::physics::simulation;
use confine::scene::{catalog, Overrides};

/// FNV-1a over the bits of everything a frame reports.
struct Hash(u64);

impl Hash {
    fn add(&mut self, bits: u64) {
        for byte in bits.to_le_bytes() {
            self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

impl Observer for &mut Hash {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        for value in [
            frame.time,
            frame.energy,
            frame.closest_distance,
            frame.max_displacement,
            frame.step_taken,
        ] {
            self.add(value.to_bits());
        }
        for count in [frame.on_boundary, frame.projected, frame.rejected] {
            self.add(count as u64);
        }
        self.add(frame.located.total());
        for p in frame.current.iter() {
            self.add(p.x.to_bits());
            self.add(p.y.to_bits());
        }
        for f in frame.forces.iter() {
            self.add(f.x.to_bits());
            self.add(f.y.to_bits());
        }
        Ok(())
    }
}

/// The runs fingerprinted: (label, scene, overrides, how many of the scene's Δt to run; methods
/// that choose their own steps take as many as they need for that time).
fn runs() -> Vec<(String, &'static str, Overrides, u32)> {
    let few = |n: usize, steps: u32| {
        let overrides = Overrides {
            n: Some(n),
            ..Default::default()
        };
        (overrides, steps)
    };
    let mut runs: Vec<(String, &'static str, Overrides, u32)> = catalog::BUILTIN
        .iter()
        .map(|(name, _)| {
            let (overrides, steps) = few(1200, 25);
            (name.to_string(), *name, overrides, steps)
        })
        .collect();
    for name in Method::NAMES {
        let method = Method::from_name(name, 200.0, 1e-6).unwrap();
        let (mut overrides, steps) = few(300, 25);
        overrides.method = Some(method);
        if method.is_stochastic() {
            overrides.temperature = Some(1e-4);
        }
        runs.push((
            format!("circle-case1 {name}"),
            "circle-case1",
            overrides,
            steps,
        ));
    }
    // Long enough for the channel's particles to reach the bump and the horseshoe.
    for name in ["channel-bump", "channel-horseshoe"] {
        let (overrides, steps) = few(200, 3000);
        runs.push((format!("{name} long"), name, overrides, steps));
    }
    for (label, scene, forces) in [
        ("disk-large tree", "disk-large", ForcesChoice::Tree),
        ("riesz-dumbbell tree", "riesz-dumbbell", ForcesChoice::Tree),
        (
            "species-horseshoe tree",
            "species-horseshoe",
            ForcesChoice::Tree,
        ),
    ] {
        let (mut overrides, steps) = few(4000, 4);
        overrides.forces = Some(forces);
        runs.push((label.to_string(), scene, overrides, steps));
    }
    runs
}

fn fingerprints() -> Vec<(String, u64)> {
    runs()
        .into_iter()
        .map(|(label, name, overrides, steps)| {
            let file = catalog::load(name).unwrap();
            let dt = file
                .clone()
                .into_scene(&Overrides::default())
                .unwrap()
                .setup
                .run
                .dt;
            let overrides = Overrides {
                t_end: Some(f64::from(steps) * dt),
                ..overrides
            };
            let scene = file
                .into_scene(&overrides)
                .unwrap_or_else(|e| panic!("{label}: {e}"));
            let mut hash = Hash(0xcbf2_9ce4_8422_2325);
            simulation::run(&scene.setup, &mut hash).unwrap_or_else(|e| panic!("{label}: {e}"));
            (label, hash.0)
        })
        .collect()
}

const FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fingerprints/plane.txt");

#[test]
fn every_planar_run_reports_the_same_bits_as_before_space_was_added() {
    let now = fingerprints();
    if std::env::var_os("CONFINE_WRITE_FINGERPRINTS").is_some() {
        let text: String = now.iter().map(|(l, h)| format!("{h:016x} {l}\n")).collect();
        std::fs::write(FILE, text).unwrap();
        return;
    }
    let stored = std::fs::read_to_string(FILE).unwrap();
    let expected: Vec<(String, u64)> = stored
        .lines()
        .map(|line| {
            let (hash, label) = line.split_once(' ').unwrap();
            (label.to_string(), u64::from_str_radix(hash, 16).unwrap())
        })
        .collect();
    assert_eq!(now.len(), expected.len(), "runs: {now:?}");
    let changed: Vec<&String> = now
        .iter()
        .zip(&expected)
        .filter(|(a, b)| a != b)
        .map(|(a, _)| &a.0)
        .collect();
    assert!(changed.is_empty(), "these planar runs changed: {changed:?}");
}
