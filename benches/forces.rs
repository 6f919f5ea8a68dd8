//! `cargo bench`: pair interactions per second of the direct kernels and of every interaction
//! law's, and particles per second of the tree code and of every law's fast summation, each
//! against the naive double loop (or the paper's law) measured in the same run. The fast
//! summations' errors against the direct sum are printed before their timings.

use confine::bench::{
    benchmark_laws, fast_summation_of, rms_pair_force_error, sample_targets, uniform_disk,
};
use confine::physics::energy::{naive_energy_and_forces, Energy};
use confine::physics::interaction::Interaction;
use confine::physics::pairs::tree::{self, KeptTree, TreeParams};
use confine::physics::pairs::Kernel;
use confine::physics::pairs::KernelChoice;
use confine::physics::Positions;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;

fn direct(c: &mut Criterion) {
    let mut group = c.benchmark_group("direct pair interactions");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(3));
    let energy = Energy::default();
    for n in [3000usize, 16384] {
        let pos = uniform_disk(n, 1);
        group.throughput(Throughput::Elements((n * (n - 1)) as u64));
        group.bench_with_input(BenchmarkId::new("naive double loop", n), &pos, |b, pos| {
            b.iter(|| black_box(naive_energy_and_forces(&energy, pos)))
        });
        let mut choices: Vec<(String, KernelChoice)> = Kernel::available()
            .into_iter()
            .map(|k| (k.name().to_string(), KernelChoice::PerTarget(k)))
            .collect();
        choices.push(("best, each pair once".to_string(), KernelChoice::Best));
        for (name, choice) in choices {
            let mut force = Positions::zeros(n);
            group.bench_with_input(BenchmarkId::new(name, n), &pos, |b, pos| {
                b.iter(|| black_box(energy.evaluate_with(choice, 0.0, pos, &mut force, true)))
            });
        }
        // Forces alone, as three of the four RK4 stages evaluate them.
        let mut force = Positions::zeros(n);
        group.bench_with_input(
            BenchmarkId::new("best, each pair once, forces only", n),
            &pos,
            |b, pos| {
                b.iter(|| {
                    black_box(energy.evaluate_with(KernelChoice::Best, 0.0, pos, &mut force, false))
                })
            },
        );
    }
    group.finish();
}

fn tree_code(c: &mut Criterion) {
    let mut group = c.benchmark_group("tree particles");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    let kernel = Kernel::best();
    for n in [10_000usize, 100_000, 1_000_000] {
        let pos = uniform_disk(n, 2);
        let params = TreeParams::default();
        let targets = sample_targets(n, 2000);
        let reference = tree::direct_sums_for(&pos, &targets, kernel);
        let error = tree::rms_force_error(
            &tree::sums(&pos, params, kernel, false),
            &targets,
            &reference,
        );
        eprintln!(
            "tree n = {n}, θ = {}: rms force error {error:.2e} on {} sampled targets",
            params.theta,
            targets.len()
        );
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::new("tree", n), &pos, |b, pos| {
            b.iter(|| black_box(tree::sums(pos, params, kernel, false)))
        });
        // An RK4 stage's evaluation: the tree the one before built, refitted.
        let mut kept = KeptTree::default();
        tree::sums_keeping(&mut kept, &pos, params, kernel, false);
        group.bench_with_input(BenchmarkId::new("tree kept", n), &pos, |b, pos| {
            b.iter(|| black_box(tree::sums_keeping(&mut kept, pos, params, kernel, false)))
        });
        if n <= 10_000 {
            // The naive loop at the same n, in particles per second, for the ratio.
            group.bench_with_input(BenchmarkId::new("naive double loop", n), &pos, |b, pos| {
                b.iter(|| black_box(naive_energy_and_forces(&Energy::default(), pos)))
            });
        }
    }
    group.finish();
}

/// Every law's direct sum at n = 3000, forces alone (three of the four RK4 stages), by the
/// fastest kernel, with the naive loop of the same law for the ratio; the paper's law is the
/// first row.
fn laws(c: &mut Criterion) {
    let mut group = c.benchmark_group("law pair interactions");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(2));
    let n = 3000;
    let pos = uniform_disk(n, 1);
    group.throughput(Throughput::Elements((n * (n - 1)) as u64));
    for law in benchmark_laws() {
        let energy = Energy {
            interaction: Interaction::single(law),
            ..Default::default()
        };
        let name = law.formula();
        group.bench_with_input(
            BenchmarkId::new(format!("{name}, naive"), n),
            &pos,
            |b, pos| b.iter(|| black_box(naive_energy_and_forces(&energy, pos))),
        );
        let mut force = Positions::zeros(n);
        group.bench_with_input(BenchmarkId::new(name, n), &pos, |b, pos| {
            b.iter(|| black_box(energy.evaluate(0.0, pos, &mut force, false)))
        });
    }
    group.finish();
}

/// Every law's fast summation at n = 10⁵ (forces alone), its rms force error against the direct
/// sum on 1000 sampled targets printed first.
fn fast_laws(c: &mut Criterion) {
    let mut group = c.benchmark_group("law fast summation particles");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    let n = 100_000;
    let pos = uniform_disk(n, 2);
    let targets = sample_targets(n, 1000);
    group.throughput(Throughput::Elements(n as u64));
    for law in benchmark_laws() {
        let (summation, method) = fast_summation_of(&law);
        let energy = Energy {
            interaction: Interaction::single(law),
            summation,
            ..Default::default()
        };
        let mut force = Positions::zeros(n);
        energy.evaluate(0.0, &pos, &mut force, false);
        let error = rms_pair_force_error(&energy, &pos, &targets, &force);
        eprintln!(
            "{}, {method}, n = {n}: rms force error {:.2e} on {} sampled targets",
            law.formula(),
            error,
            targets.len()
        );
        group.bench_with_input(
            BenchmarkId::new(format!("{}, {method}", law.formula()), n),
            &pos,
            |b, pos| b.iter(|| black_box(energy.evaluate(0.0, pos, &mut force, false))),
        );
    }
    group.finish();
}

criterion_group!(benches, direct, tree_code, laws, fast_laws);
criterion_main!(benches);
