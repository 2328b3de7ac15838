//! A `#![no_std]` user of `saddlepath`: if the library (or any of its dependencies) pulled in `std`,
//! this crate's `#[panic_handler]` would clash with std's and the build would fail.
#![no_std]

extern crate alloc;

use core::alloc::{GlobalAlloc, Layout};
use core::cell::UnsafeCell;
use core::sync::atomic::{AtomicUsize, Ordering};

use saddlepath::{Model, ModelKind, Preset, Task, TransformationSystem, cost, rollout};

/// Learns SMP weights for the circle preset with the reference learner, rolls them out and returns
/// the script cost's total, or `-1.0` if any step fails.
#[unsafe(no_mangle)]
pub extern "C" fn smp_circle_cost(kernels: u32) -> f64 {
    let run = || -> saddlepath::Result<f64> {
        let path = Preset::Circle.trajectory();
        let system = TransformationSystem::default();
        let smp = Model::paper(ModelKind::Smp, kernels as usize)?;
        let learned = smp.learn_reference(&system, &path, 1)?;
        let activations = smp.activations(&system, 1)?;
        let run = rollout(&system, &activations, &learned.weights, &Task::reference(&path))?;
        Ok(cost::script_cost(&run, &path)?.total)
    };
    run().unwrap_or(-1.0)
}

/// Rolls out a DMP with all-zero weights (a plain spring to the goal) and returns the distance of
/// its end point from the goal.
#[unsafe(no_mangle)]
pub extern "C" fn dmp_zero_weights_end_error(kernels: u32) -> f64 {
    let run = || -> saddlepath::Result<f64> {
        let path = Preset::Circle.trajectory();
        let system = TransformationSystem::default();
        let dmp = Model::paper(ModelKind::Dmp, kernels as usize)?;
        let activations = dmp.activations(&system, 1)?;
        let weights = saddlepath::Weights::zeros(path.dimensions(), kernels as usize)?;
        let run = rollout(&system, &activations, &weights, &Task::reference(&path))?;
        Ok(saddlepath::trajectory::distance(&run.end(), path.goal()))
    };
    run().unwrap_or(-1.0)
}

#[panic_handler]
fn panic(_info: &core::panic::PanicInfo<'_>) -> ! {
    loop {}
}

/// Size of the bump allocator's arena.
const ARENA_BYTES: usize = 16 << 20;

/// A bump allocator over a static arena: never frees, which is plenty for a probe.
struct Bump {
    arena: UnsafeCell<[u8; ARENA_BYTES]>,
    next: AtomicUsize,
}

// SAFETY: `next` hands out disjoint ranges of the arena atomically; nothing else touches it.
unsafe impl Sync for Bump {}

// SAFETY: every returned pointer lies inside the arena, is aligned as asked and is never handed out
// twice; `dealloc` is a no-op, which is always sound.
unsafe impl GlobalAlloc for Bump {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let base = self.arena.get().cast::<u8>();
        let mut start = 0;
        let claimed = self.next.fetch_update(Ordering::SeqCst, Ordering::SeqCst, |next| {
            let address = base as usize + next;
            start = next + (address.next_multiple_of(layout.align()) - address);
            let end = start.checked_add(layout.size())?;
            (end <= ARENA_BYTES).then_some(end)
        });
        match claimed {
            // SAFETY: `start + size <= ARENA_BYTES`, so the pointer stays inside the arena.
            Ok(_) => unsafe { base.add(start) },
            Err(_) => core::ptr::null_mut(),
        }
    }

    unsafe fn dealloc(&self, _ptr: *mut u8, _layout: Layout) {}
}

#[global_allocator]
static ALLOCATOR: Bump = Bump { arena: UnsafeCell::new([0; ARENA_BYTES]), next: AtomicUsize::new(0) };
