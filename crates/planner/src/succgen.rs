//! Successor generation: each operator is indexed under one of its preconditions (the one
//! fewest operators need), so a state only visits operators whose index fact it contains.

use crate::state::test;
use crate::task::{FactId, OpId, Task};

pub struct SuccessorGenerator {
    /// CSR: operators indexed under fact f are `ops[start[f]..start[f + 1]]`.
    start: Vec<u32>,
    ops: Vec<OpId>,
    /// Operators without preconditions: always applicable.
    always: Vec<OpId>,
}

impl SuccessorGenerator {
    pub fn new(task: &Task) -> SuccessorGenerator {
        let nf = task.num_facts();
        let mut uses = vec![0u32; nf];
        for o in &task.operators {
            for &p in &o.pre {
                uses[p.index()] += 1;
            }
        }
        let mut key: Vec<Option<FactId>> = Vec::with_capacity(task.operators.len());
        let mut count = vec![0u32; nf + 1];
        for o in &task.operators {
            // Ties go to the lowest fact id: deterministic.
            let k = o.pre.iter().copied().min_by_key(|&p| (uses[p.index()], p));
            if let Some(k) = k {
                count[k.index() + 1] += 1;
            }
            key.push(k);
        }
        for f in 0..nf {
            count[f + 1] += count[f];
        }
        let start = count.clone();
        let mut fill = count;
        let mut ops = vec![OpId::new(0); task.operators.len()];
        let mut always = Vec::new();
        for (i, k) in key.iter().enumerate() {
            match k {
                Some(k) => {
                    ops[fill[k.index()] as usize] = OpId::from_index(i);
                    fill[k.index()] += 1;
                }
                None => always.push(OpId::from_index(i)),
            }
        }
        SuccessorGenerator { start, ops, always }
    }

    /// Appends the operators applicable in `state` to `out`, in ascending id order.
    pub fn applicable(&self, task: &Task, state: &[u64], out: &mut Vec<OpId>) {
        out.clear();
        out.extend_from_slice(&self.always);
        for (w, &word) in state.iter().enumerate() {
            let mut bits = word;
            while bits != 0 {
                let f = (w as u32) * 64 + bits.trailing_zeros();
                bits &= bits - 1;
                let (a, b) = (self.start[f as usize], self.start[f as usize + 1]);
                for &op in &self.ops[a as usize..b as usize] {
                    if task.operators[op.index()]
                        .pre
                        .iter()
                        .all(|&p| test(state, p))
                    {
                        out.push(op);
                    }
                }
            }
        }
        // A canonical order makes tie-breaking independent of the indexing choice.
        out.sort_unstable();
    }
}
