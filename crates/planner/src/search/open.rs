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
}
