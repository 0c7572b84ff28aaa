//! The counting allocator installed as a binary's global allocator counts this thread's
//! allocations and reallocations, and not another thread's.

use node_runtime::alloc_count::{thread_allocations, CountingAllocator, PerPass};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn allocations_and_reallocations_on_this_thread_are_counted_exactly() {
    let before = thread_allocations();
    let mut v: Vec<u64> = Vec::with_capacity(4);
    assert_eq!(thread_allocations() - before, 1);
    v.extend([1, 2, 3, 4]);
    assert_eq!(thread_allocations() - before, 1, "within capacity");
    v.push(5);
    assert_eq!(thread_allocations() - before, 2, "grown: one reallocation");
    drop(v);
    assert_eq!(
        thread_allocations() - before,
        2,
        "a free is not an allocation"
    );
    let zeroed = vec![0u8; 1 << 16];
    assert_eq!(thread_allocations() - before, 3);
    assert_eq!(zeroed.len(), 1 << 16);

    // Another thread's allocations are its own.
    let mark = thread_allocations();
    let theirs = std::thread::scope(|s| {
        s.spawn(|| {
            let b = thread_allocations();
            let v: Vec<String> = (0..10).map(|i| i.to_string()).collect();
            assert_eq!(v.len(), 10);
            thread_allocations() - b
        })
        .join()
        .unwrap()
    });
    assert_eq!(theirs, 11, "10 strings and their vector");
    // Spawning a thread allocates on the spawning one (its handle, its name); the other
    // thread's 11 are not among them.
    let spawned = thread_allocations() - mark;
    assert!(spawned < 11, "{spawned} on this thread for the spawn");

    // A loop's passes recorded as a node driver does.
    let mut passes = PerPass::new();
    for k in 0..10u64 {
        let b = thread_allocations();
        if k % 2 == 0 {
            let s = format!("{k}");
            assert!(!s.is_empty());
        }
        passes.record(thread_allocations() - b);
    }
    assert_eq!(
        (passes.passes(), passes.without(), passes.total()),
        (10, 5, 5)
    );
    assert_eq!(passes.quantile_of_allocating(0.5), Some(1));

    // The same through `lap`, the driver's way: the first lap starts the first pass, and
    // the warm-up's passes (here 3, each allocating 2) are left out.
    let mut laps = PerPass::after_warm_up(3);
    laps.lap();
    for k in 0..13u64 {
        if k < 3 {
            let v: Vec<u8> = Vec::with_capacity(8);
            let w: Vec<u8> = Vec::with_capacity(8);
            assert_eq!(v.capacity() + w.capacity(), 16);
        } else if k % 2 == 0 {
            let s = format!("{k}");
            assert!(!s.is_empty());
        }
        laps.lap();
    }
    assert_eq!((laps.passes(), laps.without(), laps.total()), (10, 5, 5));
    assert_eq!(laps.max(), 1);
}
