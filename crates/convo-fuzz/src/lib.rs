//! # convo-fuzz — a seeded mutation fuzzer over every parser of outside data
//!
//! Stable Rust, no instrumentation: each [`Target`] is a parser convo runs
//! on data it did not write — model files, set manifests with `kernels.bin`
//! and `kernels.csv`, CSV input series and step-response files, channel
//! files, flight configurations and input mappings, library indexes, UDP
//! input and command packets. Its corpus is the real example files of the
//! repository (and a set and a library made from them). Each execution takes
//! one corpus entry, applies 1 to 8 random mutations ([`mutate`]: bit flips,
//! byte and block deletions, insertions, duplications, and splices of tokens
//! that broke parsers before — `1e308`, `NaN`, `2305843009213694076`, an
//! unclosed quote, a byte-order mark, 300 digits, control characters) and runs
//! the parser under `catch_unwind`.
//!
//! A **finding** is a panic (any: index out of range, capacity overflow,
//! arithmetic overflow in debug builds) or an execution slower than
//! [`SLOW`]. An execution still running after [`HANG`] is a hang: a
//! watchdog thread prints the target and the input, writes the input to
//! `convo-fuzz-hang.bin` in the temporary folder and ends the process with
//! status 3. Errors are the expected outcome and are not findings.
//!
//! The memory budget is lowered to [`FUZZ_MEMORY_BUDGET`] for the run
//! (`CONVO_MEMORY_BUDGET`), so that a mutated size the budget admits cannot
//! allocate gigabytes, and the budget's own refusals are exercised.
//!
//! Runs are reproducible: the same seed and duration give the same inputs
//! (the number of executions in a time budget varies with the machine).

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The memory budget during a fuzz run (set before the first budget check).
pub const FUZZ_MEMORY_BUDGET: &str = "64M";
/// An execution slower than this is a finding.
pub const SLOW: Duration = Duration::from_secs(2);
/// An execution running this long is a hang (the watchdog ends the process).
pub const HANG: Duration = Duration::from_secs(20);

/// The execution in progress, for the watchdog: its start, target and input.
static CURRENT: std::sync::Mutex<Option<(Instant, &'static str, Vec<u8>)>> = std::sync::Mutex::new(None);

fn watchdog() {
    static STARTED: std::sync::Once = std::sync::Once::new();
    STARTED.call_once(|| {
        std::thread::spawn(|| loop {
            std::thread::sleep(Duration::from_millis(200));
            let guard = CURRENT.lock().unwrap_or_else(|e| e.into_inner());
            if let Some((t0, name, input)) = guard.as_ref() {
                if t0.elapsed() > HANG {
                    let file = std::env::temp_dir().join("convo-fuzz-hang.bin");
                    let _ = std::fs::write(&file, input);
                    eprintln!(
                        "hang: target {name} ran {:?} on the input written to {} ({:?})",
                        t0.elapsed(),
                        file.display(),
                        String::from_utf8_lossy(&input[..input.len().min(400)])
                    );
                    std::process::exit(3);
                }
            }
        });
    });
}

/// Tokens spliced into inputs: values and shapes that broke parsers before.
const TOKENS: &[&[u8]] = &[
    b"1e308", b"-1e308", b"1e-300", b"5e-324", b"NaN", b"inf", b"-0", b"0", b"-1",
    b"2305843009213694076", b"18446744073709551615", b"1000000000000", b"1e20",
    b"\"", b"\"\"", b",", b"\n", b"\r\n", b"->", b"=", b"[", b"]", b"{", b"}", b"[[pairs]]",
    b"\xef\xbb\xbf", b"\x1b[2J", b"\x00", b"\xff\xfe",
    b"99999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999999",
];

/// Applies 1 to 8 random mutations to `input`.
pub fn mutate(rng: &mut StdRng, input: &mut Vec<u8>) {
    for _ in 0..rng.random_range(1..=8) {
        let len = input.len();
        match rng.random_range(0..7) {
            0 if len > 0 => {
                let i = rng.random_range(0..len);
                input[i] ^= 1 << rng.random_range(0..8);
            }
            1 if len > 0 => {
                let i = rng.random_range(0..len);
                let n = rng.random_range(1..=(len - i).min(64));
                input.drain(i..i + n);
            }
            2 => {
                let i = rng.random_range(0..=len);
                let t = TOKENS[rng.random_range(0..TOKENS.len())];
                input.splice(i..i, t.iter().copied());
            }
            3 if len > 0 => {
                // Replace a number-like run with a token.
                let i = rng.random_range(0..len);
                let mut j = i;
                while j < len && (input[j].is_ascii_alphanumeric() || b".-+".contains(&input[j])) {
                    j += 1;
                }
                let t = TOKENS[rng.random_range(0..TOKENS.len())];
                input.splice(i..j, t.iter().copied());
            }
            4 if len > 0 => {
                // Duplicate a block (lines, rows, table entries).
                let i = rng.random_range(0..len);
                let n = rng.random_range(1..=(len - i).min(256));
                let block: Vec<u8> = input[i..i + n].to_vec();
                let at = rng.random_range(0..=len);
                input.splice(at..at, block);
            }
            5 if len > 0 => input.truncate(rng.random_range(0..len)),
            _ => {
                let i = rng.random_range(0..=len);
                input.insert(i, rng.random());
            }
        }
    }
}

/// A parser run on one input: `true` if it accepted it, `false` if it refused it with an error.
pub type Run = Box<dyn FnMut(&[u8]) -> bool>;

/// One parser and its corpus.
pub struct Target {
    /// Name, for `--target` and the report.
    pub name: &'static str,
    /// The real files it starts from.
    pub corpus: Vec<Vec<u8>>,
    /// Runs the parser on one input; an `Err` is an expected outcome.
    pub run: Run,
}

/// What a run found.
#[derive(Debug, Default)]
pub struct Report {
    /// Executions made.
    pub executions: u64,
    /// Inputs the parser accepted (the rest were refused with an error).
    pub accepted: u64,
    /// Findings: the target, what happened, and the input (lossy text, cut to 200 bytes).
    pub findings: Vec<(String, String, String)>,
}

/// Lowers the memory budget for the run; call before anything else of convo
/// (the budget is read once). Returns the budget in force.
pub fn init() -> convo_budget::Budget {
    std::env::set_var(convo_budget::MEMORY_ENV, FUZZ_MEMORY_BUDGET);
    convo_budget::budget()
}

/// Runs `target` for `time` from `seed` (at least each corpus entry once).
pub fn fuzz(target: &mut Target, seed: u64, time: Duration) -> Report {
    init();
    watchdog();
    let mut rng = StdRng::seed_from_u64(seed);
    let mut report = Report::default();
    let start = Instant::now();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut k = 0usize;
    while start.elapsed() < time || report.executions < target.corpus.len() as u64 {
        let mut input = target.corpus[k % target.corpus.len()].clone();
        // The corpus itself first, unmutated.
        if report.executions >= target.corpus.len() as u64 {
            mutate(&mut rng, &mut input);
        }
        k += 1;
        let t0 = Instant::now();
        *CURRENT.lock().unwrap_or_else(|e| e.into_inner()) = Some((t0, target.name, input.clone()));
        let outcome = catch_unwind(AssertUnwindSafe(|| (target.run)(&input)));
        *CURRENT.lock().unwrap_or_else(|e| e.into_inner()) = None;
        let took = t0.elapsed();
        report.executions += 1;
        let shown = || String::from_utf8_lossy(&input[..input.len().min(200)]).into_owned();
        match outcome {
            Ok(true) => report.accepted += 1,
            Ok(false) => {}
            Err(p) => {
                let what = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                report.findings.push((target.name.into(), format!("panic: {what}"), shown()));
            }
        }
        if took > SLOW {
            report.findings.push((target.name.into(), format!("slow: {took:?}"), shown()));
        }
    }
    std::panic::set_hook(hook);
    report
}

fn repo(path: &str) -> Vec<u8> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    std::fs::read(root.join(path)).unwrap_or_else(|e| panic!("corpus file {path}: {e}"))
}

/// Every target, with its corpus (a scratch folder holds the set and library files).
pub fn targets(scratch: &Path) -> Vec<Target> {
    use convo_signatures::{io, library::Library, series};
    init();
    let model_files = [
        "examples/hover-vtol.json",
        "crates/convo-models/models/pitch.json",
        "crates/convo-models/models/pitch-tf.toml",
        "crates/convo-models/models/navion.toml",
    ];
    // A real set, built from the pitch model, saved and read back as bytes.
    let pitch = convo_models::read_model_file(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../convo-models/models/pitch.json"),
    )
    .expect("the pitch model");
    let built = convo_models::build_model(
        &pitch,
        // FIR-only: the corpus is the set's format-1 files, which hold FIR kernels alone.
        &convo_models::BuildOptions {
            dt: Some(0.05),
            max_length_s: 4.0,
            tail: convo_models::TailChoice::None,
            ..Default::default()
        },
    )
    .expect("the pitch set");
    let set = built.set;
    let set_dir = scratch.join("pitch.set");
    io::save(&set, &set_dir).expect("save the set");
    let set_files: Vec<Vec<u8>> = [io::MANIFEST, io::KERNELS_BIN, io::KERNELS_CSV]
        .iter()
        .map(|f| std::fs::read(set_dir.join(f)).unwrap())
        .collect();
    let lib_dir = scratch.join("pitch.lib");
    Library::create(&lib_dir, "pitch", "fuzz corpus", &set).expect("a library");
    let index = std::fs::read(lib_dir.join("library.toml")).expect("library.toml");

    let mut out = Vec::new();
    for (name, format) in
        [("model-json", convo_models::Format::Json), ("model-toml", convo_models::Format::Toml)]
    {
        let corpus = model_files
            .iter()
            .filter(|f| f.ends_with(if format == convo_models::Format::Json { ".json" } else { ".toml" }))
            .map(|f| repo(f))
            .collect();
        out.push(Target {
            name,
            corpus,
            run: Box::new(move |b| {
                let Ok(text) = std::str::from_utf8(b) else { return false };
                match convo_models::parse_model(text, format, "fuzz") {
                    // Building checks the model's numbers further (a short horizon keeps it fast).
                    Ok(m) => convo_models::build_model(
                        &m,
                        &convo_models::BuildOptions {
                            dt: Some(0.1),
                            max_length_s: 2.0,
                            ..Default::default()
                        },
                    )
                    .is_ok(),
                    Err(_) => false,
                }
            }),
        });
    }
    // The set on disk: one of its three files mutated, the folder loaded.
    for (which, file) in [(0usize, io::MANIFEST), (1, io::KERNELS_BIN), (2, io::KERNELS_CSV)] {
        let dir = scratch.join(format!("fuzz-{which}.set"));
        std::fs::create_dir_all(&dir).unwrap();
        let files = set_files.clone();
        out.push(Target {
            name: ["set-manifest", "set-kernels-bin", "set-kernels-csv"][which],
            corpus: vec![files[which].clone()],
            run: Box::new(move |b| {
                for (k, f) in [io::MANIFEST, io::KERNELS_BIN, io::KERNELS_CSV].iter().enumerate() {
                    std::fs::write(dir.join(f), if k == which { b } else { &files[k] }).unwrap();
                }
                // The CSV is read instead of the binary when it no longer matches its checksum.
                let _ = file;
                io::load(&dir).is_ok()
            }),
        });
    }
    let inputs = set.inputs.clone();
    let dt = set.dt;
    out.push(Target {
        name: "input-series",
        corpus: vec![
            repo("examples/stick-doublet.csv"),
            b"t,elevator\n0,0\n0.05,0.01\n0.1,\"0.02\"\n".to_vec(),
        ],
        run: Box::new(move |b| {
            // The stick-doublet file is for the hover vehicle: its names, at its dt and at the set's.
            let stick = [
                convo_signatures::Channel::new("lat_stick", "in"),
                convo_signatures::Channel::new("pedals", "in"),
            ];
            let a = series::parse_inputs(Path::new("IN.csv"), b, &stick, 0.04).is_ok();
            series::parse_inputs(Path::new("IN.csv"), b, &inputs, dt).is_ok() || a
        }),
    });
    out.push(Target {
        name: "step-responses",
        corpus: vec![
            b"t,a->b,a->c\n0,0,1\n0.01,0.1,0.9\n0.02,0.19,0.8\n0.03,0.27,0.7\n0.05,0.4,0.6\n".to_vec(),
            set_files[2].clone(),
        ],
        run: Box::new(|b| {
            use convo_signatures::import::{import, parse_steps, ImportOptions};
            match parse_steps(Path::new("STEPS.csv"), b) {
                Ok(t) => import(&t, None, &ImportOptions::new(0.01)).is_ok(),
                Err(_) => false,
            }
        }),
    });
    out.push(Target {
        name: "channels-toml",
        corpus: vec![b"name = \"hover\"\n[[inputs]]\nname = \"lat\"\nunit = \"in\"\nrole = \"control\"\n[[outputs]]\nname = \"v\"\nunit = \"ft/s\"\ntrim = 0.0\n".to_vec()],
        run: Box::new(|b| std::str::from_utf8(b).is_ok_and(|t| convo_signatures::import::parse_channels(t, "fuzz").is_ok())),
    });
    out.push(Target {
        name: "flight-config",
        corpus: vec![repo("crates/convo-flight/fly.example.toml")],
        run: Box::new(|b| {
            std::str::from_utf8(b).is_ok_and(|t| convo_flight::FlightConfig::parse(t, "fuzz").is_ok())
        }),
    });
    out.push(Target {
        name: "input-mapping",
        corpus: vec![b"[udp]\nmagic = true\nlate_after_s = 0.05\nhold_s = 0.5\n[[channel]]\ninput = \"elevator\"\ngain = -1.0\nmin = -1.0\nmax = 1.0\n".to_vec()],
        run: Box::new(|b| {
            std::str::from_utf8(b).is_ok_and(|t| convo_flight::io::InputConfig::from_toml_str(t, Path::new("fuzz.toml")).is_ok())
        }),
    });
    let lib_target = lib_dir.clone();
    out.push(Target {
        name: "library-index",
        corpus: vec![index],
        run: Box::new(move |b| {
            std::fs::write(lib_target.join("library.toml"), b).unwrap();
            Library::open(&lib_target).is_ok_and(|l| l.resolve_all().is_ok())
        }),
    });
    // UDP: the decoder of a two-channel mapping, fed mutated packets, sampled after each.
    let mapping = convo_flight::io::InputConfig::with_channels(vec![
        convo_flight::io::ChannelConfig::new("a"),
        convo_flight::io::ChannelConfig::new("b"),
    ]);
    let mut decoder = convo_flight::io::udp_input::InputDecoder::new(&mapping, &["a", "b"]).unwrap();
    let mut packet = vec![0u8; decoder.packet_len()];
    convo_flight::io::udp_input::encode_input(7, &[0.25, -0.5], false, &mut packet);
    out.push(Target {
        name: "udp-input",
        corpus: vec![packet],
        run: Box::new(move |b| {
            let offer = decoder.offer(b);
            let (mut out, mut flags) = ([0.0; 2], [convo_flight::io::SampleFlag::FRESH; 2]);
            decoder.sample(Instant::now(), &mut out, &mut flags);
            offer == convo_flight::io::udp_input::Offer::Accepted
        }),
    });
    out.push(Target {
        name: "udp-command",
        corpus: vec![b"config gusty replay".to_vec(), b"config calm\n".to_vec()],
        run: Box::new(|b| convo_flight::io::udp_input::parse_command(b).is_ok()),
    });
    out
}

/// A scratch folder for the targets' files.
pub fn scratch() -> tempfile::TempDir {
    tempfile::Builder::new().prefix("convo-fuzz").tempdir().expect("a scratch folder")
}

/// `PathBuf` of the repository root (for messages).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}
