//! Work spread over the rayon pool (feature `rayon`) with results that do
//! not depend on how it was spread.

use crate::error::Result;

/// `f` over `items`, in parallel where the `rayon` feature is on. Results
/// come in the order of `items`, and when several fail the error is the
/// first in that order, so the outcome is the same for any thread count
/// (rayon's own `collect` into a `Result` keeps whichever error it met first).
pub fn par_map<T: Sync, R: Send>(
    items: &[T],
    f: impl Fn(&T) -> Result<R> + Sync + Send,
) -> Result<Vec<R>> {
    #[cfg(feature = "rayon")]
    let all: Vec<Result<R>> = {
        use rayon::prelude::*;
        items.par_iter().map(f).collect()
    };
    #[cfg(not(feature = "rayon"))]
    let all: Vec<Result<R>> = items.iter().map(f).collect();
    all.into_iter().collect()
}

/// `a` and `b`, at the same time where the `rayon` feature is on and the
/// pool has several threads: for two pieces of work that share nothing, so
/// their results do not depend on it.
pub fn join<A: Send, B: Send>(
    a: impl FnOnce() -> A + Send,
    b: impl FnOnce() -> B + Send,
) -> (A, B) {
    #[cfg(feature = "rayon")]
    if threads() > 1 {
        return rayon::join(a, b);
    }
    (a(), b())
}

/// The threads work may spread over: the current rayon pool's (feature
/// `rayon`), else one.
pub fn threads() -> usize {
    #[cfg(feature = "rayon")]
    return rayon::current_num_threads();
    #[cfg(not(feature = "rayon"))]
    1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;

    #[test]
    fn results_keep_order_and_the_first_error_wins() {
        let items: Vec<usize> = (0..200).collect();
        assert_eq!(par_map(&items, |&i| Ok(i * 2)).unwrap()[199], 398);
        for _ in 0..20 {
            let e = par_map(&items, |&i| {
                if i % 7 == 3 {
                    Err(Error::invalid(format!("item {i}")))
                } else {
                    Ok(i)
                }
            })
            .unwrap_err();
            assert_eq!(e.to_string(), Error::invalid("item 3").to_string());
        }
    }
}
