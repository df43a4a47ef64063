//! Maps model list positions back to positions in the source JSON when the reader skipped entries.

use std::collections::HashMap;

/// For each JSON list (by pointer) where the reader dropped unreadable entries, the source index of
/// every kept entry. Lists not present map by identity.
#[derive(Clone, Debug, Default)]
pub struct SourceMap {
    kept: HashMap<String, Vec<usize>>,
    /// For lists that mix plain literals with formulas: the source index of each formula entry
    /// (formulas, compound effects, numeric values), by the list's pointer. Lists not present put formulas after the literals.
    formulas: HashMap<String, Vec<usize>>,
}

impl SourceMap {
    /// Records that the list at `list` kept exactly these source indices, in order.
    pub fn record(&mut self, list: &str, kept: Vec<usize>) {
        let identity = kept.iter().enumerate().all(|(i, &k)| i == k);
        if !identity {
            self.kept.insert(list.to_string(), kept);
        }
    }
    /// Source index of model entry `index` of the list `list`.
    pub fn original(&self, list: &str, index: usize) -> usize {
        self.kept
            .get(list)
            .and_then(|k| k.get(index).copied())
            .unwrap_or(index)
    }
    pub fn is_identity(&self) -> bool {
        self.kept.is_empty()
    }
    /// Nothing recorded: every pointer into the model is the canonical one.
    pub fn is_empty(&self) -> bool {
        self.kept.is_empty() && self.formulas.is_empty()
    }
    /// Records the source indices of the formula entries of the list at `list`.
    pub fn record_formulas(&mut self, list: &str, kept: Vec<usize>) {
        if !kept.is_empty() {
            self.formulas.insert(list.to_string(), kept);
        }
    }
    /// Source index of formula entry `index` of the list `list`, which holds `literals` plain
    /// literals (in canonical order the formulas follow them).
    pub fn original_formula(&self, list: &str, literals: usize, index: usize) -> usize {
        self.formulas
            .get(list)
            .and_then(|k| k.get(index).copied())
            .unwrap_or(literals + index)
    }
}
