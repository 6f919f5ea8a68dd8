//! `cargo bench --bench recording`: what one logged frame of a large run costs the simulator, at
//! n = 10⁵ and 10⁶ in the unit disk, with every particle shown and with `--display-points`
//! subsets: the positions and halos logged by the recorder, then encoded by the file sink and
//! written (to /dev/null, so that the disk's speed is left out), waited for with a blocking flush.

use confine::bench::uniform_disk;
use confine::output::{RecorderOptions, RerunRecorder, APP_ID};
use confine::physics::contact::ContactTracker;
use confine::physics::observer::{Frame, Observer, RunInfo};
use confine::physics::Forces;
use confine::scene::{catalog, Overrides};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::time::Duration;

fn frames(c: &mut Criterion) {
    let mut group = c.benchmark_group("one logged frame");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(4));
    for n in [100_000, 1_000_000] {
        let overrides = Overrides {
            n: Some(n),
            ..Overrides::default()
        };
        let scene = catalog::load("disk-large")
            .unwrap()
            .into_scene(&overrides)
            .unwrap();
        let pos = uniform_disk(n, 1);
        let forces = Forces::zeros(n);
        let mut contacts = ContactTracker::new();
        contacts.update(&scene.setup.domain, &pos, &forces);
        group.throughput(Throughput::Elements(n as u64));
        for shown in [None, Some(100_000), Some(10_000)] {
            if shown.is_some_and(|most| most >= n) {
                continue;
            }
            let rec = rerun::RecordingStreamBuilder::new(APP_ID)
                .save("/dev/null")
                .unwrap();
            let options = RecorderOptions {
                display_points: shown,
                ..RecorderOptions::default()
            };
            let mut recorder = RerunRecorder::new(rec.clone(), &scene, options);
            recorder
                .start(&RunInfo {
                    initial: &pos,
                    steps: 1,
                })
                .unwrap();
            let label = match shown {
                None => "every particle".to_string(),
                Some(most) => format!("--display-points {most}"),
            };
            let mut step = 0;
            group.bench_function(BenchmarkId::new(label, n), |b| {
                b.iter(|| {
                    step += 1;
                    recorder
                        .frame(&Frame {
                            step,
                            time: step as f64,
                            energy: 1.0,
                            energy_change: Some(0.0),
                            energy_rose: false,
                            on_boundary: contacts.on_boundary(),
                            projected: 0,
                            positions: Some(&pos),
                            current: &pos,
                            forces: &forces,
                            contacts: &contacts,
                            closest_distance: 1e-3,
                            max_displacement: 1e-4,
                            step_taken: 1.0,
                            rejected: 0,
                            located: Default::default(),
                            warning: None,
                        })
                        .unwrap();
                    rec.flush_blocking().unwrap();
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, frames);
criterion_main!(benches);
