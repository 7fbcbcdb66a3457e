//! Open lists: a bucket queue on small integer keys, FIFO within a bucket (ties go to the
//! entry inserted first, which keeps search deterministic).

use std::collections::VecDeque;

pub(crate) struct BucketQueue<T> {
    buckets: Vec<VecDeque<T>>,
    min: usize,
    len: usize,
}

impl<T> BucketQueue<T> {
    pub(crate) fn new() -> BucketQueue<T> {
        BucketQueue {
            buckets: Vec::new(),
            min: 0,
            len: 0,
        }
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub(crate) fn push(&mut self, key: u32, item: T) {
        let k = key as usize;
        if k >= self.buckets.len() {
            self.buckets.resize_with(k + 1, VecDeque::new);
        }
        self.buckets[k].push_back(item);
        if self.len == 0 || k < self.min {
            self.min = k;
        }
        self.len += 1;
    }

    pub(crate) fn pop(&mut self) -> Option<(u32, T)> {
        if self.len == 0 {
            return None;
        }
        while self.buckets[self.min].is_empty() {
            self.min += 1;
        }
        let item = self.buckets[self.min].pop_front()?;
        self.len -= 1;
        Some((self.min as u32, item))
    }

    /// Approximate heap bytes.
    pub(crate) fn bytes(&self) -> usize {
        self.buckets
            .iter()
            .map(|b| b.capacity() * std::mem::size_of::<T>())
            .sum::<usize>()
            + self.buckets.capacity() * std::mem::size_of::<VecDeque<T>>()
    }
}

/// Type-based exploration (Xie, Müller, Holte & Imai 2014): entries are grouped by a "type"
/// key; a pop picks a type uniformly at random, then an entry of it uniformly at random. The
/// generator is a fixed-seed xorshift, so runs are reproducible.
pub(crate) struct TypeBuckets<T> {
    index: rustc_hash::FxHashMap<(u32, u32), usize>,
    buckets: Vec<Vec<T>>,
    keys: Vec<(u32, u32)>,
    /// Bucket ids that are non-empty, for O(1) uniform choice.
    nonempty: Vec<usize>,
    position: Vec<usize>,
    rng: u64,
    len: usize,
}

impl<T> TypeBuckets<T> {
    pub(crate) fn new(seed: u64) -> TypeBuckets<T> {
        TypeBuckets {
            index: Default::default(),
            buckets: Vec::new(),
            keys: Vec::new(),
            nonempty: Vec::new(),
            position: Vec::new(),
            rng: seed | 1,
            len: 0,
        }
    }

    fn next(&mut self, n: usize) -> usize {
        self.rng ^= self.rng << 13;
        self.rng ^= self.rng >> 7;
        self.rng ^= self.rng << 17;
        (self.rng % n as u64) as usize
    }

    pub(crate) fn push(&mut self, key: (u32, u32), item: T) {
        let b = match self.index.get(&key) {
            Some(&b) => b,
            None => {
                let b = self.buckets.len();
                self.index.insert(key, b);
                self.buckets.push(Vec::new());
                self.keys.push(key);
                self.position.push(usize::MAX);
                b
            }
        };
        if self.buckets[b].is_empty() {
            self.position[b] = self.nonempty.len();
            self.nonempty.push(b);
        }
        self.buckets[b].push(item);
        self.len += 1;
    }

    pub(crate) fn pop(&mut self) -> Option<T> {
        if self.len == 0 {
            return None;
        }
        let which = self.next(self.nonempty.len());
        let b = self.nonempty[which];
        let k = self.next(self.buckets[b].len());
        let item = self.buckets[b].swap_remove(k);
        if self.buckets[b].is_empty() {
            let last = self.nonempty.len() - 1;
            self.nonempty.swap(which, last);
            self.position[self.nonempty[which]] = which;
            self.nonempty.pop();
            self.position[b] = usize::MAX;
        }
        self.len -= 1;
        Some(item)
    }

    pub(crate) fn bytes(&self) -> usize {
        self.buckets
            .iter()
            .map(|b| b.capacity() * std::mem::size_of::<T>())
            .sum::<usize>()
            + self.keys.len() * 48
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_lowest_key_first_and_fifo_within_a_key() {
        let mut q = BucketQueue::new();
        q.push(3, 'a');
        q.push(1, 'b');
        q.push(3, 'c');
        q.push(1, 'd');
        q.push(0, 'e');
        let order: Vec<char> = std::iter::from_fn(|| q.pop().map(|(_, x)| x)).collect();
        assert_eq!(order, vec!['e', 'b', 'd', 'a', 'c']);
        assert!(q.is_empty());
    }

    #[test]
    fn type_buckets_pop_every_item_once_and_reproducibly() {
        let run = || {
            let mut t = TypeBuckets::new(7);
            for i in 0..100u32 {
                t.push((i % 3, i % 5), i);
            }
            std::iter::from_fn(|| t.pop()).collect::<Vec<_>>()
        };
        let a = run();
        let mut sorted = a.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..100).collect::<Vec<_>>());
        assert_eq!(a, run());
    }
}
