//! The rooflines' counts against the machine code: `scripts/count-kernel-ops`, run on the built
//! binary, must find in the kernels' inner loops the vector operations, class by class, that
//! `confine bench` reckons its rooflines with, so that a changed kernel cannot leave a stale
//! roofline.

use confine::bench::roofline::{
    Count, CLASSES, COUNTED_LAWS, EACH_PAIR_ONCE, EACH_PAIR_ONCE_FORCES, NEAR_FIELD_PAIRS,
    NEAR_FIELD_PAIRS_FORCES, PER_TARGET, SPACE_EACH_PAIR_ONCE, SPACE_EACH_PAIR_ONCE_FORCES,
    SPACE_PER_TARGET, SPACE_PER_TARGET_FORCES,
};
use std::process::Command;

/// The operations per block by class (the rooflines' classes, then "other") that the script
/// reports for the loops of `kernel` with `sums`.
fn counted(report: &str, kernel: &str, sums: &str) -> Vec<[f64; CLASSES + 1]> {
    report
        .lines()
        .filter(|l| l.starts_with(kernel) && l.contains(sums))
        .filter_map(|l| {
            let (_, after) = l.split_once(" vector operations (")?;
            let (classes, _) = after.split_once(')')?;
            let numbers: Vec<f64> = classes
                .split(", ")
                .filter_map(|c| c.rsplit_once(' ')?.1.parse().ok())
                .collect();
            numbers.try_into().ok()
        })
        .collect()
}

/// A count as the script reports it, with no operation outside the counted classes.
fn classes(count: &Count) -> [f64; CLASSES + 1] {
    std::array::from_fn(|k| count.per_class.get(k).copied().unwrap_or(0.0))
}

#[test]
fn the_rooflines_count_the_operations_the_kernels_issue() {
    let output = Command::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scripts/count-kernel-ops"
    ))
    .arg(env!("CARGO_BIN_EXE_confine"))
    .output()
    .expect("scripts/count-kernel-ops runs (python3 and objdump)");
    let report = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{report}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    // Every loop of `kernels` with `sums` must take one of `counts`, and with `every_count`
    // each of them must be found; otherwise at least the first.
    let check = |kernels: &[&str], sums: &str, counts: &[Count], every_count: bool| {
        let found: Vec<[f64; CLASSES + 1]> = kernels
            .iter()
            .flat_map(|k| counted(&report, k, sums))
            .collect();
        let wanted: Vec<[f64; CLASSES + 1]> = counts.iter().map(classes).collect();
        assert!(
            !found.is_empty(),
            "no {kernels:?} {sums} loop in:\n{report}"
        );
        let message =
            format!("{kernels:?} {sums}: counted {found:?}, the rooflines take {wanted:?}");
        if every_count {
            assert!(found.iter().all(|f| wanted.contains(f)), "{message}");
            assert!(wanted.iter().all(|w| found.contains(w)), "{message}");
        } else {
            assert!(found.contains(&wanted[0]), "{message}");
        }
    };
    // Every loop of the tiles, off the diagonal and on it, main loops and tails; the rows
    // serve the direct sum's tiles in the plane and in space and the tree's near-field tile.
    check(
        &["avx512_tile"],
        "forces only",
        &[EACH_PAIR_ONCE_FORCES],
        true,
    );
    check(&["avx512_tile"], "with energy", &[EACH_PAIR_ONCE], true);
    check(
        &["avx512_near_tile"],
        "forces only",
        &[NEAR_FIELD_PAIRS_FORCES],
        true,
    );
    check(
        &["avx512_near_tile"],
        "with energy",
        &[NEAR_FIELD_PAIRS],
        true,
    );
    check(
        &["avx512_space_tile"],
        "forces only",
        &[SPACE_EACH_PAIR_ONCE_FORCES],
        true,
    );
    check(
        &["avx512_space_tile"],
        "with energy",
        &[SPACE_EACH_PAIR_ONCE],
        true,
    );
    check(
        &["avx512_rows"],
        "forces only",
        &[
            EACH_PAIR_ONCE_FORCES,
            NEAR_FIELD_PAIRS_FORCES,
            SPACE_EACH_PAIR_ONCE_FORCES,
        ],
        true,
    );
    check(
        &["avx512_rows"],
        "with energy",
        &[EACH_PAIR_ONCE, NEAR_FIELD_PAIRS, SPACE_EACH_PAIR_ONCE],
        true,
    );
    // The per-target kernel also has the tree's one-Newton-step versions.
    check(&["avx512_sums"], "with energy", &[PER_TARGET], false);
    // In space, also the weighted versions of the interpolation treecode's far field.
    check(
        &["avx512_space_sums"],
        "with energy",
        &[SPACE_PER_TARGET],
        false,
    );
    check(
        &["avx512_space_sums"],
        "forces only",
        &[SPACE_PER_TARGET_FORCES],
        false,
    );
    // The counted laws: the main loop (two blocks a turn) of each instance, per target without
    // weights in the plane and in space and each pair once in the plane, forces only and with
    // the energy's sums.
    for (terms, counts) in COUNTED_LAWS {
        for (k, (stats, sums)) in [("false", "forces only"), ("true", "with energy")]
            .into_iter()
            .enumerate()
        {
            for (kernel, count) in [
                (
                    format!("avx512_law_sums_in<{terms}, 2, {stats}, false>"),
                    counts.per_target[k],
                ),
                (
                    format!("avx512_law_tile<{terms}, {stats}>"),
                    counts.each_pair_once[k],
                ),
                (
                    format!("avx512_law_sums_in<{terms}, 3, {stats}, false>"),
                    counts.in_space[k],
                ),
            ] {
                let main: Vec<[f64; CLASSES + 1]> = report
                    .lines()
                    .filter(|l| l.starts_with(&format!("{kernel} {sums} blocks per iteration 2:")))
                    .flat_map(|l| counted(l, &kernel, sums))
                    .collect();
                assert!(!main.is_empty(), "no main loop of {kernel} in:\n{report}");
                assert!(
                    main.iter().all(|m| *m == classes(&count)),
                    "{kernel} {sums}: counted {main:?}, the roofline takes {:?}",
                    classes(&count)
                );
            }
        }
    }
    // The laws that branch are reported as such, not counted.
    assert!(
        report
            .lines()
            .any(|l| l.starts_with("avx512_law_tile<RieszTerms<ExactPower>")
                && l.ends_with("branching: uncounted")),
        "{report}"
    );
}

/// `--loop PREFIX` prints the one loop whose report line starts with PREFIX, as instructions a
/// scheduling model reads (no addresses, no closing branch): the paper's forces-only tile, four
/// targets by two blocks a turn, holds its eight `vrsqrt14pd`; a prefix no loop has is refused.
#[test]
fn count_kernel_ops_prints_the_loop_a_report_line_names() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/count-kernel-ops");
    let run = |prefix: &str| {
        Command::new(script)
            .args(["--loop", prefix, env!("CARGO_BIN_EXE_confine")])
            .output()
            .expect("scripts/count-kernel-ops runs (python3 and objdump)")
    };
    let output = run("avx512_tile  forces only blocks per iteration 8");
    let listing = String::from_utf8_lossy(&output.stdout);
    assert!(output.status.success(), "{listing}");
    let roots = listing
        .lines()
        .filter(|l| l.starts_with("vrsqrt14pd"))
        .count();
    assert_eq!(roots, 8, "{listing}");
    // No address ("4a3f0:"), no jump and no symbol in angle brackets: objdump's decoration.
    assert!(
        listing
            .lines()
            .all(|l| !l.contains(':') && !l.starts_with('j') && !l.contains('<')),
        "{listing}"
    );
    let missing = run("no such kernel");
    assert!(!missing.status.success());
    assert!(
        String::from_utf8_lossy(&missing.stderr).contains("no loop's report starts with"),
        "{}",
        String::from_utf8_lossy(&missing.stderr)
    );
}
