//! The layout is the architecture: this reads `src/` and fails when a layer imports from one above
//! it, when the physics core mentions Rerun, the command line, files or the terminal, when two
//! files import each other in a circle, when a folder's face holds more than `mod` and `pub use`,
//! or when a file grows past about 500 lines without saying it is one cohesive algorithm.

use crate::common::repo;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, lowest first; each may import from itself and the layers before it.
const LAYERS: [&str; 6] = ["physics", "scene", "output", "bench", "reproduce", "cli"];

/// What each layer may import from besides itself.
fn allowed(layer: &str) -> &'static [&'static str] {
    match layer {
        "physics" => &[],
        "scene" => &["physics"],
        "output" => &["physics", "scene"],
        "bench" => &["physics"],
        "reproduce" => &["physics", "scene", "output"],
        _ => &LAYERS,
    }
}

/// Longest file without a word that it is one cohesive algorithm.
const LONGEST_FILE: usize = 520;

struct Source {
    path: PathBuf,
    /// Its module path: `physics::pairs::tree::walk`, `physics::pairs::tree` for a `mod.rs`.
    module: Vec<String>,
    text: String,
}

impl Source {
    fn layer(&self) -> &str {
        self.module.first().map_or("", String::as_str)
    }

    fn is_face(&self) -> bool {
        self.path.file_name().is_some_and(|n| n == "mod.rs")
    }

    fn name(&self) -> String {
        self.path
            .strip_prefix(repo().join("src"))
            .unwrap()
            .display()
            .to_string()
    }
}

fn sources() -> Vec<Source> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }
    let src = repo().join("src");
    let mut paths = Vec::new();
    walk(&src, &mut paths);
    paths.sort();
    paths
        .into_iter()
        .map(|path| {
            let relative = path.strip_prefix(&src).unwrap().with_extension("");
            let mut module: Vec<String> = relative
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            if module.last().is_some_and(|m| m == "mod") {
                module.pop();
            }
            // The binary's modules: src/main.rs is the command line's root.
            if module == ["main"] {
                module = vec!["cli".to_string()];
            }
            let text = std::fs::read_to_string(&path).unwrap();
            Source { path, module, text }
        })
        .collect()
}

/// The code of a file without its comments and string literals' contents.
fn code(text: &str) -> String {
    text.lines()
        .map(|line| match line.find("//") {
            Some(k) => &line[..k],
            None => line,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every module path a file refers to: `use` trees (with `super::` and `self::` made absolute)
/// and `crate::…` paths in code, as lists of segments.
fn references(source: &Source) -> Vec<Vec<String>> {
    let code = code(&source.text);
    // `super` of a file's module is its parent module; of a face's, the face's parent.
    let own: Vec<String> = source.module.clone();
    let absolute = |path: &str| -> Option<Vec<String>> {
        let mut segments: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
        let mut base: Vec<String> = match segments.first().copied() {
            Some("crate") => {
                segments.remove(0);
                Vec::new()
            }
            Some("super") | Some("self") => own.clone(),
            _ => return None,
        };
        while let Some(&first) = segments.first() {
            match first {
                "super" => {
                    base.pop();
                    segments.remove(0);
                }
                "self" => {
                    segments.remove(0);
                }
                _ => break,
            }
        }
        base.extend(segments.iter().map(|s| s.to_string()));
        Some(base)
    };
    let mut found = Vec::new();
    // `use` statements (at the start of a line), their braces expanded.
    let mut statement: Option<String> = None;
    for line in code.lines() {
        let trimmed = line.trim_start();
        if statement.is_none() {
            let body = ["use ", "pub use ", "pub(crate) use ", "pub(super) use "]
                .iter()
                .find_map(|start| trimmed.strip_prefix(start));
            match body {
                Some(body) => statement = Some(String::from(body)),
                None => continue,
            }
        } else if let Some(open) = statement.as_mut() {
            open.push_str(trimmed);
        }
        if let Some(done) = statement.as_ref().filter(|s| s.contains(';')) {
            // Renames (`a::b as c`) leave the path; whitespace goes.
            let mut tokens = done[..done.find(';').unwrap()].split_whitespace();
            let mut tree = String::new();
            while let Some(token) = tokens.next() {
                if token == "as" {
                    let renamed = tokens.next().unwrap_or_default();
                    // `as c,` or `as c}` keep what follows the name.
                    tree.push_str(
                        renamed.trim_start_matches(|c: char| c.is_alphanumeric() || c == '_'),
                    );
                } else {
                    tree.push_str(token);
                }
            }
            for path in expand(&tree) {
                if let Some(absolute) = absolute(&path) {
                    found.push(absolute);
                }
            }
            statement = None;
        }
    }
    // Paths written out in code.
    for (k, _) in code.match_indices("crate::") {
        let path: String = code[k..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
            .collect();
        if let Some(absolute) = absolute(path.trim_end_matches(':')) {
            found.push(absolute);
        }
    }
    // A path named in a `use` and again in code counts once.
    found.sort();
    found.dedup();
    found
}

/// `a::{b, c::{d, e}}` → `a::b`, `a::c::d`, `a::c::e` (`self` inside braces is the prefix).
fn expand(tree: &str) -> Vec<String> {
    let Some(open) = tree.find('{') else {
        return vec![tree.to_string()];
    };
    let prefix = &tree[..open];
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (k, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..k]);
                start = k + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts
        .into_iter()
        .filter(|p| !p.is_empty())
        .flat_map(|part| {
            if part == "self" {
                vec![prefix.trim_end_matches("::").to_string()]
            } else {
                expand(&format!("{prefix}{part}"))
            }
        })
        .collect()
}

/// The file that defines what `path` names: through faces' `pub use` to the file of the item.
fn resolve(path: &[String], sources: &[Source]) -> Option<usize> {
    let module_of = |path: &[String]| sources.iter().position(|s| s.module == path);
    // The longest prefix that is a module.
    let (k, index) = (1..=path.len())
        .rev()
        .find_map(|k| module_of(&path[..k]).map(|i| (k, i)))?;
    let source = &sources[index];
    if k == path.len() || !source.is_face() {
        return Some(index);
    }
    // A name the face re-exports from one of its children.
    let name = &path[k];
    for line in code(&source.text).split(';') {
        let line: String = line.chars().filter(|c| !c.is_whitespace()).collect();
        let Some(tree) = line.strip_prefix("pubuse") else {
            continue;
        };
        for exported in expand(tree) {
            let segments: Vec<String> = exported.split("::").map(str::to_string).collect();
            if segments.last() == Some(name) {
                let mut target = path[..k].to_vec();
                target.extend(segments);
                target.extend(path[k + 1..].iter().cloned());
                return resolve(&target, sources);
            }
        }
    }
    Some(index)
}

/// Every import from a layer above, and every word the physics core may not use.
fn layer_violations(sources: &[Source]) -> Vec<String> {
    let mut wrong = Vec::new();
    for source in sources {
        let layer = source.layer();
        if layer == "lib" {
            continue;
        }
        for reference in references(source) {
            let Some(target) = reference.first() else {
                continue;
            };
            if target != layer
                && LAYERS.contains(&target.as_str())
                && !allowed(layer).contains(&target.as_str())
            {
                wrong.push(format!(
                    "{} ({layer}) imports {}",
                    source.name(),
                    reference.join("::")
                ));
            }
        }
        if layer == "physics" {
            for word in [
                "rerun",
                "clap",
                "std::fs",
                "println!",
                "eprintln!",
                "print!(",
                "eprint!(",
                "std::io::stdout",
                "std::io::stderr",
                "anyhow",
            ] {
                if source.text.contains(word) {
                    wrong.push(format!("{} (physics) mentions {word}", source.name()));
                }
            }
        }
        if layer == "scene" && (source.text.contains("rerun") || source.text.contains("clap")) {
            wrong.push(format!("{} (scene) mentions rerun or clap", source.name()));
        }
    }
    wrong
}

#[test]
fn layers_import_only_from_below_and_the_core_knows_no_rerun_no_command_line_and_no_io() {
    let sources = sources();
    assert!(sources.len() > 40, "read {} files of src", sources.len());
    let wrong = layer_violations(&sources);
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The file-level import graph, faces left out (they only re-export).
fn import_graph(sources: &[Source]) -> BTreeMap<usize, BTreeSet<usize>> {
    let mut graph: BTreeMap<usize, BTreeSet<usize>> = BTreeMap::new();
    for (i, source) in sources.iter().enumerate() {
        if source.is_face() {
            continue;
        }
        let targets = graph.entry(i).or_default();
        for reference in references(source) {
            if let Some(j) = resolve(&reference, sources) {
                if j != i && !sources[j].is_face() {
                    targets.insert(j);
                }
            }
        }
    }
    graph
}

/// A circle of the graph, if it has one, as the nodes along it.
fn circle(graph: &BTreeMap<usize, BTreeSet<usize>>) -> Option<Vec<usize>> {
    // Depth-first search for a back edge, keeping the path to report the circle.
    fn visit(
        node: usize,
        graph: &BTreeMap<usize, BTreeSet<usize>>,
        state: &mut BTreeMap<usize, u8>,
        path: &mut Vec<usize>,
    ) -> Option<Vec<usize>> {
        state.insert(node, 1);
        path.push(node);
        for &next in graph.get(&node).into_iter().flatten() {
            match state.get(&next).copied().unwrap_or(0) {
                1 => {
                    let start = path.iter().position(|&p| p == next).unwrap();
                    let mut circle = path[start..].to_vec();
                    circle.push(next);
                    return Some(circle);
                }
                0 => {
                    if let Some(circle) = visit(next, graph, state, path) {
                        return Some(circle);
                    }
                }
                _ => {}
            }
        }
        path.pop();
        state.insert(node, 2);
        None
    }
    let mut state = BTreeMap::new();
    for &node in graph.keys() {
        if state.get(&node).copied().unwrap_or(0) == 0 {
            if let Some(found) = visit(node, graph, &mut state, &mut Vec::new()) {
                return Some(found);
            }
        }
    }
    None
}

#[test]
fn no_two_files_import_each_other_in_a_circle() {
    let sources = sources();
    let graph = import_graph(&sources);
    if let Some(found) = circle(&graph) {
        let names: Vec<String> = found.iter().map(|&i| sources[i].name()).collect();
        panic!("import circle: {}", names.join(" → "));
    }
    // The graph is not empty: the references were found.
    assert!(graph.values().map(BTreeSet::len).sum::<usize>() > 100);
}

#[test]
fn faces_hold_only_mod_and_pub_use_and_files_stay_short() {
    let mut wrong = Vec::new();
    for source in sources() {
        let code = code(&source.text);
        if source.is_face() {
            // Statements, joined across lines: each must be a `mod` or a `pub use`.
            for statement in code.split(';') {
                let statement = statement
                    .lines()
                    .map(str::trim)
                    .filter(|l| !l.is_empty() && !l.starts_with("#["))
                    .collect::<Vec<_>>()
                    .join(" ");
                let ok = statement.is_empty()
                    || statement.starts_with("mod ")
                    || statement.starts_with("pub mod ")
                    || statement.starts_with("pub use ");
                if !ok {
                    wrong.push(format!("{}: {statement}", source.name()));
                }
            }
        }
        let lines = source.text.lines().count();
        let first_comment: String = source
            .text
            .lines()
            .take_while(|l| l.starts_with("//!"))
            .collect::<Vec<_>>()
            .join(" ");
        if lines > LONGEST_FILE && !first_comment.contains("One cohesive") {
            wrong.push(format!("{}: {lines} lines", source.name()));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn the_checks_find_what_they_look_for() {
    // The parser of use trees and the resolver, on a known file: the tree walk uses the
    // kernel's dispatch through two faces, and the build of the tree.
    let sources = sources();
    let walk = sources
        .iter()
        .find(|s| s.module == ["physics", "pairs", "tree", "walk"])
        .unwrap();
    let targets: BTreeSet<String> = references(walk)
        .iter()
        .filter_map(|r| resolve(r, &sources))
        .map(|i| sources[i].name())
        .collect();
    for expected in [
        "physics/pairs/kernel/dispatch.rs",
        "physics/pairs/tree/build.rs",
        "physics/pairs/tree/expansion.rs",
        "physics/pairs/sums.rs",
        "physics/vectors.rs",
    ] {
        assert!(targets.contains(expected), "{expected} not in {targets:?}");
    }
    assert_eq!(
        expand("a::{b,c::{d,e},self}"),
        ["a::b", "a::c::d", "a::c::e", "a"]
    );
    // A core file that imports the scene layer and prints, and two files that import each
    // other, are found.
    let src = repo().join("src");
    let fake = |module: &[&str], text: &str| Source {
        path: src.join(module.join("/") + ".rs"),
        module: module.iter().map(|s| s.to_string()).collect(),
        text: text.to_string(),
    };
    let wrong = layer_violations(&[fake(
        &["physics", "sketch"],
        "use crate::scene::Scene;\nfn f() { println!(\"x\"); }\n",
    )]);
    assert_eq!(
        wrong,
        [
            "physics/sketch.rs (physics) imports scene::Scene",
            "physics/sketch.rs (physics) mentions println!",
        ]
    );
    let pair = [
        fake(&["physics", "a"], "use super::b::B;\npub struct A;\n"),
        fake(
            &["physics", "b"],
            "use crate::physics::a::A;\npub struct B;\n",
        ),
    ];
    assert_eq!(circle(&import_graph(&pair)), Some(vec![0, 1, 0]));
}

/// Every package of the dependency tree with its features, as `cargo tree` resolves them for
/// `cargo run` (`no-dev`) or for `cargo test` (all edges).
fn resolved_features(edges: &str) -> BTreeMap<String, BTreeSet<String>> {
    let output = std::process::Command::new(env!("CARGO"))
        .args(["tree", "--offline", "--prefix", "none", "-e", edges])
        .args(["-f", "{p}|{f}"])
        .current_dir(repo())
        .output()
        .expect("cargo tree runs");
    assert!(
        output.status.success(),
        "cargo tree failed:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    // A package built for the host (a build script's dependency) and for the target may have
    // two feature sets: both are kept.
    let mut packages: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in String::from_utf8(output.stdout).unwrap().lines() {
        if let Some((package, features)) = line.trim_end_matches(" (*)").split_once('|') {
            packages
                .entry(package.to_string())
                .or_default()
                .insert(features.to_string());
        }
    }
    packages
}

/// The README's two commands share one build: a crate that the run and the tests both use is
/// compiled with the same features for both, so `scripts/test` after `cargo run --release`
/// compiles only the dev-dependencies and the tests (Cargo.toml aligns them).
#[test]
fn the_test_build_shares_the_run_build() {
    let run = resolved_features("no-dev");
    let test = resolved_features("normal,build,dev");
    assert!(run.keys().any(|p| p.starts_with("rerun v")), "{run:?}");
    let differing: Vec<String> = run
        .iter()
        .filter_map(|(package, features)| {
            let in_tests = test.get(package)?;
            (in_tests != features)
                .then(|| format!("{package}: run {features:?}, tests {in_tests:?}"))
        })
        .collect();
    assert!(
        differing.is_empty(),
        "the test build would recompile these with other features:\n{}",
        differing.join("\n")
    );
}
