//! Issue 8: the model reader takes a byte-order mark, and a build whose
//! signatures in all exceed the memory budget is refused before sampling
//! (the cap was per pair: 1600 legal pairs at dt 1e-4 aborted on allocation).

use convo_models::{build_model, parse_model, read_model_file, BuildOptions, Format, ModelError, TailChoice};

/// One state, `n` inputs and `n` outputs, every pair present.
fn wide_model(n: usize) -> String {
    let names = |p: &str| (0..n).map(|i| format!("{{\"name\": \"{p}{i}\"}}")).collect::<Vec<_>>().join(", ");
    let ones = |rows: usize, cols: usize| {
        let row = format!("[{}]", vec!["1.0"; cols].join(", "));
        format!("[{}]", vec![row; rows].join(", "))
    };
    format!(
        "{{\"name\": \"wide\", \"dt\": 0.02, \"inputs\": [{}], \"outputs\": [{}], \"states\": [\"x\"], \
         \"a\": [[-1.0]], \"b\": {}, \"c\": {}, \"d\": {}}}",
        names("u"),
        names("y"),
        ones(1, n),
        ones(n, 1),
        ones(n, n)
    )
}

#[test]
fn signatures_over_the_memory_budget_in_all_are_refused_before_sampling() {
    let model = parse_model(&wide_model(40), Format::Json, "wide.json").unwrap();
    // 1600 pairs × ~8e5 samples × 8 bytes ≈ 10 GB, each pair far below the per-pair cap.
    let opts = BuildOptions { dt: Some(5e-5), tail: TailChoice::None, ..BuildOptions::default() };
    let Err(e) = build_model(&model, &opts) else { panic!("built") };
    assert!(matches!(e, ModelError::Budget(_)), "{e}");
    let cause = std::error::Error::source(&e).unwrap().to_string();
    assert!(cause.contains("memory budget") && cause.contains("bytes ("), "{cause}");
    // With a modal tail the whole horizon is sampled: 1600 pairs × 1.2e6 cycles × 3 numbers.
    let opts = BuildOptions { dt: Some(5e-4), ..BuildOptions::default() };
    let Err(e) = build_model(&model, &opts) else { panic!("built") };
    assert!(matches!(e, ModelError::Budget(_)), "{e}");
    let cause = std::error::Error::source(&e).unwrap().to_string();
    assert!(cause.contains("memory budget") && cause.contains("exact kernels over the horizon"), "{cause}");
    // The same model at an ordinary cycle builds (FIR-only, whose sampling stops where the
    // mode has settled: a tail build samples the whole horizon, 1600 × 12 000 cycles here).
    let opts = BuildOptions { dt: Some(0.05), tail: TailChoice::None, ..BuildOptions::default() };
    assert_eq!(build_model(&model, &opts).unwrap().set.signatures.len(), 1600);
}

#[test]
fn a_model_file_with_a_byte_order_mark_reads() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("m.json");
    let mut bytes = b"\xef\xbb\xbf".to_vec();
    bytes.extend(wide_model(1).into_bytes());
    std::fs::write(&p, bytes).unwrap();
    assert_eq!(read_model_file(&p).unwrap().name(), "wide");
    // A folder or a device is refused by what it is, not read.
    let e = read_model_file(std::path::Path::new("/dev/zero.json"));
    assert!(e.is_err());
    let folder = dir.path().join("f.json");
    std::fs::create_dir(&folder).unwrap();
    assert!(read_model_file(&folder).unwrap_err().to_string().contains("a folder"));
}
