//! Where a step-cutting method is easy to get wrong: a path that crosses an obstacle and comes
//! back within one step, and particles on the wall with no push, a push along it or a push
//! inward, which must neither stall the run nor raise E.

use crate::common::scratch;
use confine::physics::geometry::BoundaryQuery;
use confine::physics::integrator::Method;
use confine::physics::observer::{Frame, Observer, ObserverError, Summary};
use confine::physics::simulation;
use confine::physics::Vec2;
use confine::scene::{catalog, Overrides, Scene};

/// Two particles whose Gaussian interaction of width `sigma` is negligible at their distance,
/// in the domain of the `boundary` sections, under the uniform drive `force`, from `positions`,
/// with a first step `dt` to `t_end`.
struct TwoParticles {
    boundary: &'static str,
    force: [f64; 2],
    positions: &'static str,
    dt: f64,
    t_end: f64,
    sigma: f64,
}

impl TwoParticles {
    fn scene_file(&self) -> String {
        let TwoParticles {
            boundary,
            force: [fx, fy],
            positions,
            dt,
            t_end,
            sigma,
        } = self;
        format!(
            r#"description = "two particles, one of them at a wall"
[run]
n = 2
dt = {dt}
t_end = {t_end}
seed = 1
log_every = 1
[interaction]
law = "gaussian"
sigma = {sigma}
{boundary}
[drive]
force = [{fx}, {fy}]
normalisation = "per-particle"
[initial]
kind = "points"
positions = {positions}
[colour]
rule = "above"
height = 0.0
"#
        )
    }
}

/// The unit circle.
const UNIT_CIRCLE: &str = r#"[[boundary]]
shape = "circle"
center = [0.0, 0.0]
radius = 1.0"#;

/// A particle driven along the channel straight at a hole of radius 0.2.
const TUNNEL: TwoParticles = TwoParticles {
    boundary: r#"[[boundary]]
shape = "path"
role = "wall"
interior = "left"
ends = "infinite"
start = [-5.0, 0.0]
edges = [{ line_to = [10.0, 0.0] }]
[[boundary]]
shape = "path"
role = "wall"
interior = "left"
ends = "infinite"
start = [10.0, 1.2]
edges = [{ line_to = [-5.0, 1.2] }]
[[boundary]]
shape = "circle"
center = [5.0, 0.6]
radius = 0.2
role = "hole""#,
    force: [0.1, 0.0],
    positions: "[[0.0, 0.65], [0.0, 0.1]]",
    dt: 0.5,
    t_end: 200.0,
    sigma: 0.01,
};

/// A particle pushed exactly along a 45° wall of a rounded square, on it.
const ALONG_A_SLANTED_WALL: TwoParticles = TwoParticles {
    boundary: r#"[[boundary]]
shape = "polygon"
vertices = [[0.0, -3.0], [3.0, 0.0], [0.0, 3.0], [-3.0, 0.0]]
fillet = 0.1
role = "outer""#,
    force: [0.6, -0.6],
    positions: "[[-1.3, -1.7], [0.0, 0.0]]",
    dt: 0.5,
    t_end: 10.0,
    sigma: 0.001,
};

/// A particle at rest on top of a hole, under no force at all.
const AT_REST_ON_A_HOLE: TwoParticles = TwoParticles {
    boundary: r#"[[boundary]]
shape = "circle"
center = [0.0, 0.0]
radius = 1.0
[[boundary]]
shape = "circle"
center = [0.0, 0.5]
radius = 0.2
role = "hole""#,
    force: [0.0, 0.0],
    positions: "[[0.0, 0.7], [0.0, -0.9]]",
    dt: 0.5,
    t_end: 5.0,
    sigma: 0.001,
};

/// A particle on the unit circle pushed straight inward, with a first trial step of 10.
const ON_THE_WALL_PUSHED_INWARD: TwoParticles = TwoParticles {
    boundary: UNIT_CIRCLE,
    force: [-1.0, 0.0],
    positions: "[[1.0, 0.0], [-0.5, 0.5]]",
    dt: 10.0,
    t_end: 50.0,
    sigma: 0.01,
};

/// Steps, located events, energy rises, the end and the worst distance outside Ω̄ of a run.
struct Record<'a> {
    scene: &'a Scene,
    summary: Option<Summary>,
    rises: u64,
    end: Vec<Vec2>,
    worst_escape: f64,
}

impl Observer for &mut Record<'_> {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.rises += u64::from(frame.energy_rose);
        self.end = frame.current.iter().collect();
        for p in frame.current.iter() {
            let outside = self.scene.setup.domain.signed_distance(p);
            self.worst_escape = self.worst_escape.max(outside);
        }
        Ok(())
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.summary = Some(*summary);
        Ok(())
    }
}

fn scene(two: &TwoParticles, name: &str, method: Method, dt: Option<f64>) -> Scene {
    let dir = scratch(&format!("events-edges-{name}"));
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, two.scene_file()).unwrap();
    catalog::load(path.to_str().unwrap())
        .unwrap()
        .into_scene(&Overrides {
            method: Some(method),
            dt,
            ..Default::default()
        })
        .unwrap()
}

fn record(scene: &Scene) -> (Summary, u64, Vec<Vec2>, f64) {
    let mut record = Record {
        scene,
        summary: None,
        rises: 0,
        end: Vec::new(),
        worst_escape: f64::NEG_INFINITY,
    };
    simulation::run(&scene.setup, &mut record).unwrap();
    (
        record.summary.unwrap(),
        record.rises,
        record.end,
        record.worst_escape,
    )
}

const EVENT: Method = Method::EventDriven { tolerance: 1e-6 };

#[test]
fn a_path_that_would_cross_a_hole_within_one_step_attaches_to_it_and_slides_round() {
    let (summary, rises, end, escape) = record(&scene(&TUNNEL, "tunnel", EVENT, None));
    // Far from everything the steps grow long; the particle must still meet the hole.
    assert!(summary.located.attached >= 1, "{summary:?}");
    assert!(summary.located.detached >= 1, "{summary:?}");
    assert_eq!(rises, 0);
    assert!(escape <= 1e-14, "{escape}");
    // Where RK4 at a small step takes it: round the hole and on along the channel.
    let (_, _, reference, _) = record(&scene(
        &TUNNEL,
        "tunnel-rk4",
        Method::Rk4Projection,
        Some(0.01),
    ));
    let gap = (end[0] - reference[0]).norm();
    eprintln!(
        "tunnel: event ends at {:?}, rk4 at Δt = 0.01 at {:?}",
        end[0], reference[0]
    );
    assert!(gap < 1e-2, "{gap}");
}

#[test]
fn particles_on_the_wall_under_no_push_a_tangential_push_or_an_inward_push_finish_in_few_steps() {
    for (name, two) in [
        ("along-a-slanted-wall", ALONG_A_SLANTED_WALL),
        ("at-rest-on-a-hole", AT_REST_ON_A_HOLE),
        ("on-the-wall-pushed-inward", ON_THE_WALL_PUSHED_INWARD),
    ] {
        let scene = scene(&two, name, EVENT, None);
        let (summary, rises, _, escape) = record(&scene);
        eprintln!("{name}: {} steps, {:?}", summary.steps, summary.located);
        assert!(
            !summary.interrupted && summary.time == scene.setup.run.t_end,
            "{name}"
        );
        // Each of these runs a few hundred steps at most; a stall takes thousands of steps
        // each a round-off long.
        assert!(summary.steps < 1000, "{name}: {} steps", summary.steps);
        assert!(
            summary.located.total() <= 4,
            "{name}: {:?}",
            summary.located
        );
        assert_eq!(rises, 0, "{name}");
        assert!(escape <= 1e-14, "{name}: {escape}");
    }
}
