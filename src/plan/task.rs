//! The lifted task: the model with names resolved to indices (objects, predicates, parameters), the
//! shared input of grounding, search, validation and analysis.

use crate::model::{Literal, Model, TypeTable, OBJECT};
use std::collections::HashMap;

/// An argument of a lifted atom: a parameter of the action, or a fixed object (a constant).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Term {
    Param(usize),
    Obj(u32),
}

/// A lifted atom `pred(args)`; `src` is the literal's index in the action's source list.
#[derive(Clone, Debug)]
pub(crate) struct Atom {
    pub pred: u32,
    pub args: Vec<Term>,
    pub src: usize,
}

#[derive(Clone, Debug)]
pub(crate) struct Equality {
    pub a: Term,
    pub b: Term,
    pub negated: bool,
    pub src: usize,
}

#[derive(Clone, Debug)]
pub(crate) struct LAction {
    pub name: String,
    /// For each parameter, the objects its type admits (sorted).
    pub candidates: Vec<Vec<u32>>,
    pub pre: Vec<Atom>,
    pub neg: Vec<Atom>,
    pub eq: Vec<Equality>,
    pub add: Vec<Atom>,
    pub del: Vec<Atom>,
}

/// A ground goal literal; `src` is its index in `problem.goal`.
#[derive(Clone, Debug)]
pub(crate) struct GoalLit {
    pub negated: bool,
    pub pred: u32,
    pub args: Vec<u32>,
    pub src: usize,
}

#[derive(Clone, Debug)]
pub(crate) struct Task {
    pub objects: Vec<String>,
    pub object_types: Vec<String>,
    pub object_index: HashMap<String, u32>,
    pub types: TypeTable,
    pub predicates: Vec<String>,
    pub pred_index: HashMap<String, u32>,
    pub actions: Vec<LAction>,
    /// Ground positive init atoms as (pred, args); negative and equality init literals are dropped
    /// (closed world).
    pub init: Vec<(u32, Vec<u32>)>,
    pub goal: Vec<GoalLit>,
    /// Ground equality goals that are false (`a == b` with distinct objects, or `a != a`): source indices.
    pub false_goals: Vec<usize>,
    /// Predicates that appear in some action effect (added or deleted).
    pub fluent: Vec<bool>,
}

impl Task {
    /// Resolves every name of the model. Errors name the offending entry: an argument that is neither
    /// a parameter nor an object, an equality with other than two arguments, equality in an effect.
    pub fn compile(model: &Model) -> Result<Task, String> {
        if let Some(why) = crate::plan::beyond::refusal(model) {
            return Err(why);
        }
        let types = TypeTable::new(&model.types);
        let mut t = Task {
            objects: Vec::new(),
            object_types: Vec::new(),
            object_index: HashMap::new(),
            types,
            predicates: Vec::new(),
            pred_index: HashMap::new(),
            actions: Vec::new(),
            init: Vec::new(),
            goal: Vec::new(),
            false_goals: Vec::new(),
            fluent: Vec::new(),
        };
        for o in model.constants.iter().chain(&model.problem.objects) {
            if !t.object_index.contains_key(&o.name) {
                t.object_index
                    .insert(o.name.clone(), t.objects.len() as u32);
                t.objects.push(o.name.clone());
                t.object_types.push(o.ty_or_object().to_string());
            }
        }
        for p in &model.predicates {
            t.pred(&p.name);
        }
        for a in &model.actions {
            let la = t.action(a)?;
            t.actions.push(la);
        }
        t.fluent = vec![false; t.predicates.len()];
        for a in &t.actions {
            for at in a.add.iter().chain(&a.del) {
                t.fluent[at.pred as usize] = true;
            }
        }
        for (i, l) in model.problem.init.iter().enumerate() {
            if l.negated || l.is_equality() {
                continue;
            }
            let args = t.ground_args(l, &format!("initial state entry {i}"))?;
            let p = t.pred(&l.predicate);
            t.init.push((p, args));
        }
        for (i, l) in model.problem.goal.iter().enumerate() {
            let args = t.ground_args(l, &format!("goal entry {i}"))?;
            if l.is_equality() {
                if args.len() != 2 {
                    return Err(format!(
                        "goal entry {i} '{l}': equality needs two arguments"
                    ));
                }
                if (args[0] == args[1]) == l.negated {
                    t.false_goals.push(i);
                }
                continue;
            }
            let p = t.pred(&l.predicate);
            t.goal.push(GoalLit {
                negated: l.negated,
                pred: p,
                args,
                src: i,
            });
        }
        t.fluent.resize(t.predicates.len(), false);
        Ok(t)
    }

    pub fn pred(&mut self, name: &str) -> u32 {
        if let Some(&i) = self.pred_index.get(name) {
            return i;
        }
        let i = self.predicates.len() as u32;
        self.predicates.push(name.to_string());
        self.pred_index.insert(name.to_string(), i);
        i
    }

    /// Whether an object of type `ty` fits a parameter typed `types` (empty = untyped = OBJECT).
    pub fn fits(&self, ty: &str, types: &[String]) -> bool {
        types.is_empty() || types.iter().any(|t| self.types.is_subtype(ty, t))
    }

    fn ground_args(&self, l: &Literal, what: &str) -> Result<Vec<u32>, String> {
        l.args
            .iter()
            .map(|a| {
                self.object_index.get(a).copied().ok_or_else(|| {
                    format!("invalid model: {what} '{l}' uses '{a}', which is not a declared object or constant")
                })
            })
            .collect()
    }

    fn action(&mut self, a: &crate::model::Action) -> Result<LAction, String> {
        let candidates = a
            .params
            .iter()
            .map(|p| {
                (0..self.objects.len() as u32)
                    .filter(|&o| self.fits(&self.object_types[o as usize], &p.types))
                    .collect()
            })
            .collect();
        let mut la = LAction {
            name: a.name.clone(),
            candidates,
            pre: Vec::new(),
            neg: Vec::new(),
            eq: Vec::new(),
            add: Vec::new(),
            del: Vec::new(),
        };
        for (j, l) in a.preconditions.iter().enumerate() {
            let args = self.terms(a, l, "precondition", j)?;
            if l.is_equality() {
                if args.len() != 2 {
                    return Err(format!(
                        "invalid model: action '{}' precondition {j} '{l}': equality needs two arguments",
                        a.name
                    ));
                }
                la.eq.push(Equality {
                    a: args[0],
                    b: args[1],
                    negated: l.negated,
                    src: j,
                });
                continue;
            }
            let atom = Atom {
                pred: self.pred(&l.predicate),
                args,
                src: j,
            };
            if l.negated {
                la.neg.push(atom);
            } else {
                la.pre.push(atom);
            }
        }
        for (j, l) in a.effects.iter().enumerate() {
            if l.is_equality() {
                return Err(format!(
                    "equality in an effect is not supported: action '{}' effect {j} '{l}' (an effect cannot make two objects equal)",
                    a.name
                ));
            }
            let atom = Atom {
                args: self.terms(a, l, "effect", j)?,
                pred: self.pred(&l.predicate),
                src: j,
            };
            if l.negated {
                la.del.push(atom);
            } else {
                la.add.push(atom);
            }
        }
        Ok(la)
    }

    fn terms(
        &self,
        a: &crate::model::Action,
        l: &Literal,
        what: &str,
        j: usize,
    ) -> Result<Vec<Term>, String> {
        l.args
            .iter()
            .map(|arg| {
                if let Some(i) = a.params.iter().position(|p| &p.name == arg) {
                    Ok(Term::Param(i))
                } else if let Some(&o) = self.object_index.get(arg) {
                    Ok(Term::Obj(o))
                } else {
                    Err(format!(
                        "invalid model: action '{}' {what} {j} '{l}' uses '{arg}', which is neither a parameter of the action nor a declared constant or object",
                        a.name
                    ))
                }
            })
            .collect()
    }

    /// The type name of an object, for messages.
    pub fn type_of(&self, o: u32) -> &str {
        self.object_types
            .get(o as usize)
            .map(String::as_str)
            .unwrap_or(OBJECT)
    }

    /// `pred(a, b)` text of a ground atom.
    pub fn atom_text(&self, pred: u32, args: &[u32]) -> String {
        let names: Vec<&str> = args
            .iter()
            .map(|&o| self.objects[o as usize].as_str())
            .collect();
        format!("{}({})", self.predicates[pred as usize], names.join(", "))
    }
}

/// Substitutes a binding into lifted terms.
pub(crate) fn bind(args: &[Term], binding: &[u32]) -> Vec<u32> {
    args.iter()
        .map(|t| match *t {
            Term::Param(i) => binding[i],
            Term::Obj(o) => o,
        })
        .collect()
}
