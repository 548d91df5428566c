//! Parsing frees everything it allocates. The grammar used to refer to itself through strong
//! references (`Recursive::declare`), a cycle no drop could free: every parse leaked it, which
//! a one-shot check of 1,000 files and a long editor session both paid for (issue 15).
//!
//! Counted by this binary's own global allocator (bytes live, not time), with one test in the
//! binary so that nothing else allocates meanwhile.

use std::{
    alloc::{GlobalAlloc, Layout, System},
    sync::atomic::{AtomicIsize, Ordering::Relaxed},
};

struct Counting;

static LIVE: AtomicIsize = AtomicIsize::new(0);

// SAFETY: every call is forwarded to `System` unchanged; the counter is only bookkeeping.
#[allow(unsafe_code)] // the counting allocator is the point of this test
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size() as isize, Relaxed);
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size() as isize, Relaxed);
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, pointer: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size() as isize, Relaxed);
        unsafe { System.dealloc(pointer, layout) }
    }

    unsafe fn realloc(&self, pointer: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LIVE.fetch_add(new_size as isize - layout.size() as isize, Relaxed);
        unsafe { System.realloc(pointer, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[test]
fn a_parse_frees_everything_it_allocated() {
    // Every element kind, links, barriers, types, where values, anonymous states and errors.
    let clean = lf_gen::state_machine("leak", 20_000, 3);
    let broken = format!(
        "{}\n  port {{ oops ;; \n  x <- {{ port p 1 + }}\n",
        &clean[..clean.len() / 2]
    );
    for text in [&clean, &broken] {
        drop(lf_syntax::parse(text)); // first use: lazily initialised statics, if any
        let before = LIVE.load(Relaxed);
        for _ in 0..20 {
            drop(lf_syntax::parse(text));
        }
        let leaked = LIVE.load(Relaxed) - before;
        assert_eq!(
            leaked,
            0,
            "20 parses of {} bytes left {leaked} bytes allocated",
            text.len()
        );
    }
}
