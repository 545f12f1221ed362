//! An indexed binary min-heap with decrease-key: each vertex is in the heap at
//! most once, so the heap holds only the current front (fast marching's trial
//! set) instead of every stale value ever pushed.

/// Min-heap of vertices keyed by a distance, with positions for decrease-key.
#[derive(Debug)]
pub(crate) struct IndexedHeap {
    heap: Vec<(f64, u32)>,
    /// Position of each vertex in `heap`, or `u32::MAX`.
    pos: Vec<u32>,
}

impl IndexedHeap {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            heap: Vec::new(),
            pos: vec![u32::MAX; n],
        }
    }

    /// Insert `v` with key `d`, or lower its key to `d` if it is queued with a
    /// larger one.
    #[inline]
    pub(crate) fn push_or_decrease(&mut self, d: f64, v: u32) {
        let p = self.pos[v as usize];
        let i = if p == u32::MAX {
            self.heap.push((d, v));
            self.heap.len() - 1
        } else {
            let i = p as usize;
            if d >= self.heap[i].0 {
                return;
            }
            self.heap[i].0 = d;
            i
        };
        self.sift_up(i);
    }

    /// The vertex with the smallest key, left in place.
    /// Empty it, resetting only the positions of the entries left.
    pub(crate) fn clear(&mut self) {
        for &(_, v) in &self.heap {
            self.pos[v as usize] = u32::MAX;
        }
        self.heap.clear();
    }

    #[inline]
    pub(crate) fn peek(&self) -> Option<u32> {
        self.heap.first().map(|e| e.1)
    }

    /// Remove and return the vertex with the smallest key.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<(f64, u32)> {
        let top = *self.heap.first()?;
        let last = self.heap.pop()?;
        self.pos[top.1 as usize] = u32::MAX;
        if !self.heap.is_empty() {
            self.heap[0] = last;
            self.pos[last.1 as usize] = 0;
            self.sift_down(0);
        }
        Some(top)
    }

    fn sift_up(&mut self, mut i: usize) {
        let item = self.heap[i];
        while i > 0 {
            let parent = (i - 1) / 2;
            if self.heap[parent].0 <= item.0 {
                break;
            }
            self.heap[i] = self.heap[parent];
            self.pos[self.heap[i].1 as usize] = i as u32;
            i = parent;
        }
        self.heap[i] = item;
        self.pos[item.1 as usize] = i as u32;
    }

    fn sift_down(&mut self, mut i: usize) {
        let item = self.heap[i];
        let n = self.heap.len();
        loop {
            let l = 2 * i + 1;
            if l >= n {
                break;
            }
            let r = l + 1;
            let c = if r < n && self.heap[r].0 < self.heap[l].0 {
                r
            } else {
                l
            };
            if self.heap[c].0 >= item.0 {
                break;
            }
            self.heap[i] = self.heap[c];
            self.pos[self.heap[i].1 as usize] = i as u32;
            i = c;
        }
        self.heap[i] = item;
        self.pos[item.1 as usize] = i as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pops_in_key_order_with_decreases() {
        let mut h = IndexedHeap::new(100);
        let mut s = 99u64;
        let mut keys = vec![f64::INFINITY; 100];
        for _ in 0..500 {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let v = (s >> 33) as u32 % 100;
            let d = ((s >> 11) as f64 / (1u64 << 53) as f64) * 100.0;
            if d < keys[v as usize] {
                keys[v as usize] = d;
            }
            h.push_or_decrease(d, v);
        }
        let mut last = f64::NEG_INFINITY;
        let mut count = 0;
        while let Some((d, v)) = h.pop() {
            assert!(d >= last);
            assert_eq!(d, keys[v as usize]);
            last = d;
            count += 1;
        }
        assert_eq!(count, keys.iter().filter(|k| k.is_finite()).count());
    }
}
