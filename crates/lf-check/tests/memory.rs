//! Regression guard for the memory of a one-shot check (`lfc check`, issue 15): the peak of live
//! heap bytes while a generated workspace of a few MB is checked the way `lfc check` checks it
//! must stay under 3 × its source text plus 512 KiB per core (1.96 × clean, 2.67 × noisy when
//! written, on 2 cores). Keeping every file's AST alive at once, as before
//! `Options::drop_syntax`, peaked at 9.4 × on the clean one.
//!
//! Counted by this binary's own global allocator, so the figure is bytes asked for, the same on
//! every machine and run up to which two files the two worker threads hold at the peak; no
//! timing is involved. This file holds one test so that nothing else allocates meanwhile.

use lf_check::{check_paths, Options};
use std::{
    alloc::{GlobalAlloc, Layout, System},
    path::{Path, PathBuf},
    sync::atomic::{AtomicUsize, Ordering::Relaxed},
};

/// The system allocator, counting live bytes and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(bytes: usize) {
    let now = LIVE.fetch_add(bytes, Relaxed) + bytes;
    PEAK.fetch_max(now, Relaxed);
}

// SAFETY: every call is forwarded to `System` with the caller's arguments unchanged; the
// counters are only bookkeeping.
#[allow(unsafe_code)] // the counting allocator is the point of this test
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let pointer = unsafe { System.alloc(layout) };
        if !pointer.is_null() {
            grew(layout.size());
        }
        pointer
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let pointer = unsafe { System.alloc_zeroed(layout) };
        if !pointer.is_null() {
            grew(layout.size());
        }
        pointer
    }

    unsafe fn dealloc(&self, pointer: *mut u8, layout: Layout) {
        unsafe { System.dealloc(pointer, layout) };
        LIVE.fetch_sub(layout.size(), Relaxed);
    }

    unsafe fn realloc(&self, pointer: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let moved = unsafe { System.realloc(pointer, layout, new_size) };
        if !moved.is_null() {
            LIVE.fetch_sub(layout.size(), Relaxed);
            grew(new_size);
        }
        moved
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn source_bytes(dir: &Path) -> usize {
    let mut total = 0;
    for entry in std::fs::read_dir(dir).expect("read dir").flatten() {
        let path = entry.path();
        if path.is_dir() {
            total += source_bytes(&path);
        } else if path.extension().is_some_and(|e| e == "lf") {
            total += std::fs::metadata(&path).expect("metadata").len() as usize;
        }
    }
    total
}

/// Peak live heap bytes above what was live before, while `check_paths` runs on `dir` with
/// the options `lfc check` uses.
fn peak_of_check(dir: &Path) -> (usize, usize) {
    let before = LIVE.load(Relaxed);
    PEAK.store(before, Relaxed);
    let report = check_paths(
        &[dir.to_path_buf()],
        Options {
            drop_tokens: true,
            drop_syntax: true,
            ..Options::default()
        },
    )
    .expect("check");
    let peak = PEAK.load(Relaxed) - before;
    let diagnostics = report.documents.iter().map(|d| d.diagnostics.len()).sum();
    drop(report);
    (peak, diagnostics)
}

/// What one worker thread may hold besides the input's share (generated files are ~7 KB).
const PER_WORKER: usize = 512 * 1024;

#[test]
fn a_one_shot_check_peaks_under_three_times_its_input() {
    let dir = TempDir(std::env::temp_dir().join(format!("lf-check-memory-{}", std::process::id())));
    let _ = std::fs::remove_dir_all(&dir.0);
    // Two shapes of 2-2.5 MB: clean (finished apps), and noisy (tens of thousands of diagnostics,
    // which a report keeps).
    let clean = dir.0.join("clean");
    let noisy = dir.0.join("noisy");
    lf_gen::clean_workspace(&clean, 10, 30, 7_000, 7).expect("generate clean");
    lf_gen::workspace(&noisy, 10, 30, 7_000, 7).expect("generate noisy");
    for (name, path, least_diagnostics) in [("clean", &clean, 0), ("noisy", &noisy, 10_000)] {
        let input = source_bytes(path);
        assert!(input > 2_000_000, "{name}: generated only {input} bytes");
        let (peak, diagnostics) = peak_of_check(path);
        // Each worker thread holds one file's AST, its Lua state and its analysis at a time:
        // a fixed allowance per core keeps the bound independent of the machine's core count.
        let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
        let limit = 3 * input + workers * PER_WORKER;
        let ratio = peak as f64 / input as f64;
        println!(
            "{name}: {input} bytes of source, {diagnostics} diagnostics, peak heap {peak} bytes ({ratio:.2} x)"
        );
        assert!(
            diagnostics >= least_diagnostics,
            "{name}: the workspace should give at least {least_diagnostics} diagnostics, got {diagnostics}"
        );
        assert!(
            peak < limit,
            "{name}: peak heap {peak} bytes is {ratio:.2} x the {input} bytes of source \
             (limit 3 x + {workers} x {PER_WORKER} bytes = {limit})"
        );
    }
}
