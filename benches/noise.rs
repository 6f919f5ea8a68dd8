//! `cargo bench --bench noise`: the cost of one step with noise next to the deterministic
//! projected Euler step it extends, in the unit disk: at n = 3000 under the paper's interaction
//! (where the pair sum dominates) and at n = 100 000 without interaction (where the draws and
//! the wall's rule are all there is).

use confine::bench::uniform_disk;
use confine::physics::energy::Energy;
use confine::physics::geometry::{Contour, Domain, Role};
use confine::physics::integrator::{Integrator, Method};
use confine::physics::interaction::Interaction;
use confine::physics::Vec2;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::time::Duration;

fn steps(c: &mut Criterion) {
    let domain = Domain::new(vec![(Contour::circle(Vec2::zeros(), 1.0), Role::Outer)]).unwrap();
    let mut group = c.benchmark_group("one step");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(3));
    let free = Energy {
        interaction: Interaction::without_pairs(),
        ..Default::default()
    };
    for (what, n, energy) in [
        ("paper's interaction", 3000, Energy::default()),
        ("no interaction", 100_000, free),
    ] {
        group.throughput(Throughput::Elements(n as u64));
        for name in ["euler", "em-projected", "em-symmetrized", "em-half-space"] {
            let method = Method::from_name(name, 0.0, 0.0).unwrap();
            let mut pos = uniform_disk(n, 2);
            let mut stepper = Integrator::new(method, n, 1e-4).with_noise(&vec![1e-3; n], 1, 0);
            let mut t = 0.0;
            group.bench_function(BenchmarkId::new(format!("{name}, {what}"), n), |b| {
                b.iter(|| {
                    stepper.advance(&energy, &domain, t, &mut pos, 1e-4);
                    t += 1e-4;
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, steps);
criterion_main!(benches);
