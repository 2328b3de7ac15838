//! Criterion benches of the library's primitives: the same cases as `saddlepath bench`
//! (`saddlepath_cli::bench`), so the two report comparable medians.
//!
//! `cargo bench -p saddlepath-cli --bench primitives [-- FILTER]`; ids are `case/model/K`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, SamplingMode, criterion_main};
use saddlepath_cli::bench::{CaseKind, Prepared, specs};

/// Cases slower than this per run are sampled flat (one run per sample), so that criterion's
/// linear sampling does not multiply a slow case's time by 55.
const FLAT_SAMPLING_ABOVE: Duration = Duration::from_millis(20);

fn primitives(c: &mut Criterion) {
    for kind in CaseKind::ALL {
        let mut group = c.benchmark_group(kind.name());
        group
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2))
            .sample_size(20);
        for spec in specs(&[kind]) {
            let mut case = Prepared::new(spec).expect("benchmark inputs are valid");
            let once = std::time::Instant::now();
            black_box(case.run().expect("benchmark case runs"));
            if once.elapsed() > FLAT_SAMPLING_ABOVE {
                group.sampling_mode(SamplingMode::Flat).sample_size(10);
            }
            let id = BenchmarkId::new(spec.model.name(), spec.kernels);
            group.bench_function(id, |b| {
                b.iter(|| black_box(case.run().expect("benchmark case runs")));
            });
        }
        group.finish();
    }
}

mod group {
    #![allow(
        missing_docs,
        reason = "criterion_group! defines an undocumented pub fn"
    )]
    criterion::criterion_group!(benches, super::primitives);
}
criterion_main!(group::benches);
