//! [`Lists`]: many short lists of `u32` kept in two flat vectors (offsets and items), the
//! layout of the face table, the per-delta add and delete lists and the builder's vertex
//! cycles. List `i` is `items[start[i]..start[i + 1]]`.

/// Many short `u32` lists in one allocation: list `i` is `items[start[i]..start[i + 1]]`.
/// Items are pushed onto the open (last, unfinished) list and [`Lists::end_list`] closes it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Lists {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Default for Lists {
    fn default() -> Self {
        Self::new()
    }
}

impl Lists {
    /// No lists.
    pub fn new() -> Self {
        Lists {
            start: vec![0],
            items: Vec::new(),
        }
    }

    /// From a vector of lists.
    pub fn from_lists<L: AsRef<[u32]>>(lists: impl IntoIterator<Item = L>) -> Self {
        let mut out = Lists::new();
        for l in lists {
            out.push(l.as_ref());
        }
        out
    }

    /// From offsets and items as stored, or `None` when the offsets do not start at 0,
    /// decrease, or do not end at the number of items.
    pub fn from_raw(start: Vec<u32>, items: Vec<u32>) -> Option<Self> {
        let ok = start.first() == Some(&0)
            && start.last().map(|&e| e as usize) == Some(items.len())
            && start.windows(2).all(|w| w[0] <= w[1]);
        ok.then_some(Lists { start, items })
    }

    /// From offsets and items already checked as [`Lists::from_raw`] checks them (a
    /// session's columns, checked a slice at a time by `flow::parts`).
    pub(crate) fn from_checked(start: Vec<u32>, items: Vec<u32>) -> Self {
        debug_assert!(Lists::from_raw(start.clone(), items.clone()).is_some());
        Lists { start, items }
    }

    /// Number of closed lists.
    pub fn len(&self) -> usize {
        self.start.len() - 1
    }

    /// True when there is no closed list.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// List `i`.
    pub fn get(&self, i: usize) -> &[u32] {
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// Appends one item to the open list.
    pub fn push_item(&mut self, x: u32) {
        self.items.push(x);
    }

    /// Closes the open list (possibly empty); the next item starts a new one.
    pub fn end_list(&mut self) {
        self.start.push(self.items.len() as u32);
    }

    /// Appends a whole list.
    pub fn push(&mut self, list: &[u32]) {
        self.items.extend_from_slice(list);
        self.end_list();
    }

    /// Removes every list.
    pub fn clear(&mut self) {
        self.start.clear();
        self.start.push(0);
        self.items.clear();
    }

    /// The lists in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = &[u32]> + '_ {
        (0..self.len()).map(move |i| self.get(i))
    }

    /// Every item of every closed list, in order.
    pub fn items(&self) -> &[u32] {
        &self.items[..*self.start.last().expect("start is never empty") as usize]
    }

    /// The offsets (`len() + 1` of them, the first 0).
    pub fn starts(&self) -> &[u32] {
        &self.start
    }

    /// Bytes held.
    pub fn heap_bytes(&self) -> usize {
        (self.start.capacity() + self.items.capacity()) * 4
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The flat lists hold exactly what a `Vec<Vec<u32>>` (the slow twin) holds, however
        /// they were filled.
        #[test]
        fn flat_lists_match_nested_vectors(
            nested in prop::collection::vec(prop::collection::vec(any::<u32>(), 0..6), 0..20),
            whole in prop::collection::vec(any::<bool>(), 20),
        ) {
            let mut pushed = Lists::new();
            for (l, &w) in nested.iter().zip(&whole) {
                if w {
                    pushed.push(l);
                } else {
                    l.iter().for_each(|&x| pushed.push_item(x));
                    pushed.end_list();
                }
            }
            let built = Lists::from_lists(&nested);
            prop_assert_eq!(&pushed, &built);
            prop_assert_eq!(built.len(), nested.len());
            prop_assert_eq!(built.iter().map(<[u32]>::to_vec).collect::<Vec<_>>(), nested.clone());
            prop_assert_eq!(built.items(), &nested.concat()[..]);
            let again = Lists::from_raw(built.starts().to_vec(), built.items().to_vec());
            prop_assert_eq!(again.as_ref(), Some(&built));
        }
    }

    #[test]
    fn bad_offsets_are_refused() {
        assert!(Lists::from_raw(vec![0, 2, 1], vec![1, 2]).is_none());
        assert!(Lists::from_raw(vec![1, 2], vec![1, 2]).is_none());
        assert!(Lists::from_raw(vec![0, 3], vec![1, 2]).is_none());
        assert!(Lists::from_raw(vec![], vec![]).is_none());
        let mut l = Lists::from_lists([[1u32, 2]]);
        l.clear();
        assert!(l.is_empty() && l.items().is_empty());
    }
}
