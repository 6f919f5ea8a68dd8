//! Mutated scene files through the parser, the validator and the initial placement: whatever the
//! text, the answer is a scene whose particles lie in Ω or an error with a message, never a
//! panic. The cases are mutations of the shipped scenes (lines deleted, duplicated or truncated,
//! values swapped, numbers replaced by NaN, infinities, huge, tiny, negative or random values,
//! keys added), in the plane and in space; `CONFINE_FUZZ_CASES` sets how many (default 500, under a second here).

use crate::common::persisted_failures;
use confine::physics::Initial;
use confine::scene::catalog;
use confine::scene::{AnySceneFile, InitialSpec, Overrides, RunSpec, Scene, SceneFile, SceneWalls};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// Particle cap for placement, so that every case is fast (explicit point lists keep their n).
const MAX_FUZZ_N: usize = 40;
/// Placement attempts cap, for the same reason (the files' own default is 2000 n).
const MAX_FUZZ_ATTEMPTS: u64 = 20_000;

fn fuzz_cases() -> u32 {
    std::env::var("CONFINE_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(500)
}

#[derive(Debug, Clone)]
enum Mutation {
    DeleteLine(usize),
    DuplicateLine(usize),
    /// Exchange the values of two `key = value` lines.
    SwapValues(usize, usize),
    /// Replace the k-th number in the text (the most frequent mutation: most others make files
    /// that do not parse, and the validator and placement should see many cases too).
    SetNumber(usize, String),
    /// Insert `key = value` before a line.
    InsertKey(usize, String, String),
    /// Cut the text at this fraction (per mille) of its length.
    Truncate(usize),
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "nan",
            "inf",
            "-inf",
            "+inf",
            "0",
            "-0.0",
            "0.0",
            "-1",
            "1",
            "2",
            "1e308",
            "-1e308",
            "1e-308",
            "5e-324",
            "1e300",
            "99999999999999999999",
            "18446744073709551615",
            "9007199254740993",
            "1e6",
            "1000001",
        ])
        .prop_map(str::to_string),
        any::<f64>()
            .prop_filter("finite TOML floats", |v| v.is_finite())
            .prop_map(|v| format!("{v:?}")),
        (-1000i64..1000).prop_map(|v| v.to_string()),
        (-10.0f64..10.0).prop_map(|v| format!("{v:?}")),
    ]
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        number(),
        prop::sample::select(vec![
            "\"hole\"",
            "\"wall\"",
            "\"outer\"",
            "\"infinite\"",
            "\"left\"",
            "\"points\"",
            "\"grid\"",
            "\"paper\"",
            "true",
            "[]",
            "[0.0]",
            "[0.0, 0.0]",
            "[[0.0, 0.0]]",
            "{ shape = \"disk\", center = [0.0, 0.0], radius = 0.1 }",
            "\"\"",
        ])
        .prop_map(str::to_string),
    ]
}

fn key() -> impl Strategy<Value = String> {
    prop::sample::select(vec![
        "n",
        "dt",
        "t_end",
        "seed",
        "log_every",
        "shape",
        "radius",
        "center",
        "fillet",
        "role",
        "ends",
        "interior",
        "kind",
        "separation",
        "max_attempts",
        "positions",
        "rule",
        "height",
        "point_radius",
        "x_range",
        "force",
        "normalisation",
        "vertices",
        "start",
        "min",
        "max",
        "seperation",
        "name",
    ])
    .prop_map(str::to_string)
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        1 => any::<usize>().prop_map(Mutation::DeleteLine),
        1 => any::<usize>().prop_map(Mutation::DuplicateLine),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapValues(a, b)),
        8 => (any::<usize>(), number()).prop_map(|(k, v)| Mutation::SetNumber(k, v)),
        1 => (any::<usize>(), key(), value()).prop_map(|(at, k, v)| Mutation::InsertKey(at, k, v)),
        1 => (0usize..1000).prop_map(Mutation::Truncate),
    ]
}

/// Byte ranges of the numbers in `text` (a digit run with its sign, fraction and exponent).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut found = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts_number = bytes[i].is_ascii_digit()
            && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_'));
        if !starts_number {
            i += 1;
            continue;
        }
        let start = if i > 0 && bytes[i - 1] == b'-' {
            i - 1
        } else {
            i
        };
        let mut end = i;
        while end < bytes.len()
            && (bytes[end].is_ascii_digit()
                || bytes[end] == b'.'
                || bytes[end] == b'e'
                || (matches!(bytes[end], b'-' | b'+') && bytes[end - 1] == b'e'))
        {
            end += 1;
        }
        found.push((start, end));
        i = end;
    }
    found
}

fn apply(text: &str, mutations: &[Mutation]) -> String {
    let mut text = text.to_string();
    for mutation in mutations {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        if lines.is_empty() {
            break;
        }
        let len = lines.len();
        match mutation {
            Mutation::DeleteLine(k) => {
                lines.remove(k % len);
            }
            Mutation::DuplicateLine(k) => {
                let line = lines[k % len].clone();
                lines.insert(k % len, line);
            }
            Mutation::SwapValues(a, b) => {
                let assignments: Vec<usize> =
                    (0..len).filter(|&i| lines[i].contains(" = ")).collect();
                if !assignments.is_empty() {
                    let (a, b) = (
                        assignments[a % assignments.len()],
                        assignments[b % assignments.len()],
                    );
                    let split = |line: &str| {
                        let (k, v) = line.split_once(" = ").unwrap();
                        (k.to_string(), v.to_string())
                    };
                    let ((ka, va), (kb, vb)) = (split(&lines[a]), split(&lines[b]));
                    lines[a] = format!("{ka} = {vb}");
                    lines[b] = format!("{kb} = {va}");
                }
            }
            Mutation::SetNumber(k, value) => {
                let joined = lines.join("\n");
                let spans = numbers(&joined);
                if !spans.is_empty() {
                    let (start, end) = spans[k % spans.len()];
                    text = format!("{}{value}{}", &joined[..start], &joined[end..]);
                    continue;
                }
            }
            Mutation::InsertKey(at, key, value) => {
                lines.insert(at % (len + 1), format!("{key} = {value}"));
            }
            Mutation::Truncate(per_mille) => {
                let joined = lines.join("\n");
                let mut cut = joined.len() * per_mille / 1000;
                while !joined.is_char_boundary(cut) {
                    cut -= 1;
                }
                text = joined[..cut].to_string();
                continue;
            }
        }
        text = lines.join("\n");
    }
    text
}

/// Parse, validate and place: every outcome is a valid scene or an error that says something.
fn check(text: &str) -> Result<(), TestCaseError> {
    let file = match AnySceneFile::parse(text, "fuzz.toml") {
        Ok(file) => file,
        Err(err) => {
            prop_assert!(!err.to_string().trim().is_empty());
            return Ok(());
        }
    };
    match file {
        AnySceneFile::Plane(file) => {
            let overrides = fuzz_overrides(&file.run, &file.initial);
            match file.into_scene(&overrides) {
                Ok(scene) => check_scene(scene),
                Err(err) => {
                    prop_assert!(!err.to_string().trim().is_empty());
                    Ok(())
                }
            }
        }
        AnySceneFile::Space(file) => {
            let overrides = fuzz_overrides(&file.run, &file.initial);
            match file.into_space_scene(&overrides) {
                Ok(scene) => check_scene(scene),
                Err(err) => {
                    prop_assert!(!err.to_string().trim().is_empty());
                    Ok(())
                }
            }
        }
    }
}

/// At most [`MAX_FUZZ_N`] particles, unless the file lists them one by one.
fn fuzz_overrides<const D: usize>(run: &RunSpec, initial: &Option<InitialSpec<D>>) -> Overrides {
    let explicit = matches!(initial, Some(InitialSpec::Points { .. }));
    Overrides {
        n: run.n.filter(|_| !explicit).map(|n| n.min(MAX_FUZZ_N)),
        ..Default::default()
    }
}

/// A validated scene of either dimension places its particles in Ω̄, or says why not.
fn check_scene<W: SceneWalls<D>, const D: usize>(
    mut scene: Scene<W, D>,
) -> Result<(), TestCaseError> {
    if let Initial::Uniform { max_attempts, .. } = &mut scene.setup.initial {
        *max_attempts = (*max_attempts).min(MAX_FUZZ_ATTEMPTS);
    }
    match scene.setup.initial_positions() {
        Ok(points) => {
            prop_assert_eq!(points.len(), scene.setup.run.n);
            for p in &points {
                // In Ω̄: points given on the wall are admitted (and put exactly on it).
                prop_assert!(
                    scene.setup.domain.signed_distance(*p) <= 1e-12,
                    "{} outside Ω",
                    p
                );
            }
            prop_assert!(scene.setup.run.steps() >= 1);
            prop_assert!(scene.view.point_radius.is_finite() && scene.view.point_radius > 0.0);
        }
        Err(err) => prop_assert!(!err.to_string().trim().is_empty()),
    }
    Ok(())
}

/// Scenes whose walls are wrong in ways the shipped scenes are not, so that the fuzzer starts
/// next to them too: channel walls that converge and cross far beyond their drawn part, a
/// figure eight that touches itself, a hole that touches the outer wall. Each is an error
/// unmutated (checked below); their mutations are anything.
const WRONG_WALLS: [(&str, &str, &str); 3] = [
    (
        "converging channel",
        r#"description = "channel walls that meet at x = 23"
[run]
n = 12
dt = 0.5
t_end = 10.0
[[boundary]]
shape = "path"
start = [-1.0, 0.0]
edges = [{ line_to = [1.0, 0.0] }]
ends = "infinite"
role = "wall"
interior = "left"
[[boundary]]
shape = "path"
start = [-1.0, 1.2]
edges = [{ line_to = [1.0, 1.1] }]
ends = "infinite"
role = "wall"
interior = "right"
[initial]
kind = "grid"
min = [-0.5, 0.2]
max = [0.5, 0.9]
[colour]
rule = "above"
height = 0.6
"#,
        "crosses",
    ),
    (
        "figure eight",
        r#"description = "two lobes that touch at the origin"
[run]
n = 3
dt = 0.5
t_end = 10.0
[[boundary]]
shape = "path"
start = [0.0, 0.0]
edges = [
  { arc_to = [-2.0, 0.0], center = [-1.0, 0.0], ccw = true },
  { arc_to = [0.0, 0.0], center = [-1.0, 0.0], ccw = true },
  { arc_to = [2.0, 0.0], center = [1.0, 0.0], ccw = false },
  { arc_to = [0.0, 0.0], center = [1.0, 0.0], ccw = false },
]
[initial]
kind = "points"
positions = [[-0.5, 0.1], [-0.5, -0.1], [-1.5, 0.0]]
[colour]
rule = "above"
height = 0.0
"#,
        "touches itself",
    ),
    (
        "hole on the wall",
        r#"description = "a hole that touches the outer circle"
[run]
n = 3
dt = 0.5
t_end = 10.0
[[boundary]]
shape = "circle"
center = [0.0, 0.0]
radius = 1.0
[[boundary]]
shape = "circle"
center = [0.75, 0.0]
radius = 0.25
role = "hole"
[initial]
kind = "points"
positions = [[-0.5, 0.1], [-0.5, -0.1], [0.0, 0.5]]
[colour]
rule = "above"
height = 0.0
"#,
        "touches boundary #2",
    ),
];

/// Scenes with noise, so that mutations reach `[noise]` and the species' temperatures: a disk at
/// one temperature, and two species of which one is cold. Both are real scenes unmutated.
const NOISY: [&str; 2] = [
    r#"description = "free diffusion in the unit disk"
[run]
n = 20
dt = 0.01
t_end = 1.0
[[boundary]]
shape = "circle"
center = [0.0, 0.0]
radius = 1.0
[noise]
temperature = 0.5
[initial]
kind = "grid"
min = [-0.3, -0.3]
max = [0.3, 0.3]
[colour]
rule = "above"
height = 0.0
"#,
    r#"description = "a hot and a cold species"
[run]
dt = 0.01
t_end = 1.0
[interaction]
law = "riesz"
s = 1.0
strength = [[1.0, 0.5], [0.5, 1.0]]
[[boundary]]
shape = "circle"
center = [0.0, 0.0]
radius = 1.0
[noise]
temperature = 0.1
[[species]]
name = "hot"
count = 10
initial = { kind = "grid", min = [-0.5, -0.5], max = [0.5, 0.0] }
[[species]]
name = "cold"
count = 10
temperature = 0.0
initial = { kind = "grid", min = [-0.5, 0.1], max = [0.5, 0.5] }
"#,
];

#[test]
fn the_noisy_scenes_of_the_corpus_are_scenes_with_noise() {
    for text in NOISY {
        let scene = SceneFile::parse(text, "noisy")
            .unwrap()
            .into_scene(&Overrides::default())
            .unwrap();
        assert!(scene.setup.noise.is_on());
        assert!(scene.setup.run.method.is_stochastic());
        check(text).unwrap();
    }
}

#[test]
fn the_wrong_walls_of_the_corpus_are_errors_that_name_the_problem() {
    for (name, text, expected) in WRONG_WALLS {
        let err = SceneFile::parse(text, name)
            .unwrap()
            .into_scene(&Overrides::default())
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(err.contains(expected), "{name}: {err}");
        check(text).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn mutated_scene_files_give_a_scene_or_an_error_never_a_panic() {
    let mut runner = TestRunner::new(Config {
        cases: fuzz_cases(),
        // A case that failed once is tried first on every later run.
        failure_persistence: persisted_failures("fuzz-scenes.txt"),
        ..Config::default()
    });
    let scenes: Vec<&str> = catalog::BUILTIN
        .iter()
        .chain(catalog::BUILTIN_IN_SPACE)
        .map(|(_, text)| *text)
        .chain(WRONG_WALLS.iter().map(|(_, text, _)| *text))
        .chain(NOISY)
        .collect();
    let strategy = (
        prop::sample::select(scenes),
        prop::collection::vec(mutation(), 1..4),
    );
    runner
        .run(&strategy, |(scene, mutations)| {
            check(&apply(scene, &mutations))
        })
        .unwrap();
}

#[test]
fn the_shipped_scenes_pass_the_same_checks_unmutated() {
    for (name, text) in catalog::BUILTIN {
        check(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        // And they are real scenes, not errors.
        SceneFile::parse(text, name)
            .unwrap()
            .into_scene(&Overrides::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    for (name, text) in catalog::BUILTIN_IN_SPACE {
        check(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        SceneFile::parse_space(text, name)
            .unwrap()
            .into_space_scene(&Overrides::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}
