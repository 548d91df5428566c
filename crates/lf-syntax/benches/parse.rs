//! Lexing, lex+parse and line-index throughput on a deterministic generated input of 10 MiB (lf-gen), plus
//! the corpus as a whole. Run with `cargo bench -p lf-syntax`.

// The allocator `lfc` ships with (see crates/lfc/src/main.rs): the figures are what users get.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;

const SIZE: usize = 10 << 20;

fn generated() -> String {
    lf_gen::state_machine("bench", SIZE, 42)
}

fn bench(c: &mut Criterion) {
    let text = generated();
    assert!(lf_syntax::parse(&text).diagnostics.is_empty());
    let mut group = c.benchmark_group("generated_10MiB");
    group.sample_size(10);
    group.throughput(Throughput::Bytes(text.len() as u64));
    group.bench_function("lex", |b| {
        b.iter(|| {
            black_box(lf_syntax::lexer::lex(black_box(&text)))
                .tokens
                .len()
        })
    });
    group.bench_function("lex_parse", |b| {
        b.iter(|| {
            black_box(lf_syntax::parse(black_box(&text)))
                .diagnostics
                .len()
        })
    });
    // Built for every buffer version an editor sends, before anything is analysed.
    group.bench_function("line_index", |b| {
        b.iter(|| lf_syntax::LineIndex::new(black_box(&text)).line_count())
    });
    group.finish();

    let corpus: Vec<String> = lf_test_support::corpus_lf_files("the_reference_platform")
        .iter()
        .filter_map(|p| std::fs::read_to_string(p).ok())
        .collect();
    let bytes: usize = corpus.iter().map(String::len).sum();
    let mut group = c.benchmark_group("corpus_11_files");
    group.throughput(Throughput::Bytes(bytes as u64));
    group.bench_function("lex_parse", |b| {
        b.iter(|| {
            corpus
                .iter()
                .map(|t| lf_syntax::parse(black_box(t)).diagnostics.len())
                .sum::<usize>()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
