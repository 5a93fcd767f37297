//! Learner update throughput over domain sizes and windows, for the f32
//! learner and the exact 8-bit one.
//!
//! One iteration feeds a batch of tuples with a known shift (32 for the f32
//! learner, one full batch of 256 for the 8-bit one) and flushes it;
//! throughput is in cell × window-cell × tuple triples. Data is built
//! outside the timed closure from fixed seeds. `cargo bench --bench learner`.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use diffeolab::diffeo::Diffeo;
use diffeolab::domain::Domain;
use diffeolab::estimator::{DdsEstimator, SearchWindow};
use diffeolab::estimator_u8::{BATCH, DdsEstimatorU8};
use std::time::Duration;

/// Benchmark `name` over every size and window: `make(domain, window)`
/// returns the tuples fed per iteration and the closure feeding them.
fn sizes(
    c: &mut Criterion,
    name: &str,
    make: impl Fn(Domain, SearchWindow) -> (usize, Box<dyn FnMut()>),
) {
    let mut group = c.benchmark_group(name);
    group
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    for side in [32usize, 64, 100, 200] {
        for window in [7usize, 15, 31] {
            if window > side {
                continue;
            }
            let d = Domain::new_2d(side, true, side, false);
            let w = SearchWindow {
                rows: window / 2,
                cols: window / 2,
            };
            let (tuples, mut feed) = make(d, w);
            group.throughput(Throughput::Elements((tuples * d.len() * w.cells()) as u64));
            group.bench_with_input(
                BenchmarkId::new(format!("{side}x{side}"), window),
                &window,
                |b, _| b.iter(&mut feed),
            );
        }
    }
    group.finish();
}

fn update(c: &mut Criterion) {
    sizes(c, "learner_update", |d, w| {
        let tuples = diffeolab::synthetic::pairs(&Diffeo::translation(d, 1, -1), 32, 5);
        let mut est = DdsEstimator::new(d, w, 1).expect("window fits");
        (
            tuples.len(),
            Box::new(move || {
                for (y0, y1) in &tuples {
                    est.update(0, y0, y1);
                }
                est.flush();
            }),
        )
    });
}

fn update_u8(c: &mut Criterion) {
    sizes(c, "learner_update_u8", |d, w| {
        let tuples = diffeolab::synthetic::pairs_u8(&Diffeo::translation(d, 1, -1), 16, 5);
        let mut est = DdsEstimatorU8::new(d, w, 1).expect("window fits");
        (
            BATCH,
            Box::new(move || {
                for k in 0..BATCH {
                    let (y0, y1) = &tuples[k % tuples.len()];
                    est.update(0, y0, y1);
                }
                est.flush();
            }),
        )
    });
}

criterion_group!(benches, update, update_u8);
criterion_main!(benches);
