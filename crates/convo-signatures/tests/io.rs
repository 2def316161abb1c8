//! The set on disk: round trips, the published v1 fixture, and every error case.

use convo_signatures::io::{load, load_with_notes, save, write_file_atomically, IoError};
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};
use std::fs;
use std::path::{Path, PathBuf};

/// A small deterministic generator (xorshift64*), so the taps cover many magnitudes.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        let mantissa = (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        mantissa * 10f64.powi((x % 40) as i32 - 30)
    }
}

fn sample_set() -> SignatureSet {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let inputs = vec![
        Channel { name: "lat stick".into(), unit: "in".into(), trim: 0.0, role: Some("control".into()) },
        Channel { name: "w_g".into(), unit: "ft/s".into(), trim: 0.0, role: Some("w_g".into()) },
        Channel::new("pedal", "in"),
    ];
    let outputs = vec![
        Channel { name: "v".into(), unit: "ft/s".into(), trim: -1.25e-3, role: Some("v".into()) },
        Channel::new("phi", "rad"),
        Channel { name: "psi, heading".into(), unit: "rad".into(), trim: 0.1, role: None },
    ];
    let mut signatures = Vec::new();
    for (input, output, len) in [(0, 0, 37), (1, 0, 5), (0, 1, 1), (2, 2, 12), (1, 2, 64)] {
        let mut taps: Vec<f64> = (0..len).map(|_| rng.next()).collect();
        taps[0] = if input == 2 { -0.0 } else { taps[0] };
        signatures.push(Signature { input, output, taps });
    }
    signatures[0].taps[3] = f64::MIN_POSITIVE / 4.0; // subnormal
    signatures[0].taps[4] = 0.1 + 0.2;
    SignatureSet {
        name: "sample".into(),
        dt: 0.04,
        inputs,
        outputs,
        output_order: vec![0, 0, 2],
        signatures,
        provenance: Provenance {
            source: "test".into(),
            tool: "convo test".into(),
            created: "2026-12-14T23:00:00Z".into(),
            tolerance: Some(1e-9),
            max_length_s: Some(600.0),
            steps: vec!["one \"quoted\" step".into(), "two".into()],
            warnings: vec!["a warning".into()],
        },
        tail: None,
    }
}

fn assert_bit_exact(a: &SignatureSet, b: &SignatureSet) {
    assert_eq!(a, b);
    assert_eq!(a.dt.to_bits(), b.dt.to_bits());
    for (x, y) in a.signatures.iter().zip(&b.signatures) {
        let bits = |s: &Signature| s.taps.iter().map(|t| t.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(x), bits(y));
    }
}

fn saved(dir: &Path) -> PathBuf {
    let p = dir.join("sample.set");
    save(&sample_set(), &p).unwrap();
    p
}

fn siblings(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
    v.sort();
    v
}

fn edit(path: &Path, from: &str, to: &str) {
    let text = fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{from:?} not in {}", path.display());
    fs::write(path, text.replacen(from, to, 1)).unwrap();
}

#[test]
fn round_trip_is_bit_exact_through_the_binary_and_through_the_csv() {
    let dir = tempfile::tempdir().unwrap();
    let p = saved(dir.path());
    assert_eq!(siblings(dir.path()), vec!["sample.set"]);
    let (loaded, notes) = {
        let l = load_with_notes(&p).unwrap();
        (l.set, l.notes)
    };
    assert!(notes.is_empty(), "{notes:?}");
    assert_bit_exact(&sample_set(), &loaded);
    // The CSV alone holds the same bits.
    fs::remove_file(p.join("kernels.bin")).unwrap();
    let l = load_with_notes(&p).unwrap();
    assert!(l.notes.is_empty());
    assert_bit_exact(&sample_set(), &l.set);
    // And the binary alone, with a note that the CSV is missing.
    let p = saved(dir.path());
    fs::remove_file(p.join("kernels.csv")).unwrap();
    let l = load_with_notes(&p).unwrap();
    assert_bit_exact(&sample_set(), &l.set);
    assert!(l.notes[0].contains("kernels.csv: missing"));
}

#[test]
fn csv_layout_is_as_documented() {
    let dir = tempfile::tempdir().unwrap();
    let p = saved(dir.path());
    let text = fs::read_to_string(p.join("kernels.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        r#"k,t,lat stick->v,w_g->v,lat stick->phi,"pedal->psi, heading","w_g->psi, heading""#
    );
    let row2: Vec<&str> = lines.nth(2).unwrap().split(',').collect();
    assert_eq!(row2[0], "2");
    assert_eq!(row2[1], "0.08");
    assert_eq!(row2[4], "", "lat stick->phi has one tap: blank from k = 1");
    let set = sample_set();
    assert_eq!(row2[2].parse::<f64>().unwrap().to_bits(), set.signatures[0].taps[2].to_bits());
    // The binary: little-endian f64, pairs one after another.
    let bin = fs::read(p.join("kernels.bin")).unwrap();
    let total: usize = set.signatures.iter().map(|s| s.taps.len()).sum();
    assert_eq!(bin.len(), 8 * total);
    let third = 8 * (37 + 5);
    assert_eq!(f64::from_le_bytes(bin[third..third + 8].try_into().unwrap()), set.signatures[2].taps[0]);
}

#[test]
fn reads_the_published_v1_fixture() {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/v1/tiny.set");
    for without_bin in [false, true] {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("tiny.set");
        fs::create_dir(&p).unwrap();
        for f in ["manifest.toml", "kernels.csv", "kernels.bin"] {
            if !(without_bin && f == "kernels.bin") {
                fs::copy(fixture.join(f), p.join(f)).unwrap();
            }
        }
        let l = load_with_notes(&p).unwrap();
        assert!(l.notes.is_empty(), "{:?}", l.notes);
        let s = l.set;
        assert_eq!(s.name, "tiny");
        assert_eq!(s.dt, 0.04);
        assert_eq!(
            s.inputs[0],
            Channel { name: "lat_stick".into(), unit: "in".into(), trim: 0.0, role: Some("control".into()) }
        );
        assert_eq!(s.inputs[1], Channel::new("pedal", "in"));
        assert_eq!(s.outputs[0].trim, 2.5);
        assert_eq!(s.output_order, vec![0, 1]);
        assert_eq!(s.find("lat_stick", "v").unwrap().taps, vec![0.5, -0.25, 0.125, 1e-3]);
        assert_eq!(s.find("lat_stick", "psi").unwrap().taps, vec![0.02, -0.01]);
        assert_eq!(s.find("pedal", "v").unwrap().taps, vec![-1.5]);
        assert!(s.find("pedal", "psi").is_none());
        assert_eq!(s.provenance.tolerance, Some(1e-9));
    }
}

#[test]
fn overwriting_a_set_is_safe_and_leaves_no_temporaries() {
    let dir = tempfile::tempdir().unwrap();
    let p = saved(dir.path());
    let mut other = sample_set();
    other.name = "other".into();
    other.signatures.truncate(2);
    save(&other, &p).unwrap();
    assert_eq!(load(&p).unwrap(), other);
    assert_eq!(siblings(dir.path()), vec!["sample.set"]);
}

#[test]
fn refuses_to_overwrite_what_is_not_a_set() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("notes");
    fs::create_dir(&p).unwrap();
    fs::write(p.join("thesis.tex"), "precious").unwrap();
    let e = save(&sample_set(), &p).unwrap_err();
    assert!(matches!(e, IoError::Refused { .. }));
    assert!(e.to_string().contains("notes") && e.to_string().contains("not a signature set"), "{e}");
    assert_eq!(fs::read_to_string(p.join("thesis.tex")).unwrap(), "precious");
    let f = dir.path().join("file.set");
    fs::write(&f, "x").unwrap();
    assert!(matches!(save(&sample_set(), &f).unwrap_err(), IoError::Refused { .. }));
    assert_eq!(fs::read_to_string(&f).unwrap(), "x");
}

/// Issue 8: `-o project` where `project/manifest.toml` is not a set's
/// deleted the whole folder.
#[test]
fn a_folder_with_a_manifest_that_is_not_a_sets_is_refused_and_kept_whole() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("project");
    fs::create_dir_all(p.join("src")).unwrap();
    fs::write(p.join("manifest.toml"), "title = \"x\"\n").unwrap();
    fs::write(p.join("keep.txt"), "keep").unwrap();
    let e = save(&sample_set(), &p).unwrap_err().to_string();
    assert!(e.contains("project") && e.contains("not a convo set manifest") && e.contains("move"), "{e}");
    assert_eq!(fs::read_to_string(p.join("keep.txt")).unwrap(), "keep");
    assert_eq!(fs::read_to_string(p.join("manifest.toml")).unwrap(), "title = \"x\"\n");
    assert!(p.join("src").is_dir());
    assert_eq!(siblings(dir.path()), vec!["project"]);
}

/// Issue 8: overwriting a set deleted the other files kept in it.
#[test]
fn overwriting_a_set_keeps_the_users_files_in_it() {
    let dir = tempfile::tempdir().unwrap();
    let p = saved(dir.path());
    fs::write(p.join("NOTES.txt"), "flown on Tuesday").unwrap();
    fs::create_dir(p.join("plots")).unwrap();
    fs::write(p.join("plots/a.svg"), "<svg/>").unwrap();
    let mut other = sample_set();
    other.signatures.truncate(1);
    save(&other, &p).unwrap();
    assert_eq!(load(&p).unwrap(), other);
    assert_eq!(fs::read_to_string(p.join("NOTES.txt")).unwrap(), "flown on Tuesday");
    assert_eq!(fs::read_to_string(p.join("plots/a.svg")).unwrap(), "<svg/>");
    assert_eq!(siblings(dir.path()), vec!["sample.set"]);
}

/// Issue 8: `-o "$PWD"` removed the working folder.
#[test]
fn the_working_folder_and_its_parents_are_never_replaced() {
    let cwd = std::env::current_dir().unwrap();
    for p in [cwd.as_path(), cwd.parent().unwrap()] {
        let e = save(&sample_set(), p).unwrap_err().to_string();
        assert!(e.contains("working folder"), "{e}");
    }
    assert!(cwd.join("Cargo.toml").is_file());
}

#[test]
fn a_failed_save_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mut bad = sample_set();
    bad.signatures[3].taps[5] = f64::INFINITY;
    let e = save(&bad, dir.path().join("bad.set")).unwrap_err().to_string();
    assert!(e.contains("pedal->psi, heading") && e.contains("tap 5"), "{e}");
    assert!(siblings(dir.path()).is_empty());
    // Over an existing set: the old set survives intact.
    let p = saved(dir.path());
    let mut dup = sample_set();
    dup.outputs[1].name = "v".into();
    let e = save(&dup, &p).unwrap_err().to_string();
    assert!(e.contains("\"v\" is used twice"), "{e}");
    assert_eq!(load(&p).unwrap(), sample_set());
    assert_eq!(siblings(dir.path()), vec!["sample.set"]);
}

#[test]
fn an_atomic_file_write_is_all_or_nothing() {
    use std::io::Write;
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("out.csv");
    // `body` fails half way: nothing at all is left.
    let half = |w: &mut dyn Write| {
        w.write_all(b"t,v\n0,")?;
        Err(std::io::Error::other("disk on fire"))
    };
    let e = write_file_atomically(&p, half).unwrap_err();
    assert_eq!(e.to_string(), "disk on fire");
    assert!(siblings(dir.path()).is_empty());
    // A whole write, larger than any buffer, lands complete.
    let big: String = (0..100_000).map(|k| format!("{k},{}\n", k * 3)).collect();
    write_file_atomically(&p, |w| w.write_all(big.as_bytes())).unwrap();
    assert_eq!(fs::read_to_string(&p).unwrap(), big);
    assert_eq!(siblings(dir.path()), vec!["out.csv"]);
    // Failing over an existing file keeps its old contents.
    assert!(write_file_atomically(&p, half).is_err());
    assert_eq!(fs::read_to_string(&p).unwrap(), big);
    assert_eq!(siblings(dir.path()), vec!["out.csv"]);
    // A path naming no file is refused; so is a missing folder.
    assert!(write_file_atomically(Path::new("/"), |w| w.write_all(b"x")).is_err());
    assert!(write_file_atomically(&dir.path().join("no/such/x.csv"), |w| w.write_all(b"x")).is_err());
    assert_eq!(siblings(dir.path()), vec!["out.csv"]);
}

#[cfg(unix)]
#[test]
fn an_atomic_file_gets_the_permissions_of_a_plain_create() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("plain");
    fs::File::create(&plain).unwrap();
    let atomic = dir.path().join("atomic");
    write_file_atomically(&atomic, |w| w.write_all(b"x")).unwrap();
    let mode = |p: &Path| fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&atomic), mode(&plain));
    // Likewise a saved set's folder and files.
    let folder = dir.path().join("folder");
    fs::create_dir(&folder).unwrap();
    let set = saved(dir.path());
    assert_eq!(mode(&set), mode(&folder));
    assert_eq!(mode(&set.join("manifest.toml")), mode(&plain));
}

fn load_err(p: &Path) -> String {
    load(p).unwrap_err().to_string()
}

#[test]
fn manifest_errors_name_the_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let p = saved(dir.path());
    let m = p.join("manifest.toml");
    let original = fs::read_to_string(&m).unwrap();

    edit(&m, "name = \"sample\"", "name = \"sample\"\ncolour = \"red\"");
    let e = load_err(&p);
    assert!(e.contains("manifest.toml") && e.contains("colour") && e.contains("line 3"), "{e}");

    fs::write(&m, &original).unwrap();
    edit(&m, "format_version = 1", "format_version = 7");
    let e = load_err(&p);
    assert!(
        e.contains("manifest.toml") && e.contains("format version 7") && e.contains("newer convo"),
        "{e}"
    );

    fs::write(&m, &original).unwrap();
    edit(&m, "format_version = 1\n", "");
    let e = load_err(&p);
    assert!(e.contains("manifest.toml") && e.contains("format_version"), "{e}");

    fs::write(&m, &original).unwrap();
    edit(&m, "dt = 0.04", "dt = nan");
    let e = load_err(&p);
    assert!(e.contains("manifest.toml") && e.contains("`dt`"), "{e}");

    fs::write(&m, &original).unwrap();
    edit(&m, "trim = -0.00125", "trim = inf");
    let e = load_err(&p);
    assert!(e.contains("manifest.toml") && e.contains("outputs[0].trim"), "{e}");

    fs::write(&m, &original).unwrap();
    edit(&m, "output = \"phi\"", "output = \"theta\"");
    let e = load_err(&p);
    assert!(e.contains("pairs[2]") && e.contains("theta") && e.contains("not an output"), "{e}");

    fs::write(&m, &original).unwrap();
    edit(&m, "\norder = 2\n", "\norder = 1\n");
    let e = load_err(&p);
    assert!(e.contains("pairs[") && e.contains(".order"), "{e}");
}

#[test]
fn csv_errors_name_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let p = saved(dir.path());
    fs::remove_file(p.join("kernels.bin")).unwrap();
    let csv = p.join("kernels.csv");
    let original = fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = original.lines().collect();
    let with_line = |n: usize, f: &dyn Fn(&str) -> String| {
        let mut l: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
        l[n] = f(&l[n]);
        fs::write(&csv, l.join("\n") + "\n").unwrap();
    };
    let set_cell = |row: &str, col: usize, v: &str| {
        let mut r = csv::ReaderBuilder::new().has_headers(false).from_reader(row.as_bytes());
        let rec = r.records().next().unwrap().unwrap();
        let mut cells: Vec<String> = rec.iter().map(String::from).collect();
        cells[col] = v.into();
        cells.join(",")
    };

    with_line(3, &|r| set_cell(r, 2, "NaN"));
    let e = load_err(&p);
    assert!(e.contains("kernels.csv, line 4, column 3 (lat stick->v)") && e.contains("not finite"), "{e}");

    with_line(5, &|r| set_cell(r, 3, "zero"));
    let e = load_err(&p);
    assert!(
        e.contains("kernels.csv, line 6, column 4 (w_g->v)") && e.contains("\"zero\" is not a number"),
        "{e}"
    );

    with_line(2, &|r| format!("{r},1.0"));
    let e = load_err(&p);
    assert!(e.contains("kernels.csv, line 3") && e.contains("header has 7 columns"), "{e}");

    // A missing pair: the column is gone.
    let no_col: Vec<String> = lines
        .iter()
        .map(|l| {
            let mut r = csv::ReaderBuilder::new().has_headers(false).from_reader(l.as_bytes());
            let rec = r.records().next().unwrap().unwrap();
            let mut w = csv::Writer::from_writer(Vec::new());
            w.write_record(rec.iter().enumerate().filter(|(i, _)| *i != 4).map(|(_, c)| c)).unwrap();
            String::from_utf8(w.into_inner().unwrap()).unwrap().trim_end().to_string()
        })
        .collect();
    fs::write(&csv, no_col.join("\n") + "\n").unwrap();
    let e = load_err(&p);
    assert!(e.contains("kernels.csv") && e.contains("lat stick->phi"), "{e}");
}

#[test]
fn binary_errors_say_what_to_do() {
    let dir = tempfile::tempdir().unwrap();
    let p = saved(dir.path());
    let bin = p.join("kernels.bin");
    let mut bytes = fs::read(&bin).unwrap();
    bytes[17] ^= 0x40;
    fs::write(&bin, &bytes).unwrap();
    let e = load_err(&p);
    assert!(e.contains("kernels.bin") && e.contains("checksum") && e.contains("delete it"), "{e}");
    bytes.truncate(bytes.len() - 8);
    fs::write(&bin, &bytes).unwrap();
    let e = load_err(&p);
    assert!(e.contains("kernels.bin") && e.contains("bin_bytes"), "{e}");

    // A non-finite tap with a matching checksum (written by something else): named by pair and tap.
    let p = saved(dir.path());
    let mut bytes = fs::read(&bin).unwrap();
    let at = 8 * (37 + 2);
    bytes[at..at + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    let old = crc32fast::hash(&fs::read(&bin).unwrap());
    fs::write(&bin, &bytes).unwrap();
    edit(
        &p.join("manifest.toml"),
        &format!("bin_crc32 = {old}"),
        &format!("bin_crc32 = {}", crc32fast::hash(&bytes)),
    );
    let e = load_err(&p);
    assert!(e.contains("kernels.bin") && e.contains("w_g->v") && e.contains("tap 2"), "{e}");
}

#[test]
fn a_hand_edited_csv_wins_over_the_stale_binary() {
    let dir = tempfile::tempdir().unwrap();
    let p = saved(dir.path());
    let csv = p.join("kernels.csv");
    let text = fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[1].split(',').map(String::from).collect();
    cells[2] = "0.75".into();
    lines[1] = cells.join(",");
    fs::write(&csv, lines.join("\n") + "\n").unwrap();
    let l = load_with_notes(&p).unwrap();
    assert_eq!(l.set.signatures[0].taps[0], 0.75);
    assert_eq!(l.set.signatures[0].taps[1..], sample_set().signatures[0].taps[1..]);
    assert!(l.notes[0].contains("kernels.csv") && l.notes[0].contains("edited on purpose"), "{:?}", l.notes);
    // Issue 8: a one-digit change is said as a possible damage, with what
    // differs from the binary (which still matches its own checksum).
    let m = l.mismatch.as_deref().expect("the mismatch is flagged");
    assert_eq!(l.notes[0], m);
    assert!(m.contains("1 tap(s) differ from kernels.bin") && m.contains("tap 0: 0.75 here"), "{m}");
    assert!(m.contains("damaged") && m.contains("delete it"), "{m}");
    // `load` keeps the note in the provenance.
    assert!(load(&p).unwrap().provenance.warnings.iter().any(|w| w.contains("edited on purpose")));

    // An edit that changes a kernel's length must be reflected in the manifest.
    lines.truncate(lines.len() - 1); // w_g->"psi, heading" is the longest (64 taps)
    fs::write(&csv, lines.join("\n") + "\n").unwrap();
    let e = load_err(&p);
    assert!(e.contains("kernels.csv") && e.contains("w_g->psi, heading") && e.contains("taps = 64"), "{e}");
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    fn set_strategy() -> impl Strategy<Value = SignatureSet> {
        let tap = prop_oneof![any::<f64>().prop_filter("finite", |v| v.is_finite()), Just(0.0), Just(-0.0)];
        (1usize..4, 1usize..4, 1e-4..1.0f64)
            .prop_flat_map(move |(m, p, dt)| {
                let pairs = prop::collection::vec(prop::collection::vec(tap.clone(), 1..20), m * p);
                let present = prop::collection::vec(any::<bool>(), m * p);
                let orders = prop::collection::vec(0u8..4, p);
                (Just((m, p, dt)), pairs, present, orders)
            })
            .prop_map(|((m, p, dt), kernels, present, output_order)| SignatureSet {
                name: "prop".into(),
                dt,
                inputs: (0..m).map(|j| Channel::new(format!("in {j}"), "in")).collect(),
                outputs: (0..p).map(|i| Channel::new(format!("out,{i}"), "ft/s")).collect(),
                output_order,
                signatures: kernels
                    .into_iter()
                    .zip(present)
                    .enumerate()
                    .filter(|(_, (_, keep))| *keep)
                    .map(|(k, (taps, _))| Signature { input: k % m, output: k / m, taps })
                    .collect(),
                provenance: Provenance::default(),
                tail: None,
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Any valid set comes back bit-exact, through the binary and through the CSV.
        #[test]
        fn any_set_round_trips(set in set_strategy()) {
            let dir = tempfile::tempdir().unwrap();
            let p = dir.path().join("prop.set");
            save(&set, &p).unwrap();
            assert_bit_exact(&set, &load(&p).unwrap());
            fs::remove_file(p.join("kernels.bin")).unwrap();
            assert_bit_exact(&set, &load(&p).unwrap());
        }
    }
}

#[test]
fn a_missing_set_or_a_folder_that_is_not_one_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let e = load_err(&dir.path().join("nothere.set"));
    assert!(
        e.contains("nothere.set") && e.contains("no such set folder") && e.contains("convo build"),
        "{e}"
    );
    let e = load_err(dir.path());
    assert!(e.contains("not a signature set") && e.contains("manifest.toml"), "{e}");
    fs::write(dir.path().join("afile"), "x").unwrap();
    let e = load_err(&dir.path().join("afile"));
    assert!(e.contains("afile: is a file, not a set folder"), "{e}");
}

#[test]
fn saving_into_a_missing_folder_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let e = save(&sample_set(), dir.path().join("missing/x.set")).unwrap_err().to_string();
    assert!(e.contains("missing") && e.contains("does not exist; create it first"), "{e}");
    assert!(fs::read_dir(dir.path()).unwrap().next().is_none());
}
