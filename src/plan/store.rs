//! The search's state store: every state reached, once, in one arena (bit vectors, or packed by
//! mutex groups when that is smaller), with an open-addressing hash index for duplicate detection
//! and the parent links a plan is read back from.

use super::packing::Packing;

const NONE: u32 = u32::MAX;

/// Bit-packed states in one arena, with an open-addressing hash index for duplicate detection.
pub(crate) struct StateStore {
    /// Words of a plain state.
    words: usize,
    /// Words of a stored state.
    stored: usize,
    packing: Option<Packing>,
    scratch: Vec<u64>,
    arena: Vec<u64>,
    /// State ids, `NONE` for an empty slot; the length is a power of two.
    table: Vec<u32>,
    pub(crate) parent: Vec<u32>,
    pub(crate) via: Vec<u32>,
}

fn hash(s: &[u64]) -> u64 {
    let mut h: u64 = 0x9e37_79b9_7f4a_7c15;
    for &w in s {
        h = (h.rotate_left(5) ^ w).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
    h ^ (h >> 29)
}

impl StateStore {
    /// A store for states of `words` words, packed with `packing` when given.
    pub(crate) fn new(words: usize, packing: Option<Packing>) -> StateStore {
        let stored = packing.as_ref().map_or(words, |p| p.words);
        StateStore {
            words,
            stored,
            packing,
            scratch: vec![0; stored],
            arena: Vec::new(),
            table: vec![NONE; 1024],
            parent: Vec::new(),
            via: Vec::new(),
        }
    }
    pub(crate) fn len(&self) -> usize {
        self.parent.len()
    }
    fn get(&self, id: u32) -> &[u64] {
        let o = id as usize * self.stored;
        &self.arena[o..o + self.stored]
    }
    /// Writes state `id` into `out` (`words` long).
    pub(crate) fn state(&self, id: u32, out: &mut [u64]) {
        match &self.packing {
            Some(p) => p.unpack(self.get(id), out),
            None => out.copy_from_slice(self.get(id)),
        }
    }
    /// Inserts the state; `None` when it was already stored.
    #[inline]
    pub(crate) fn insert(&mut self, state: &[u64], parent: u32, via: u32) -> Option<u32> {
        self.insert_or_find(state, parent, via).ok()
    }
    /// Inserts the state: `Ok` its new id, or `Err` the id it was already stored under (its
    /// parent link unchanged).
    pub(crate) fn insert_or_find(
        &mut self,
        state: &[u64],
        parent: u32,
        via: u32,
    ) -> Result<u32, u32> {
        debug_assert_eq!(state.len(), self.words);
        let mut key = std::mem::take(&mut self.scratch);
        match &self.packing {
            Some(p) => p.pack(state, &mut key),
            None => key.copy_from_slice(state),
        }
        let id = self.insert_key(&key, parent, via);
        self.scratch = key;
        id
    }
    fn insert_key(&mut self, s: &[u64], parent: u32, via: u32) -> Result<u32, u32> {
        if (self.len() + 1) * 2 > self.table.len() {
            self.grow();
        }
        let mask = self.table.len() - 1;
        let mut i = hash(s) as usize & mask;
        loop {
            let id = self.table[i];
            if id == NONE {
                break;
            }
            if self.get(id) == s {
                return Err(id);
            }
            i = (i + 1) & mask;
        }
        let id = self.len() as u32;
        self.table[i] = id;
        self.arena.extend_from_slice(s);
        self.parent.push(parent);
        self.via.push(via);
        Ok(id)
    }
    fn grow(&mut self) {
        let mut table = vec![NONE; self.table.len() * 2];
        let mask = table.len() - 1;
        for id in 0..self.len() as u32 {
            let mut i = hash(self.get(id)) as usize & mask;
            while table[i] != NONE {
                i = (i + 1) & mask;
            }
            table[i] = id;
        }
        self.table = table;
    }
    /// Bytes held.
    pub(crate) fn bytes(&self) -> usize {
        self.arena.len() * 8 + self.parent.len() * 8 + self.table.len() * 4
    }
}
