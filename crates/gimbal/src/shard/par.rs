//! Parallel evaluation of indexed work, results in index order, with a progress bar.

/// Evaluates `f` on every global index of `indices` in parallel (rayon, the current pool) and
/// returns the results in the order of `indices`, whatever the thread count. Shows a progress bar
/// on stderr when stderr is a terminal and `label` is given; prints nothing otherwise.
pub fn par_map_indexed<T, F>(indices: &[usize], label: Option<&str>, f: F) -> Vec<T>
where
    T: Send,
    F: Fn(usize) -> T + Sync + Send,
{
    use rayon::prelude::*;
    let bar = crate::progress::bar(indices.len() as u64, label);
    let out = indices
        .par_iter()
        .map(|&g| {
            let r = f(g);
            if let Some(b) = &bar {
                b.inc(1);
            }
            r
        })
        .collect();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_map_keeps_order() {
        let idx: Vec<usize> = (0..1000).rev().collect();
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let a = one.install(|| par_map_indexed(&idx, None, |g| g * g));
        let b = two.install(|| par_map_indexed(&idx, None, |g| g * g));
        assert_eq!(a, b);
        assert_eq!(a[0], 999 * 999);
    }
}
