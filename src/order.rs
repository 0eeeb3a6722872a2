//! One stable sort shared by every module, so the wasm binary carries a single sort routine.
//!
//! Each `sort_by` call with its own element type or comparator is a separate copy of the standard
//! library's sort (2–5 KB of wasm each). Sorting indices through a `dyn` comparator instead needs
//! only one copy; the extra indirect call per comparison is negligible for the short lists sorted
//! here (eigenvalues, candidate labellings, contacts, takes).

use std::cmp::Ordering;

/// Returns the permutation of `0..n` that sorts the items stably by `cmp` (ties keep index order).
pub(crate) fn stable_order(n: usize, cmp: &dyn Fn(usize, usize) -> Ordering) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| cmp(a, b));
    order
}

/// Sorts `v` stably by `cmp` (the same result as `v.sort_by(cmp)`).
pub(crate) fn sort_by<T>(v: &mut Vec<T>, cmp: impl Fn(&T, &T) -> Ordering) {
    let order = stable_order(v.len(), &|a, b| cmp(&v[a], &v[b]));
    let mut slots: Vec<Option<T>> = v.drain(..).map(Some).collect();
    v.extend(order.iter().filter_map(|&i| slots[i].take()));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sorts_like_the_standard_stable_sort() {
        let mut state = 0x9e37_79b9_u32;
        let mut v: Vec<(u32, usize)> = (0..500)
            .map(|i| {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                (state % 17, i)
            })
            .collect();
        let mut expected = v.clone();
        expected.sort_by_key(|a| a.0);
        sort_by(&mut v, |a, b| a.0.cmp(&b.0));
        assert_eq!(v, expected);
    }

    #[test]
    fn orders_descending_with_ties_in_index_order() {
        let keys = [1.0, 3.0, 2.0, 3.0, f64::NEG_INFINITY];
        let order = stable_order(keys.len(), &|a, b| keys[b].total_cmp(&keys[a]));
        assert_eq!(order, vec![1, 3, 2, 0, 4]);
        assert!(stable_order(0, &|a, b| a.cmp(&b)).is_empty());
    }
}
