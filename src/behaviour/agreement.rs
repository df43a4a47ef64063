//! Agreement as the Exploration Walk metric of Mahdavi et al. (2024) measures it: random walks on
//! one side (each step drawn uniformly from the actions that apply), and the share the other side
//! accepts step for step. Seeded, so the same models give the same numbers.

use super::align::Side;
use super::explore::Pair;
use crate::plan::PlanStep;
use serde::Serialize;
use std::time::Instant;

/// How many walks, how long, from which seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Walks {
    /// Walks on each side.
    pub walks: usize,
    /// Each walk's length is drawn uniformly from 1 to this (a walk ends early where no action
    /// applies).
    pub max_length: usize,
    pub seed: u64,
}

/// splitmix64: small, fast and the same on every platform.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// The walks of one side.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Walked {
    pub walks: usize,
    pub accepted: usize,
    pub steps: usize,
    /// The shortest rejected walk: its steps on the walking side (the last is the one the other
    /// side rejects).
    pub shortest_rejected: Option<Vec<PlanStep>>,
    pub cut_short: bool,
}

impl Walked {
    /// The share the other side accepted (1.0 when there was no walk).
    pub fn share(&self) -> f64 {
        if self.walks == 0 {
            1.0
        } else {
            self.accepted as f64 / self.walks as f64
        }
    }
}

/// Walks `w.walks` times on `side`, each checked step for step on the other side, until
/// `deadline`.
pub fn walk(pair: &Pair, side: Side, w: Walks, deadline: Instant) -> Walked {
    let seed = w.seed ^ if side == Side::Candidate { 0 } else { 0x5EED };
    let mut rng = Rng(seed);
    let (me, other) = (pair.space(side), pair.space(side.other()));
    let mut out = Walked::default();
    let mut app = Vec::new();
    for _ in 0..w.walks {
        if Instant::now() >= deadline {
            out.cut_short = true;
            break;
        }
        let length = 1 + rng.below(w.max_length.max(1));
        let (mut s, mut t) = (me.initial(), other.initial());
        let mut taken = Vec::new();
        let mut ok = true;
        for _ in 0..length {
            me.applicable(&s, &mut app);
            if app.is_empty() {
                break;
            }
            let op = app[rng.below(app.len())];
            taken.push(op);
            out.steps += 1;
            match pair.counterpart(side, op).filter(|&x| other.applies(&t, x)) {
                Some(x) => {
                    s = me.apply(&s, op);
                    t = other.apply(&t, x);
                }
                None => {
                    ok = false;
                    break;
                }
            }
        }
        out.walks += 1;
        if ok {
            out.accepted += 1;
        } else if out
            .shortest_rejected
            .as_ref()
            .is_none_or(|r| r.len() > taken.len())
        {
            out.shortest_rejected = Some(taken.iter().map(|&op| pair.step(side, op)).collect());
        }
    }
    out
}
