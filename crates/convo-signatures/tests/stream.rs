//! `convo simulate` streams (issue 8): a run's memory is the engine's, not
//! the run's. A peak-tracking allocator measures what a 50 000-row run
//! holds at most; the outputs are checked against the convolution sum
//! written out here (Eq. 3, `G_N = Σ_K F_K·w[N−K]`).

use convo_signatures::series::InputRows;
use convo_signatures::simulate::{simulate_stream, Method};
use convo_signatures::{Channel, Provenance, Signature, SignatureSet};
use std::alloc::{GlobalAlloc, Layout, System};
use std::io::Read;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Peak;
static NOW: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Peak {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let now = NOW.fetch_add(l.size(), Ordering::SeqCst) + l.size();
        PEAK.fetch_max(now, Ordering::SeqCst);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        NOW.fetch_sub(l.size(), Ordering::SeqCst);
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static A: Peak = Peak;

fn set() -> SignatureSet {
    SignatureSet {
        name: "s".into(),
        dt: 0.5,
        inputs: vec![Channel::new("x", "1")],
        outputs: vec![Channel { trim: 10.0, ..Channel::new("y", "1") }],
        output_order: vec![0],
        signatures: vec![Signature { input: 0, output: 0, taps: vec![0.5, 0.25, 0.125] }],
        provenance: Provenance {
            source: "t".into(),
            tool: "t".into(),
            created: "2026-12-18T00:00:00Z".into(),
            tolerance: None,
            max_length_s: None,
            steps: vec![],
            warnings: vec![],
        },
        tail: None,
    }
}

/// `t,x` rows made on the fly: x = n mod 3 at t = n·0.5.
struct Rows {
    n: usize,
    rows: usize,
    pending: Vec<u8>,
}

impl Read for Rows {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.pending.is_empty() {
            if self.n > self.rows {
                return Ok(0);
            }
            self.pending = if self.n == 0 {
                b"t,x\n".to_vec()
            } else {
                let k = self.n - 1;
                format!("{},{}\n", k as f64 * 0.5, k % 3).into_bytes()
            };
            self.n += 1;
        }
        let c = self.pending.len().min(buf.len());
        buf[..c].copy_from_slice(&self.pending[..c]);
        self.pending.drain(..c);
        Ok(c)
    }
}

/// Checks each written row against the convolution sum; keeps nothing.
struct Check {
    partial: Vec<u8>,
    row: usize,
    header: bool,
}

impl std::io::Write for Check {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.partial.extend_from_slice(b);
        while let Some(i) = self.partial.iter().position(|&c| c == b'\n') {
            let line: Vec<u8> = self.partial.drain(..=i).collect();
            let line = std::str::from_utf8(&line).unwrap().trim_end();
            if !self.header {
                assert_eq!(line, "t,y");
                self.header = true;
                continue;
            }
            let n = self.row;
            let x = |k: isize| if k < 0 { 0.0 } else { (k % 3) as f64 };
            let g: f64 =
                [0.5, 0.25, 0.125].iter().enumerate().map(|(k, w)| w * x(n as isize - k as isize)).sum();
            let (t, y) = line.split_once(',').unwrap();
            assert_eq!(t.parse::<f64>().unwrap(), n as f64 * 0.5);
            assert!((y.parse::<f64>().unwrap() - (g + 10.0)).abs() < 1e-12, "row {n}: {line}");
            self.row += 1;
        }
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_long_run_is_streamed_in_constant_memory() {
    // Both methods: the real-time engine row by row, and block FFT a block at a time.
    for method in [Method::Engine, Method::BlockFft] {
        let set = set();
        let rows = 50_000;
        let mut check = Check { partial: Vec::with_capacity(4096), row: 0, header: false };
        let source = Rows { n: 0, rows, pending: Vec::with_capacity(64) };
        let before = NOW.load(Ordering::SeqCst);
        PEAK.store(before, Ordering::SeqCst);
        let mut input = InputRows::new(Path::new("IN.csv"), source, &set.inputs, set.dt, false).unwrap();
        let n = simulate_stream(&set, &mut input, true, method, &mut check).unwrap();
        let peak = PEAK.load(Ordering::SeqCst) - before;
        drop(input);
        assert_eq!((n, check.row), (rows, rows), "{method:?}");
        // Holding the run would take at least 50 000 · 2 · 8 bytes of values (800 kB).
        assert!(peak < 256 * 1024, "{method:?}: the run held {peak} bytes at its peak");
    }
}
