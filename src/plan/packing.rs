//! Finite-domain packing of stored states: state variables that are pairwise mutex form a group
//! (at most one of them holds), and a group is stored as one small number — which member holds,
//! or none — instead of one bit per member. Blocksworld's `on(b, *)`, `ontable(b)`, `holding(b)`
//! become one 6-bit field per block, as in Fast Downward's finite-domain encoding. The search
//! still works on plain bit vectors; only the state store keeps the packed form.

use super::mutex::Mutexes;
use super::op_tables::Csr;

pub(crate) struct Packing {
    /// Per variable: its group and its value in the group (1-based; 0 means "none holds").
    of_var: Vec<(u32, u32)>,
    /// Per group: bit offset and width of its field. A field never straddles two words.
    fields: Vec<(u32, u32)>,
    /// Per group: its variables, value `v` being `members[v - 1]`.
    members: Csr,
    /// Words of a packed state.
    pub(crate) words: usize,
}

impl Packing {
    /// Groups the `n` variables greedily by the mutexes; `None` when that would not make states
    /// smaller than `plain_words` (then storing plain bit vectors is as small and faster).
    pub(crate) fn new(n: usize, m: &Mutexes, plain_words: usize) -> Option<Packing> {
        // Variables not yet in a group; those below the one being grouped all are.
        let mut ungrouped = vec![0u64; m.words()];
        for v in 0..n {
            ungrouped[v / 64] |= 1 << (v % 64);
        }
        let mut groups: Vec<Vec<u32>> = Vec::new();
        let mut cand = vec![0u64; m.words()];
        for v in 0..n {
            if ungrouped[v / 64] >> (v % 64) & 1 == 0 {
                continue;
            }
            ungrouped[v / 64] &= !(1 << (v % 64));
            let mut group = vec![v as u32];
            // Candidates: ungrouped variables mutex with every member so far.
            for ((c, r), u) in cand.iter_mut().zip(m.row(v)).zip(&ungrouped) {
                *c = !r & u;
            }
            while let Some(w) = cand.iter().position(|&c| c != 0) {
                let u = w * 64 + cand[w].trailing_zeros() as usize;
                ungrouped[w] &= !(1 << (u % 64));
                group.push(u as u32);
                for (c, r) in cand.iter_mut().zip(m.row(u)) {
                    *c &= !r;
                }
                cand[w] &= !(1 << (u % 64));
            }
            groups.push(group);
        }
        let mut of_var = vec![(0, 0); n];
        let mut fields = Vec::with_capacity(groups.len());
        let mut offset = 0u32;
        for (g, members) in groups.iter().enumerate() {
            let width = u32::BITS - (members.len() as u32).leading_zeros();
            if offset % 64 + width > 64 {
                offset = offset.next_multiple_of(64);
            }
            fields.push((offset, width));
            offset += width;
            for (i, &v) in members.iter().enumerate() {
                of_var[v as usize] = (g as u32, i as u32 + 1);
            }
        }
        let words = (offset as usize).div_ceil(64).max(1);
        (words < plain_words).then(|| Packing {
            of_var,
            fields,
            members: Csr::from_rows(groups.into_iter()),
            words,
        })
    }

    /// Packs the bit-vector `state` into `out` (`words` long).
    pub(crate) fn pack(&self, state: &[u64], out: &mut [u64]) {
        out.fill(0);
        for (w, &bits) in state.iter().enumerate() {
            let mut b = bits;
            while b != 0 {
                let v = w * 64 + b.trailing_zeros() as usize;
                b &= b - 1;
                let (g, value) = self.of_var[v];
                let (off, width) = self.fields[g as usize];
                let slot = &mut out[off as usize / 64];
                debug_assert_eq!(
                    *slot >> (off % 64) & ((1u64 << width) - 1),
                    0,
                    "two mutex variables hold together"
                );
                *slot |= u64::from(value) << (off % 64);
            }
        }
    }

    /// Unpacks `packed` into the bit vector `out`.
    pub(crate) fn unpack(&self, packed: &[u64], out: &mut [u64]) {
        out.fill(0);
        for (g, &(off, width)) in self.fields.iter().enumerate() {
            let value = packed[off as usize / 64] >> (off % 64) & ((1u64 << width) - 1);
            if value != 0 {
                let v = self.members.row(g)[value as usize - 1];
                out[v as usize / 64] |= 1 << (v % 64);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn csr(rows: &[&[u32]]) -> Csr {
        Csr::from_rows(rows.iter().map(|r| r.iter().copied()))
    }

    #[test]
    fn a_moving_token_packs_into_one_field_and_round_trips() {
        // A token on 0..70 (a ring of moves: all pairwise mutex) plus a free flag 70.
        let n = 71;
        let mut pre: Vec<Vec<u32>> = (0..70).map(|i| vec![i]).collect();
        let mut add: Vec<Vec<u32>> = (0..70).map(|i| vec![(i + 1) % 70]).collect();
        let mut del: Vec<Vec<u32>> = (0..70).map(|i| vec![i]).collect();
        pre.push(vec![]);
        add.push(vec![70]);
        del.push(vec![]);
        let rows = |r: &Vec<Vec<u32>>| Csr::from_rows(r.iter().map(|x| x.iter().copied()));
        let (pre, add, del) = (rows(&pre), rows(&add), rows(&del));
        let m = Mutexes::compute(n, &pre, &add, &del, 71, &[0], || false).expect("mutexes");
        let p = Packing::new(n, &m, 2).expect("smaller than two words");
        assert_eq!(p.fields.len(), 2, "the token's 70 places and the flag");
        assert_eq!(p.words, 1);
        for token in [0u32, 1, 63, 64, 69] {
            for flag in [false, true] {
                let mut s = vec![0u64; 2];
                s[token as usize / 64] |= 1 << (token % 64);
                if flag {
                    s[1] |= 1 << (70 - 64);
                }
                let mut packed = vec![0u64; p.words];
                p.pack(&s, &mut packed);
                let mut back = vec![0u64; 2];
                p.unpack(&packed, &mut back);
                assert_eq!(back, s, "token {token}, flag {flag}");
            }
        }
    }

    #[test]
    fn no_gain_means_no_packing() {
        // Two independent flags: no mutex, nothing to gain over one plain word.
        let pre = csr(&[&[], &[]]);
        let add = csr(&[&[0], &[1]]);
        let del = csr(&[&[], &[]]);
        let m = Mutexes::compute(2, &pre, &add, &del, 2, &[], || false).expect("mutexes");
        assert!(Packing::new(2, &m, 1).is_none());
    }
}
