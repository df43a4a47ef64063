//! Which ground action instances exist, as far as their cost decides, and what each costs: the one
//! rule grounding, both plan simulations and [`super::plan_cost`] read. As in Fast Downward's
//! translator (its exploration rule of an action requires `@def-f(args)`, a fact only the initial
//! state's numeric values give), an instance whose cost term `f(args)` has no value in the initial
//! state does not exist: it is never grounded, and a plan step naming it fails (`undefined-cost`).

use crate::model::formula::Cost;
use crate::model::Model;
use rustc_hash::FxHashMap;

/// An argument of a cost term: a parameter of the action, an object, or a name that is neither
/// (the term then has no value for any instance).
#[derive(Clone, Copy, Debug)]
enum Arg {
    Param(usize),
    Obj(u32),
    Unknown,
}

#[derive(Clone, Debug)]
enum ActionCost {
    /// No cost given: 0 (under the metric).
    None,
    Number(u64),
    Term {
        function: u32,
        args: Vec<Arg>,
    },
}

/// The cost of every model action and the initial numeric values its terms read.
#[derive(Clone, Debug)]
pub(crate) struct CostTerms {
    actions: Vec<ActionCost>,
    /// `[function, objects...]` → value, from the initial state.
    values: FxHashMap<Box<[u32]>, u64>,
    /// Object names, lowercase (names are case-insensitive, as in PDDL) → object index.
    objects: FxHashMap<String, u32>,
    /// Object names as declared, by index (for messages).
    names: Vec<String>,
    functions: Vec<String>,
}

/// Why an instance does not exist: its cost term, ground, has no value.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Undefined {
    /// `road_length(a, c)`.
    pub ground: String,
}

/// The objects of a model in the order a task numbers them: constants, then the problem's
/// objects, each name once (its first declaration).
pub(crate) fn object_names(model: &Model) -> Vec<String> {
    let mut seen = std::collections::HashSet::new();
    model
        .constants
        .iter()
        .chain(&model.problem.objects)
        .filter(|o| seen.insert(o.name.as_str()))
        .map(|o| o.name.clone())
        .collect()
}

impl CostTerms {
    /// The costs of `model`'s actions over `objects` (its objects as a task numbers them:
    /// [`object_names`]).
    pub(crate) fn new(model: &Model, objects: &[String]) -> CostTerms {
        let mut c = CostTerms {
            actions: Vec::with_capacity(model.actions.len()),
            values: FxHashMap::default(),
            objects: FxHashMap::default(),
            names: objects.to_vec(),
            functions: Vec::new(),
        };
        for (i, o) in objects.iter().enumerate() {
            c.objects.entry(o.to_ascii_lowercase()).or_insert(i as u32);
        }
        for (i, a) in model.actions.iter().enumerate() {
            let cost = match &model.actions[i].cost {
                None => ActionCost::None,
                Some(Cost::Number(n)) => ActionCost::Number(*n),
                Some(Cost::Term { function, args }) => {
                    let function = c.function(function);
                    let args = args
                        .iter()
                        .map(|x| {
                            match a.params.iter().position(|p| p.name.eq_ignore_ascii_case(x)) {
                                Some(j) => Arg::Param(j),
                                None => c.object(x).map_or(Arg::Unknown, Arg::Obj),
                            }
                        })
                        .collect();
                    ActionCost::Term { function, args }
                }
            };
            c.actions.push(cost);
        }
        for n in &model.problem.numeric_init {
            let Some(f) = c.function_index(&n.function) else {
                continue;
            };
            let key: Option<Vec<u32>> = std::iter::once(Some(f))
                .chain(n.args.iter().map(|a| c.object(a)))
                .collect();
            if let Some(k) = key {
                c.values.insert(k.into_boxed_slice(), n.value);
            }
        }
        c
    }

    fn function(&mut self, name: &str) -> u32 {
        let lower = name.to_ascii_lowercase();
        match self.functions.iter().position(|f| *f == lower) {
            Some(i) => i as u32,
            None => {
                self.functions.push(lower);
                self.functions.len() as u32 - 1
            }
        }
    }

    fn function_index(&self, name: &str) -> Option<u32> {
        let lower = name.to_ascii_lowercase();
        self.functions
            .iter()
            .position(|f| *f == lower)
            .map(|i| i as u32)
    }

    /// The index of an object named `name` (any case).
    pub(crate) fn object(&self, name: &str) -> Option<u32> {
        self.objects.get(&name.to_ascii_lowercase()).copied()
    }

    /// The cost of model action `ai` with its parameters bound to the objects `binding`: a number,
    /// 0 without a cost, or the initial value of its cost term; `Err` when the term has none (the
    /// instance does not exist). An action index the table does not know (a hidden goal action,
    /// a rule) costs 0.
    pub(crate) fn cost(&self, ai: usize, binding: &[u32]) -> Result<u64, Undefined> {
        match self.actions.get(ai) {
            None | Some(ActionCost::None) => Ok(0),
            Some(ActionCost::Number(n)) => Ok(*n),
            Some(ActionCost::Term { function, args }) => {
                let mut key = Vec::with_capacity(args.len() + 1);
                key.push(*function);
                for a in args {
                    match *a {
                        Arg::Param(j) => match binding.get(j) {
                            Some(&o) => key.push(o),
                            None => return Err(self.undefined(*function, args, binding)),
                        },
                        Arg::Obj(o) => key.push(o),
                        Arg::Unknown => return Err(self.undefined(*function, args, binding)),
                    }
                }
                self.values
                    .get(key.as_slice())
                    .copied()
                    .ok_or_else(|| self.undefined(*function, args, binding))
            }
        }
    }

    fn undefined(&self, function: u32, args: &[Arg], binding: &[u32]) -> Undefined {
        let names: Vec<String> = args
            .iter()
            .map(|a| match *a {
                Arg::Param(j) => binding
                    .get(j)
                    .map_or("?".to_string(), |&o| self.object_name(o)),
                Arg::Obj(o) => self.object_name(o),
                Arg::Unknown => "?".to_string(),
            })
            .collect();
        Undefined {
            ground: format!(
                "{}({})",
                self.functions[function as usize],
                names.join(", ")
            ),
        }
    }

    fn object_name(&self, o: u32) -> String {
        self.names
            .get(o as usize)
            .cloned()
            .unwrap_or_else(|| "?".to_string())
    }
}
