//! Both sides' state spaces side by side: each side's ground actions mapped to the other's, and
//! their atoms to one shared numbering; then breadth-first exploration of the states both sides
//! reach by the same steps, to a depth and a number of states, looking for a step one side only
//! takes, a literal one side only makes true, or a goal one side only reaches.

use super::align::Side;
use super::order::placed;
use super::translate::Sides;
use crate::plan::{PlanStep, Space, State};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};
use serde::Serialize;
use std::time::Instant;

const NONE: u32 = u32::MAX;

/// Two spaces and the maps between them.
pub struct Pair<'a> {
    pub c: &'a Space,
    pub r: &'a Space,
    /// Per candidate ground action, the reference's counterpart (`NONE`: it has none).
    c2r: Vec<u32>,
    r2c: Vec<u32>,
    /// Per fact of each side, its shared atom number (`NONE`: a predicate not compared).
    cfact: Vec<u32>,
    rfact: Vec<u32>,
    /// Per shared atom, its text on each side.
    atom_text: Vec<(String, String)>,
    /// The shared atoms true in every state of each side (its static facts), one bit each.
    cbase: Vec<u64>,
    rbase: Vec<u64>,
}

/// An atom as the model writes it: `on(a, b)`.
fn text(pred: &str, args: &[&str]) -> String {
    format!("{pred}({})", args.join(", "))
}

impl<'a> Pair<'a> {
    pub fn new(c: &'a Space, r: &'a Space, sides: &Sides) -> Pair<'a> {
        let obj_back: HashMap<&str, &str> = sides
            .objects
            .iter()
            .map(|(c, r)| (r.as_str(), c.as_str()))
            .collect();
        let map_op = |from: &Space, to: &Space, op: u32, side: Side| -> u32 {
            let (acts, orders) = sides.actions_from(side);
            let (a, args) = from.op_name(op);
            let Some(b) = acts.get(a) else { return NONE };
            let args: Vec<&str> = args
                .iter()
                .map(|x| match side {
                    Side::Candidate => sides.objects.get(*x).map_or(*x, String::as_str),
                    Side::Reference => obj_back.get(x).copied().unwrap_or(x),
                })
                .collect();
            to.find_op(b, &placed(&args, orders.get(a))).unwrap_or(NONE)
        };
        let c2r = (0..c.op_count() as u32)
            .map(|op| map_op(c, r, op, Side::Candidate))
            .collect();
        let r2c = (0..r.op_count() as u32)
            .map(|op| map_op(r, c, op, Side::Reference))
            .collect();
        let mut ids: HashMap<String, u32> = HashMap::default();
        let mut atom_text: Vec<(String, String)> = Vec::new();
        let mut rfact = Vec::with_capacity(r.facts());
        for f in 0..r.facts() as u32 {
            let (p, args) = r.fact_name(f);
            let Some(cp) = sides.predicates_back.get(p) else {
                rfact.push(NONE);
                continue;
            };
            let key = text(p, &args);
            let id = *ids.entry(key.clone()).or_insert_with(|| {
                let cargs: Vec<&str> = args
                    .iter()
                    .map(|x| obj_back.get(x).copied().unwrap_or(x))
                    .collect();
                let cargs = placed(&cargs, sides.predicate_orders_back.get(p));
                atom_text.push((text(cp, &cargs), key));
                atom_text.len() as u32 - 1
            });
            rfact.push(id);
        }
        let mut cfact = Vec::with_capacity(c.facts());
        for f in 0..c.facts() as u32 {
            let (p, args) = c.fact_name(f);
            let Some(rp) = sides.predicates.get(p) else {
                cfact.push(NONE);
                continue;
            };
            let rargs: Vec<&str> = args
                .iter()
                .map(|x| sides.objects.get(*x).map_or(*x, String::as_str))
                .collect();
            let key = text(rp, &placed(&rargs, sides.predicate_orders.get(p)));
            let id = *ids.entry(key.clone()).or_insert_with(|| {
                atom_text.push((text(p, &args), key));
                atom_text.len() as u32 - 1
            });
            cfact.push(id);
        }
        let words = atom_text.len().div_ceil(64).max(1);
        let base = |sp: &Space, map: &[u32]| -> Vec<u64> {
            let mut bits = vec![0u64; words];
            for &f in sp.static_facts() {
                let id = map[f as usize];
                if id != NONE {
                    bits[(id / 64) as usize] |= 1 << (id % 64);
                }
            }
            bits
        };
        let (cbase, rbase) = (base(c, &cfact), base(r, &rfact));
        Pair {
            c,
            r,
            c2r,
            r2c,
            cfact,
            rfact,
            atom_text,
            cbase,
            rbase,
        }
    }

    pub fn space(&self, side: Side) -> &Space {
        match side {
            Side::Candidate => self.c,
            Side::Reference => self.r,
        }
    }

    /// The other side's counterpart of `side`'s ground action `op`, if it has one.
    pub fn counterpart(&self, side: Side, op: u32) -> Option<u32> {
        let m = match side {
            Side::Candidate => &self.c2r,
            Side::Reference => &self.r2c,
        };
        Some(m[op as usize]).filter(|&x| x != NONE)
    }

    /// The shared atoms true in `s` on `side`, one bit each.
    fn atoms(&self, side: Side, s: &[u64]) -> Vec<u64> {
        let (sp, map, base) = match side {
            Side::Candidate => (self.c, &self.cfact, &self.cbase),
            Side::Reference => (self.r, &self.rfact, &self.rbase),
        };
        let mut bits = base.clone();
        sp.for_true_fluents(s, |f| {
            let id = map[f as usize];
            if id != NONE {
                bits[(id / 64) as usize] |= 1 << (id % 64);
            }
        });
        bits
    }

    /// The first shared atom true on one side only: its text on that side and the side.
    pub fn parting_atom(&self, cs: &[u64], rs: &[u64]) -> Option<(String, Side)> {
        let (a, b) = (
            self.atoms(Side::Candidate, cs),
            self.atoms(Side::Reference, rs),
        );
        let (w, (x, y)) = a.iter().zip(&b).enumerate().find(|(_, (x, y))| x != y)?;
        let bit = (x ^ y).trailing_zeros();
        let id = w * 64 + bit as usize;
        Some(if x >> bit & 1 == 1 {
            (self.atom_text[id].0.clone(), Side::Candidate)
        } else {
            (self.atom_text[id].1.clone(), Side::Reference)
        })
    }

    /// A ground action of `side` as a plan step in its vocabulary.
    pub fn step(&self, side: Side, op: u32) -> PlanStep {
        let (a, args) = self.space(side).op_name(op);
        PlanStep {
            action: a.to_string(),
            args: args.into_iter().map(String::from).collect(),
        }
    }
}

/// Where the exploration stops.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Bounds {
    pub depth: usize,
    pub states: usize,
}

/// What the breadth-first exploration covered.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Breadth {
    /// Pairs of states (one per side, reached by the same steps) seen.
    pub states: usize,
    /// Every step sequence up to this length was followed (both sides).
    pub depth: usize,
    /// Every pair of states reachable by the same steps was seen: nothing is left deeper.
    pub exhausted: bool,
    /// The time limit stopped it before its bounds.
    pub cut_short: bool,
}

/// A difference found: the steps in `side`'s vocabulary, and what parts.
#[derive(Clone, Debug, PartialEq)]
pub enum Found {
    /// `steps` apply on `side`, the last one not on the other.
    Step { side: Side, steps: Vec<PlanStep> },
    /// Every step applies on both; then `literal` holds on `side` only.
    Effects {
        side: Side,
        steps: Vec<PlanStep>,
        literal: String,
    },
    /// Every step applies on both; then the goal holds on `side` only.
    Goal { side: Side, steps: Vec<PlanStep> },
}

struct Node {
    c: State,
    r: State,
    parent: u32,
    /// The step that led here: the candidate's ground action and the reference's.
    via: (u32, u32),
    depth: usize,
}

/// The steps from the initial pair to node `i`, in `side`'s vocabulary.
fn path(nodes: &[Node], mut i: u32, pair: &Pair, side: Side) -> Vec<PlanStep> {
    let mut steps = Vec::new();
    while nodes[i as usize].parent != NONE {
        let (c, r) = nodes[i as usize].via;
        steps.push(match side {
            Side::Candidate => pair.step(side, c),
            Side::Reference => pair.step(side, r),
        });
        i = nodes[i as usize].parent;
    }
    steps.reverse();
    steps
}

/// Breadth-first over the pairs of states both sides reach by the same steps, within `bounds` and
/// before `deadline`. At most one difference is kept per kind, side and action schema (the
/// shortest), at most `keep` in all.
pub fn breadth_first(
    pair: &Pair,
    bounds: Bounds,
    deadline: Instant,
    keep: usize,
) -> (Breadth, Vec<Found>) {
    let mut found = Vec::new();
    let mut kinds: HashSet<(u8, Side, String)> = HashSet::default();
    let mut note = |key: (u8, Side, String), f: Found| {
        if found.len() < keep && kinds.insert(key) {
            found.push(f);
        }
    };
    let mut nodes = vec![Node {
        c: pair.c.initial(),
        r: pair.r.initial(),
        parent: NONE,
        via: (NONE, NONE),
        depth: 0,
    }];
    // The problem is one, so the initial states part only on a predicate derived on one side
    // and set by the problem on the other: an `effects` difference of no step.
    if let Some((literal, side)) = pair.parting_atom(&nodes[0].c, &nodes[0].r) {
        let steps = Vec::new();
        note(
            (2, side, String::new()),
            Found::Effects {
                side,
                steps,
                literal,
            },
        );
    }
    let mut visited: HashSet<(State, State)> = HashSet::default();
    visited.insert((nodes[0].c.clone(), nodes[0].r.clone()));
    let mut out = Breadth::default();
    let (mut app_c, mut app_r) = (Vec::new(), Vec::new());
    let mut full = false;
    let mut next = 0usize;
    while next < nodes.len() {
        if next.is_multiple_of(64) && Instant::now() >= deadline {
            out.cut_short = true;
            break;
        }
        let i = next;
        next += 1;
        let depth = nodes[i].depth;
        let gc = pair.c.goal_holds(&nodes[i].c);
        if gc != pair.r.goal_holds(&nodes[i].r) {
            let side = if gc { Side::Candidate } else { Side::Reference };
            let steps = path(&nodes, i as u32, pair, side);
            note((3, side, String::new()), Found::Goal { side, steps });
        }
        if depth >= bounds.depth {
            continue;
        }
        pair.c.applicable(&nodes[i].c, &mut app_c);
        pair.r.applicable(&nodes[i].r, &mut app_r);
        for (side, app, other_state) in [
            (Side::Reference, &app_r, &nodes[i].c),
            (Side::Candidate, &app_c, &nodes[i].r),
        ] {
            let other = pair.space(side.other());
            for &op in app {
                let takes = pair
                    .counterpart(side, op)
                    .is_some_and(|x| other.applies(other_state, x));
                if !takes {
                    let mut steps = path(&nodes, i as u32, pair, side);
                    steps.push(pair.step(side, op));
                    let action = steps[steps.len() - 1].action.clone();
                    note((1, side, action), Found::Step { side, steps });
                }
            }
        }
        let parent_same = pair.parting_atom(&nodes[i].c, &nodes[i].r).is_none();
        for &op in &app_c {
            let Some(rop) = pair
                .counterpart(Side::Candidate, op)
                .filter(|&x| pair.r.applies(&nodes[i].r, x))
            else {
                continue;
            };
            let c = pair.c.apply(&nodes[i].c, op);
            let r = pair.r.apply(&nodes[i].r, rop);
            if parent_same {
                if let Some((literal, side)) = pair.parting_atom(&c, &r) {
                    let mut steps = path(&nodes, i as u32, pair, side);
                    steps.push(pair.step(side, if side == Side::Candidate { op } else { rop }));
                    let action = pair.c.op_name(op).0.to_string();
                    note(
                        (2, side, action),
                        Found::Effects {
                            side,
                            steps,
                            literal,
                        },
                    );
                }
            }
            if full {
                continue;
            }
            let key = (c, r);
            if visited.contains(&key) {
                continue;
            }
            if nodes.len() >= bounds.states {
                full = true;
                continue;
            }
            visited.insert(key.clone());
            nodes.push(Node {
                c: key.0,
                r: key.1,
                parent: i as u32,
                via: (op, rop),
                depth: depth + 1,
            });
        }
    }
    out.states = nodes.len();
    let deepest = nodes.iter().map(|n| n.depth).max().unwrap_or(0);
    out.exhausted = !full && !out.cut_short && deepest < bounds.depth;
    // The nodes are in order of depth, and every node before `next` was expanded: every step
    // sequence as long as the first node not expanded was followed. With a full store every stored
    // node was still expanded, so every sequence as long as the deepest one stored was followed.
    out.depth = if out.cut_short {
        nodes.get(next).map_or(deepest, |n| n.depth)
    } else if out.exhausted || full {
        deepest
    } else {
        bounds.depth
    };
    (out, found)
}
