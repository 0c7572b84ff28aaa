//! Allocations counted per thread in the shipped nodes (issue #22, item 2: no allocation
//! per sample on the loop path). A node binary installs [`CountingAllocator`] as its
//! global allocator; the node driver and the simulator's step end each pass of their loop
//! with [`PerPass::lap`] and report the distribution at exit ([`PerPass::log`]), so every
//! run says what its loop path allocates, on a robot as in the bench.
//!
//! Why not `allocation-counter` (which the unit tests use): it replaces the allocator of
//! every binary that links it and keeps bytes, peaks and nesting in a `RefCell` per
//! allocation, so it is meant for test builds behind a feature. This counter is one
//! thread-local increment per allocation (no atomics: threads never share a cache line
//! for it), cheap enough to stay on in production.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    // Const-initialised and without a destructor: reading it never allocates and works
    // while the thread is being torn down.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

/// The system allocator, counting each allocation (and reallocation) on the calling
/// thread. Install it with `#[global_allocator] static A: CountingAllocator =
/// CountingAllocator;` in a binary.
pub struct CountingAllocator;

fn note() {
    // `try_with`: an allocation during the thread-local's own teardown is not counted.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get().wrapping_add(1)));
}

// SAFETY: every call is forwarded unchanged to `System`, which upholds GlobalAlloc's
// contract; the count touches only a thread-local `Cell` and never allocates.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: the caller's layout, as GlobalAlloc::alloc requires.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: `ptr` was allocated by this allocator (that is, by System) with `layout`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// The allocations made on this thread so far through [`CountingAllocator`]; 0 for ever
/// when it is not the global allocator.
pub fn thread_allocations() -> u64 {
    ALLOCATIONS.try_with(Cell::get).unwrap_or(0)
}

/// Loop passes [`PerPass::after_warm_up`] leaves out at the start: the first samples size
/// the buffers a node keeps (one second at 1 kHz).
pub const WARM_UP_PASSES: u64 = 1000;

/// How many allocations each pass of a loop made: an exact count per value up to
/// [`PerPass::EXACT`], and how many passes made more. No allocation after construction.
#[derive(Debug, Clone)]
pub struct PerPass {
    counts: Box<[u64; PerPass::EXACT + 1]>,
    above: u64,
    passes: u64,
    total: u64,
    max: u64,
    /// Passes [`Self::lap`] leaves out before it records.
    warm_up: u64,
    /// Laps so far, and this thread's allocation count at the last one.
    laps: u64,
    mark: u64,
}

impl Default for PerPass {
    fn default() -> Self {
        Self::new()
    }
}

impl PerPass {
    /// Counts above this are kept only in the total, the maximum and `above`.
    pub const EXACT: usize = 1023;

    pub fn new() -> Self {
        Self::after_warm_up(0)
    }

    /// Counts whose [`Self::lap`] leaves out the first `warm_up` passes.
    pub fn after_warm_up(warm_up: u64) -> Self {
        Self {
            counts: Box::new([0; Self::EXACT + 1]),
            above: 0,
            passes: 0,
            total: 0,
            max: 0,
            warm_up,
            laps: 0,
            mark: 0,
        }
    }

    /// Ends a pass of the calling thread's loop here: records the allocations this thread
    /// made since the previous lap (the first lap only starts the first pass), once the
    /// warm-up's passes are over.
    pub fn lap(&mut self) {
        let now = thread_allocations();
        if self.laps > self.warm_up {
            self.record(now.wrapping_sub(self.mark));
        }
        self.laps += 1;
        self.mark = now;
    }

    /// One pass that made `n` allocations.
    pub fn record(&mut self, n: u64) {
        match usize::try_from(n).ok().and_then(|i| self.counts.get_mut(i)) {
            Some(c) => *c += 1,
            None => self.above += 1,
        }
        self.passes += 1;
        self.total += n;
        self.max = self.max.max(n);
    }

    pub fn passes(&self) -> u64 {
        self.passes
    }

    pub fn total(&self) -> u64 {
        self.total
    }

    pub fn max(&self) -> u64 {
        self.max
    }

    /// Passes that allocated nothing.
    pub fn without(&self) -> u64 {
        self.counts.first().copied().unwrap_or(0)
    }

    /// The `q`-quantile (0..=1) of the passes that allocated at least once (those that
    /// handled a sample, in a node's loop; a wake-up that found nothing allocates
    /// nothing); `None` when none did. Above [`Self::EXACT`] it is the maximum.
    pub fn quantile_of_allocating(&self, q: f64) -> Option<u64> {
        let allocating = self.passes - self.without();
        if allocating == 0 {
            return None;
        }
        let rank = ((q.clamp(0.0, 1.0) * allocating as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (n, c) in self.counts.iter().enumerate().skip(1) {
            seen += c;
            if seen >= rank {
                return Some(n as u64);
            }
        }
        Some(self.max)
    }

    /// The figures as counters for a node's statistics (`--stats`): `loop_passes`,
    /// `loop_passes_without_allocation`, `loop_allocations_p50` (of the allocating
    /// passes; 0 when none), `loop_allocations_max`, `loop_allocations` (the total).
    pub fn counters(&self) -> [(&'static str, u64); 5] {
        [
            ("loop_passes", self.passes),
            ("loop_passes_without_allocation", self.without()),
            (
                "loop_allocations_p50",
                self.quantile_of_allocating(0.5).unwrap_or(0),
            ),
            ("loop_allocations_max", self.max),
            ("loop_allocations", self.total),
        ]
    }

    /// Logs `allocations on {what} (after the first N): {summary}` at exit, when this
    /// binary counts (its thread has allocated through [`CountingAllocator`]).
    pub fn log(&self, what: &str) {
        if thread_allocations() > 0 {
            log::info!(
                "allocations on {what} (after the first {}): {}",
                self.warm_up,
                self.summary()
            );
        }
    }

    /// `passes P, without allocation Z, allocating: p50 A p99 B max M, total T`, for a
    /// log line.
    pub fn summary(&self) -> String {
        let q = |p| {
            self.quantile_of_allocating(p)
                .map_or("-".to_string(), |n| n.to_string())
        };
        format!(
            "passes {}, without allocation {}, allocating: p50 {} p99 {} max {}, total {}",
            self.passes,
            self.without(),
            q(0.5),
            q(0.99),
            self.max,
            self.total
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_of_the_allocating_passes_are_exact() {
        let mut p = PerPass::new();
        for n in [0, 0, 0, 5, 5, 5, 7, 2000] {
            p.record(n);
        }
        assert_eq!(p.passes(), 8);
        assert_eq!(p.without(), 3);
        assert_eq!(p.total(), 2022);
        assert_eq!(p.quantile_of_allocating(0.5), Some(5));
        assert_eq!(p.quantile_of_allocating(0.8), Some(7));
        // Above EXACT: the maximum.
        assert_eq!(p.quantile_of_allocating(1.0), Some(2000));
        assert_eq!(PerPass::new().quantile_of_allocating(0.5), None);
        assert_eq!(
            p.summary(),
            "passes 8, without allocation 3, allocating: p50 5 p99 2000 max 2000, total 2022"
        );
    }

    #[test]
    fn without_the_counting_allocator_nothing_is_counted() {
        // The test binary keeps the system allocator.
        let before = thread_allocations();
        let v: Vec<u64> = (0..100).collect();
        assert_eq!(v.len(), 100);
        assert_eq!(thread_allocations(), before);
    }
}
