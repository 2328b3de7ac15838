//! Criterion benches of the library's primitives: the same cases as `saddlepath bench`
//! (`saddlepath_cli::bench`), so the two report comparable medians.
//!
//! `cargo bench -p saddlepath-cli --bench primitives [-- FILTER]`; ids are `case/model/K`
//! (`pipeline/dmp/10`). Criterion's automatic sampling switches to one run per sample for the
//! slow cases (K = 1000 pipelines, the dense channel).

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_main};
use saddlepath_cli::bench::{CaseKind, Prepared, specs};

fn primitives(c: &mut Criterion) {
    for kind in CaseKind::ALL {
        let mut group = c.benchmark_group(kind.name());
        group
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2))
            .sample_size(10);
        for spec in specs(&[kind]) {
            // Prepared on first use, so a filtered-out case costs nothing.
            let mut case: Option<Prepared> = None;
            let id = BenchmarkId::new(spec.model.name(), spec.kernels);
            group.bench_function(id, |b| {
                let case = case.get_or_insert_with(|| {
                    Prepared::new(spec).expect("benchmark inputs are valid")
                });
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
