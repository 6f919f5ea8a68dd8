//! The event-driven reference integrator against closed forms through attach, sliding and detach:
//! its order, the event times and the leave angle.

/// Obstacles crossed within a step, particles on the wall with no push or a push along it.
mod edges;

use crate::common::flight::{closed_form, drive, start, unit_disk, END};
use crate::common::points_scene;
use confine::physics::contact::{ContactState, EventKind};
use confine::physics::geometry::{BoundaryQuery, Domain};
use confine::physics::integrator::Method;
use confine::physics::interaction::{Drive, Field, Oscillation};
use confine::physics::observer::{Frame, Observer, ObserverError, Summary};
use confine::physics::simulation;
use confine::physics::Vec2;
use confine::scene::{catalog, AnySceneFile, Overrides, Scene};

/// The end of a run, the times of the steps in which the integrator located an attach or a
/// detach (each such step ends at the event), and the force and contact state there.
#[derive(Default)]
struct Events {
    end: Vec2,
    attach_times: Vec<f64>,
    detaches: Vec<(f64, Vec2, Vec2, ContactState)>,
    steps: u64,
}

impl Observer for Events {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.end = frame.current.get(0);
        if frame.located.attached > 0 {
            self.attach_times.push(frame.time);
        }
        if frame.located.detached > 0 {
            self.detaches.push((
                frame.time,
                frame.current.get(0),
                frame.forces.get(0),
                frame.contacts.states()[0],
            ));
        }
        Ok(())
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.steps = summary.steps;
        Ok(())
    }
}

fn events(scene: &Scene) -> Events {
    let mut events = Events::default();
    simulation::run(&scene.setup, &mut events).unwrap();
    events
}

/// Slope of log(error) against log(steps) between the first and the last measurement.
fn order(steps: &[f64], errors: &[f64]) -> f64 {
    let k = steps.len() - 1;
    (errors[0] / errors[k]).ln() / (steps[k] / steps[0]).ln()
}

fn sci(values: &[f64]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v:.3e}")).collect();
    format!("[{}]", parts.join(", "))
}

/// The event method's tolerances: the local error per step, which also bounds how far from the
/// exact path the dense output locates an event (an attach at normal speed |ẋ·ν| is found to
/// about tolerance / |ẋ·ν| in time).
const TOLERANCES: [f64; 3] = [1e-7, 1e-9, 1e-11];

// ---- The unit disk under a constant force: flight, attach, sliding (`common::flight`). ------

fn disk_run(tolerance: f64) -> Events {
    events(&points_scene(
        "event-disk",
        unit_disk(),
        vec![start()],
        Some(drive()),
        Method::EventDriven { tolerance },
        0.1,
        END,
    ))
}

#[test]
fn through_an_attach_on_the_circle_the_event_method_is_high_order_and_finds_the_contact_time() {
    let (contact, _) = closed_form(0.0);
    let exact_end = closed_form(END).1;
    let (mut steps, mut errors, mut attach_errors) = (Vec::new(), Vec::new(), Vec::new());
    for tolerance in TOLERANCES {
        let run = disk_run(tolerance);
        assert_eq!(
            run.attach_times.len(),
            1,
            "one attach: {:?}",
            run.attach_times
        );
        assert!(run.detaches.is_empty(), "it never leaves the wall");
        steps.push(run.steps as f64);
        errors.push((run.end - exact_end).norm());
        attach_errors.push((run.attach_times[0] - contact).abs());
    }
    let observed = order(&steps, &errors);
    eprintln!(
        "event, circle: contact at t* = {contact:.6}; steps {steps:?}; errors {}; order {observed:.2}; attach time errors {}",
        sci(&errors),
        sci(&attach_errors)
    );
    assert!(observed >= 3.0, "order {observed}");
    assert!(attach_errors[2] <= 1e-10, "{attach_errors:?}");
    // The end sits on the wall to round-off.
    let end = disk_run(TOLERANCES[2]).end;
    assert!(
        (end.norm() - 1.0).abs() < 1e-14,
        "|x| − 1 = {}",
        end.norm() - 1.0
    );
}

// ---- The channel's floor under a force whose normal part changes sign at a known time. -----
//
// F(t) = (a, −1 + 2 sin t) on one particle started at height y₀ over the floor x₂ = 0: it falls,
// y(t) = y₀ − t + 2(1 − cos t), until y = 0 at t_a; slides at speed a while F₂ < 0; and leaves
// where F₂ = 0, at t_d = π/6, with velocity (a, 0): tangentially. After that
// y(t) = −(t − t_d) + 2(cos t_d − cos t).

const SLIDE_SPEED: f64 = 0.5;
const FLOOR_START: [f64; 2] = [0.0, 0.1];
const FLOOR_END: f64 = 1.5;
const DETACH_TIME: f64 = std::f64::consts::FRAC_PI_6;

fn floor_height_in_flight(t: f64) -> f64 {
    FLOOR_START[1] - t + 2.0 * (1.0 - t.cos())
}

/// The first root of the free fall's height, by Newton's method from t = 0.
fn floor_attach_time() -> f64 {
    let mut t = 0.0;
    for _ in 0..50 {
        t -= floor_height_in_flight(t) / (-1.0 + 2.0 * t.sin());
    }
    assert!(floor_height_in_flight(t).abs() < 1e-15);
    t
}

fn floor_closed_form(t: f64) -> Vec2 {
    let x = FLOOR_START[0] + SLIDE_SPEED * t;
    if t <= floor_attach_time() {
        Vec2::new(x, floor_height_in_flight(t))
    } else if t <= DETACH_TIME {
        Vec2::new(x, 0.0)
    } else {
        Vec2::new(x, -(t - DETACH_TIME) + 2.0 * (DETACH_TIME.cos() - t.cos()))
    }
}

fn channel() -> Domain {
    catalog::load("channel")
        .unwrap()
        .into_scene(&Overrides::default())
        .unwrap()
        .setup
        .domain
}

fn floor_run(tolerance: f64) -> Events {
    let mut scene = points_scene(
        "event-floor",
        channel(),
        vec![Vec2::new(FLOOR_START[0], FLOOR_START[1])],
        None,
        Method::EventDriven { tolerance },
        0.1,
        FLOOR_END,
    );
    scene.setup.energy.fields = vec![Field::Drive(Drive {
        force: Vec2::new(SLIDE_SPEED, -1.0),
        oscillation: Some(Oscillation {
            amplitude: Vec2::new(0.0, 2.0),
            angular_frequency: 1.0,
            phase: 0.0,
        }),
        weight: 1.0,
    })];
    events(&scene)
}

#[test]
fn through_attach_sliding_and_detach_on_a_flat_wall_the_event_times_and_the_leave_angle_are_exact()
{
    let attach = floor_attach_time();
    let exact_end = floor_closed_form(FLOOR_END);
    let (mut steps, mut errors) = (Vec::new(), Vec::new());
    for tolerance in TOLERANCES {
        let run = floor_run(tolerance);
        assert_eq!(run.attach_times.len(), 1, "{:?}", run.attach_times);
        assert_eq!(run.detaches.len(), 1, "{:?}", run.detaches);
        steps.push(run.steps as f64);
        errors.push((run.end - exact_end).norm());
        let (detach_time, at, force, state) = run.detaches[0];
        let leave_angle = force.y.abs().atan2(force.x.abs()).to_degrees();
        eprintln!(
            "event, floor, tolerance {tolerance:e}: attach error {:.2e}, detach error {:.2e}, leave angle {leave_angle:.2e}° at x = {:.12}, {state:?}",
            (run.attach_times[0] - attach).abs(),
            (detach_time - DETACH_TIME).abs(),
            at.x
        );
        if tolerance == TOLERANCES[2] {
            assert!((run.attach_times[0] - attach).abs() <= 1e-10);
            assert!((detach_time - DETACH_TIME).abs() <= 1e-10);
            assert!(leave_angle <= 1e-8, "{leave_angle}°");
            assert_eq!(state, ContactState::Detaching);
        }
    }
    let observed = order(&steps, &errors);
    eprintln!(
        "event, floor: steps {steps:?}; errors {}; order {observed:.2}",
        sci(&errors)
    );
    assert!(observed >= 3.0, "order {observed}");
    assert!(channel().signed_distance(floor_run(TOLERANCES[2]).end) < 0.0);
}

// ---- Every scene of the catalogue. ----------------------------------------------------------

/// What a run of the event method shows at every step.
#[derive(Default)]
struct Watch {
    /// The largest signed distance of any particle at any step (≤ 0: inside Ω̄).
    worst_escape: f64,
    energy_rises: u64,
    /// The largest |F·ν| / |F| of the particles that went from sliding to on ∂Ω but no longer
    /// pushed at a step that ends at a detach: the sine of the leave angle.
    worst_leave_sine: f64,
    leaving: u64,
    sliding: Vec<bool>,
    /// The largest angle of the event log's detach events (the velocity's where it left).
    worst_logged_angle: f64,
    logged_detaches: u64,
    located: (u64, u64),
    on_wall_at_start: usize,
    on_wall_at_end: usize,
}

struct Watching<'a>(&'a Domain, Watch);

impl Observer for Watching<'_> {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        let watch = &mut self.1;
        for p in frame.current.iter() {
            watch.worst_escape = watch.worst_escape.max(self.0.signed_distance(p));
        }
        watch.energy_rises += u64::from(frame.energy_rose);
        if frame.step == 0 {
            watch.on_wall_at_start = frame.on_boundary;
        }
        watch.on_wall_at_end = frame.on_boundary;
        for event in frame.contacts.events() {
            if let EventKind::Detach { angle_degrees, .. } = event.kind {
                watch.worst_logged_angle = watch.worst_logged_angle.max(angle_degrees);
                watch.logged_detaches += 1;
            }
        }
        let states = frame.contacts.states();
        if frame.located.detached > 0 {
            for (i, state) in states.iter().enumerate() {
                if *state == ContactState::Detaching && watch.sliding[i] {
                    watch.leaving += 1;
                    let force = frame.forces.get(i);
                    let normal = self.0.nearest(frame.current.get(i)).normal;
                    let sine = force.dot(&normal).abs() / force.norm();
                    watch.worst_leave_sine = watch.worst_leave_sine.max(sine);
                    if sine > 1e-9 {
                        eprintln!(
                            "DBG t {} particle {i} sine {sine} sd {}",
                            frame.time,
                            self.0.signed_distance(frame.current.get(i))
                        );
                    }
                }
            }
        }
        watch.sliding = states.iter().map(|s| *s == ContactState::Sliding).collect();
        Ok(())
    }

    fn finish(&mut self, summary: &Summary) -> Result<(), ObserverError> {
        self.1.located = (summary.located.attached, summary.located.detached);
        Ok(())
    }
}

#[test]
fn in_every_scene_the_event_method_keeps_particles_in_the_domain_lowers_e_and_leaves_tangentially()
{
    let mut detaches = 0;
    for entry in std::fs::read_dir(crate::common::repo().join("scenes")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        // The scenes in space run in tests/space.rs; the event method in space is checked on
        // its closed form (verification::space).
        let AnySceneFile::Plane(file) = catalog::load_any(path.to_str().unwrap()).unwrap() else {
            continue;
        };
        let full = file.clone().into_scene(&Overrides::default()).unwrap();
        // A fifth of each scene's horizon at n = 150: every scene reaches its walls by then.
        let scene = file
            .into_scene(&Overrides {
                n: Some(150),
                t_end: Some(full.setup.run.t_end / 5.0),
                method: Some(Method::EventDriven { tolerance: 1e-6 }),
                log_every: Some(u64::MAX),
                ..Default::default()
            })
            .unwrap();
        let domain = scene.setup.domain.clone();
        let mut watching = Watching(&domain, Watch::default());
        simulation::run(&scene.setup, &mut watching).unwrap();
        let watch = watching.1;
        eprintln!(
            "{name}: {} attach and {} detach events, on ∂Ω {} → {}, worst escape {:.1e}, worst leave sine {:.1e}, {} logged detaches at ≤ {:.1e}°",
            watch.located.0,
            watch.located.1,
            watch.on_wall_at_start,
            watch.on_wall_at_end,
            watch.worst_escape,
            watch.worst_leave_sine,
            watch.logged_detaches,
            watch.worst_logged_angle
        );
        assert!(
            watch.worst_escape <= 1e-14,
            "{name}: {}",
            watch.worst_escape
        );
        assert_eq!(watch.energy_rises, 0, "{name}");
        // Every particle on the wall at the end got there by an attach, or started there.
        assert!(
            watch.located.0 as usize + watch.on_wall_at_start >= watch.on_wall_at_end,
            "{name}"
        );
        assert!(watch.on_wall_at_end > 0, "{name}: nothing reached the wall");
        // Prop. 2.5: a particle leaves where F·ν = 0; the root is found to round-off.
        assert!(
            watch.worst_leave_sine <= 1e-9,
            "{name}: {}",
            watch.worst_leave_sine
        );
        // The event log shows the same: each particle that leaves, at the angle of its velocity.
        assert!(watch.logged_detaches <= watch.located.1, "{name}");
        assert!(
            watch.worst_logged_angle <= 1e-6,
            "{name}: {}°",
            watch.worst_logged_angle
        );
        // Each located detach is a particle that slid and is let go.
        assert_eq!(watch.leaving, watch.located.1, "{name}");
        detaches += watch.located.1;
    }
    assert!(detaches > 0, "no scene had a particle leave the wall");
}

// ---- The README's recipe: a run against the reference. --------------------------------------

/// The final positions of `scene` at the README's settings with `method`, by the library.
fn library_final(method: Method, dt: Option<f64>) -> Vec<Vec2> {
    let scene = catalog::load("dumbbell")
        .unwrap()
        .into_scene(&Overrides {
            n: Some(300),
            t_end: Some(100.0),
            dt,
            method: Some(method),
            ..Default::default()
        })
        .unwrap();
    let mut events = Ended(Vec::new());
    simulation::run(&scene.setup, &mut events).unwrap();
    events.0
}

struct Ended(Vec<Vec2>);

impl Observer for Ended {
    fn frame(&mut self, frame: &Frame<'_>) -> Result<(), ObserverError> {
        self.0 = frame.current.iter().collect();
        Ok(())
    }
}

#[test]
fn the_readme_recipe_measures_the_distance_of_a_run_to_the_event_driven_reference() {
    let readme = std::fs::read_to_string(crate::common::repo().join("README.md")).unwrap();
    let section = readme
        .split("## Is it physics or the scheme?")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("the README has the section");
    let block = |fence: &str| {
        section
            .split(fence)
            .nth(1)
            .and_then(|b| b.split("```").next())
            .unwrap_or_else(|| panic!("a {fence} block"))
            .to_string()
    };
    let commands = block("```sh\n");
    let snippet = block("```python\n");
    let dir = crate::common::scratch("events-readme");
    let dir: &std::path::Path = dir.as_ref();
    for command in commands.lines() {
        let args: Vec<&str> = command
            .strip_prefix("cargo run --release -- ")
            .expect("a cargo run command")
            .split_whitespace()
            .chain(["--quiet"])
            .collect();
        crate::common::confine_ok(&args, dir);
    }
    let output = std::process::Command::new(crate::common::python())
        .arg("-c")
        .arg(&snippet)
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", crate::common::text(&output));
    let printed = String::from_utf8(output.stdout).unwrap();
    // The same distance from the library's own runs (the table keeps f64 positions).
    let run = library_final(Method::Rk4Projection, None);
    let reference = library_final(Method::EventDriven { tolerance: 1e-9 }, None);
    let (worst, particle) = run
        .iter()
        .zip(&reference)
        .map(|(a, b)| (a - b).norm())
        .enumerate()
        .fold(
            (0.0, 0),
            |best, (i, d)| if d > best.0 { (d, i) } else { best },
        );
    let (gap, rest) = printed
        .trim()
        .strip_prefix("rk4 is ")
        .and_then(|p| p.split_once(" from the reference at worst (particle "))
        .unwrap_or_else(|| panic!("{printed}"));
    let gap: f64 = gap.parse().unwrap();
    // Printed to three digits.
    assert!((gap - worst).abs() <= 5e-3 * worst, "{gap} vs {worst}");
    assert_eq!(rest.trim_end_matches(')'), particle.to_string());
    // What the README says it prints, and the first order it claims over Δt = 0.125, 0.0625.
    assert!(
        section.contains(&format!("This prints `{}`", printed.trim())),
        "{printed}"
    );
    let gaps: Vec<f64> = [0.125, 0.0625]
        .iter()
        .map(|&dt| {
            let run = library_final(Method::Rk4Projection, Some(dt));
            run.iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max)
        })
        .collect();
    let order = (gaps[0] / gaps[1]).log2();
    assert!((0.7..1.4).contains(&order), "{gaps:?}: order {order}");
}
