//! Criterion benchmarks of the llama.cpp scorer (feature `llm`): one query of 10 carriers and
//! one of 4 rooms, each scored afresh (no memo). Needs a model:
//! `GODHS_BENCH_GGUF=$(godhs model fetch smollm2) cargo bench -p godhs-reason --features llm --bench lm`.
//! Target (issue 10): one query of up to 10 candidates in under 2 s on a 2-core machine.

use criterion::{criterion_group, criterion_main, Criterion};
use godhs_reason::LlamaScorer;
use godhs_reason::Reasoner;
use godhs_reason::{LmReasoner, LmSettings};

fn queries(c: &mut Criterion) {
    let path = std::env::var("GODHS_BENCH_GGUF").unwrap_or_else(|_| {
        eprintln!("set GODHS_BENCH_GGUF to a .gguf file (godhs model fetch smollm2 prints one)");
        std::process::exit(1)
    });
    let path = std::path::PathBuf::from(path);
    let carriers: Vec<(String, String)> = [
        "CounterTop",
        "DiningTable",
        "Fridge",
        "Sofa",
        "TVStand",
        "Dresser",
        "Bed",
        "ShelvingUnit",
        "Chair",
        "Sink",
    ]
    .iter()
    .enumerate()
    .map(|(i, l)| (format!("c{i}"), (*l).to_owned()))
    .collect();
    let rooms: Vec<(String, String)> = ["Kitchen", "LivingRoom", "Bedroom", "Bathroom"]
        .iter()
        .map(|t| ((*t).to_owned(), (*t).to_owned()))
        .collect();
    let mut g = c.benchmark_group("lm");
    g.sample_size(10);
    g.bench_function("sort_carriers_10", |b| {
        b.iter_batched(
            || LmReasoner::new(LlamaScorer::load(&path).unwrap(), LmSettings::default()),
            |r| r.sort_carriers("cell phone", "living room", &carriers).unwrap(),
            criterion::BatchSize::PerIteration,
        )
    });
    g.bench_function("sort_rooms_4", |b| {
        b.iter_batched(
            || LmReasoner::new(LlamaScorer::load(&path).unwrap(), LmSettings::default()),
            |r| r.sort_rooms("orange", &rooms).unwrap(),
            criterion::BatchSize::PerIteration,
        )
    });
    g.finish();
}

criterion_group!(benches, queries);
criterion_main!(benches);
