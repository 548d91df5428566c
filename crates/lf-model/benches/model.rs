//! Throughput of the compiled-model paths on real files: lowering + writing, reading,
//! decompiling, and `.bundle` write/read. Run with `cargo bench -p lf-model`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use lf_model::bundle::{self, BundleContents, Limits};
use std::path::PathBuf;

fn corpus() -> PathBuf {
    lf_test_support::corpus_root()
}

fn plug_in() -> String {
    std::fs::read_to_string(corpus().join(
        "the_reference_platform/2_RIDE/statemachines/bundles/ride_tutorial/sources/plug_in.lf",
    ))
    .expect("corpus file")
}

fn measure_beer() -> BundleContents {
    let dir = corpus().join("measure_beer/5.3.0/extracted");
    let manifest =
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).expect("manifest"))
            .expect("manifest JSON");
    let mut state_machines = Vec::new();
    for name in ["fe_lib_weight__wait", "measure_beer"] {
        let path = dir.join(format!("statemachines/{name}.json"));
        state_machines.push((
            name.to_string(),
            std::fs::read(path).expect("state machine"),
        ));
    }
    let resources = lf_model::folder::resources(&dir.join("resources")).expect("resources");
    BundleContents {
        manifest,
        state_machines,
        resources,
    }
}

fn benches(c: &mut Criterion) {
    let source = plug_in();
    let parse = lf_syntax::parse(&source);
    let mut group = c.benchmark_group("plug_in.lf");
    group.throughput(Throughput::Bytes(source.len() as u64));
    group.bench_function("lower+to_json", |b| {
        b.iter(|| lf_model::to_json(&lf_model::lower(&parse.file, &source).expect("lowers")))
    });
    let json = lf_model::to_json(&lf_model::lower(&parse.file, &source).expect("lowers"));
    group.bench_function("from_json", |b| {
        b.iter(|| lf_model::from_json(json.as_bytes()).expect("reads"))
    });
    let root = lf_model::from_json(json.as_bytes()).expect("reads");
    group.bench_function("decompile", |b| {
        b.iter(|| lf_model::decompile(&root, "plug_in").expect("decompiles"))
    });
    group.finish();

    let contents = measure_beer();
    let bytes = bundle::write(&contents).expect("writes");
    let mut group = c.benchmark_group("measure_beer.bundle");
    group.throughput(Throughput::Bytes(bytes.len() as u64));
    group.bench_function("write", |b| {
        b.iter(|| bundle::write(&contents).expect("writes"))
    });
    group.bench_function("read", |b| {
        b.iter(|| bundle::read(&bytes, &Limits::default()).expect("reads"))
    });
    group.finish();
}

criterion_group!(model, benches);
criterion_main!(model);
