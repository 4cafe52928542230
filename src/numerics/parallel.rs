//! Parallelism passed down explicitly, one level at a time: a loop over independent runs is
//! parallel and everything inside it sequential, or a single run uses parallel kernels; never
//! both (no rayon work nested inside rayon work, no oversubscription).
//!
//! Every parallel kernel asks [`kernel`] for its [`Par`]; a parallel kernel started from inside
//! a rayon worker is counted ([`nested_kernel_runs`]), so tests can check that no outer loop
//! forgot to pass [`Par::Seq`] down.
pub use faer::Par;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

static NESTED: AtomicUsize = AtomicUsize::new(0);

/// All rayon threads (faer's `Par::rayon(0)`): the default of a single run.
pub fn all_threads() -> Par {
    Par::rayon(0)
}

/// `par` for a kernel about to run; counts a parallel kernel inside a rayon worker.
pub fn kernel(par: Par) -> Par {
    if par != Par::Seq && rayon::current_thread_index().is_some() {
        NESTED.fetch_add(1, Ordering::Relaxed);
    }
    par
}

/// Parallel kernels started inside a rayon worker since the program started.
pub fn nested_kernel_runs() -> usize {
    NESTED.load(Ordering::Relaxed)
}

/// `f(item, inner)` for every item, in order: in parallel when `par` is parallel (the items
/// then run with `inner` = [`Par::Seq`]), else one after another (with `inner` = `par`).
pub fn map<T: Sync, R: Send>(items: &[T], par: Par, f: impl Fn(&T, Par) -> R + Sync) -> Vec<R> {
    let mut out = Vec::with_capacity(items.len());
    map_into(items.len(), par, |k| f(&items[k], Par::Seq), &mut out);
    out
}

/// `f(k)` for k in 0..n into `out`, in order and reusing its allocation: in parallel when `par`
/// is parallel, else one after another. `f` must not start parallel work of its own.
pub fn map_into<R: Send>(n: usize, par: Par, f: impl Fn(usize) -> R + Sync, out: &mut Vec<R>) {
    match kernel(par) {
        Par::Seq => {
            out.clear();
            out.extend((0..n).map(f));
        }
        _ => (0..n).into_par_iter().map(&f).collect_into_vec(out),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Items keep their order either way, and the work inside a parallel map runs sequentially.
    #[test]
    fn map_keeps_order_and_passes_seq_down() {
        let items: Vec<usize> = (0..100).collect();
        for par in [Par::Seq, Par::rayon(2)] {
            let out = map(&items, par, |&k, inner| {
                assert!(inner == Par::Seq || par == Par::Seq);
                2 * k
            });
            assert_eq!(out, (0..100).map(|k| 2 * k).collect::<Vec<_>>());
        }
    }
}
