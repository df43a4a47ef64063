//! Checks of action costs and numeric values: the declared functions' types, each action's cost
//! term (function declared, arity, arguments that are parameters or constants of fitting types),
//! each numeric value of the initial state (function declared, arity, objects of fitting types),
//! and that the initial state gives the cost term a value for the action instances its static
//! preconditions allow.
//!
//! Which instances may need a value: those whose plain precondition literals over *static*
//! predicates (no effect or derived rule changes them; equality included) hold in the initial
//! state. An instance the static preconditions rule out needs none (e.g. `road-length` only for
//! pairs with a `road`). Whether an allowed instance is reachable needs the planner's grounding
//! (IPC Elevators gives `travel-slow` values only within each lift's block, and `lift-at` keeps the
//! lift there), so: no allowed instance with a value is an error (the action can never have its
//! cost; a warning in an imported domain, legal PDDL if the action is unreachable), and some
//! allowed instances without one while others have one is a warning. The search over the
//! parameters is bounded ([`MAX_NODES`]); past the bound the check stops with what it found.
//!
//! What Fast Downward reads (measured with its translator and search): a cost is a 32-bit signed
//! number, and `2^31 - 1` is its "infinite" cost, so a cost of [`MAX_COST`] (`2^31 - 2`) plans,
//! `2^31 - 1` makes the action unusable (the task is reported unsolvable) and anything above stops
//! the search reading its input (exit 33). An action's whole-number cost, and every initial value
//! of a function some cost term uses, must therefore be at most [`MAX_COST`] (cost-out-of-range;
//! values of functions no cost uses are never read). The translator also refuses `total-cost`
//! itself as a cost term (total-cost-in-cost) and two different initial values of one ground
//! term (conflicting-function-value; the same value twice is accepted).

use super::case::{clashes, Decl};
use super::domain::type_hint;
use super::index::Index;
use super::literals::{ground_args, mismatch, plural};
use super::messages::{self, Missing};
use crate::diagnostic::Diagnostic;
use crate::model::formula::{Cost, FunctionDecl};
use crate::model::{Action, Literal, Model, Param};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

/// Search nodes per action cost term when looking for instances without a value.
pub(crate) const MAX_NODES: usize = 2_000_000;

/// The implicit `total-cost` function (no parameters).
const TOTAL_COST: &str = "total-cost";

/// The largest action cost Fast Downward plans with: `2^31 - 2` (`2^31 - 1` is its infinity).
pub const MAX_COST: u64 = i32::MAX as u64 - 1;

/// Declared functions by name (first declaration).
fn functions(model: &Model) -> HashMap<&str, &FunctionDecl> {
    let mut map = HashMap::default();
    for f in &model.functions {
        map.entry(f.name.as_str()).or_insert(f);
    }
    map
}

/// The parameters of a function, `None` when it is not declared (`total-cost` has none).
fn params_of<'m>(fs: &HashMap<&str, &'m FunctionDecl>, name: &str) -> Option<&'m [Param]> {
    match fs.get(name) {
        Some(f) => Some(f.params.as_slice()),
        None if name == TOTAL_COST => Some(&[]),
        None => None,
    }
}

/// The function declarations: their parameter types are declared.
pub(crate) fn check_functions(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    for (i, f) in model.functions.iter().enumerate() {
        let path = model.pointer("/functions", i);
        let mut seen: Vec<&str> = Vec::new();
        for ty in f.params.iter().flat_map(|p| &p.types) {
            if !ix.types.contains(ty) && !seen.contains(&ty.as_str()) {
                seen.push(ty);
                out.push(messages::undefined_type(
                    path.clone(),
                    ty,
                    &type_hint(ix, ty),
                ));
            }
        }
    }
    let decls = model.functions.iter().enumerate().map(|(i, f)| Decl {
        name: &f.name,
        kind: "function",
        model,
        list: "/functions",
        index: i,
        field: None,
    });
    clashes(decls, 0, out);
}

/// Looks the function up and checks the arity; the parameters when they match one to one.
fn function_of<'m>(
    fs: &HashMap<&str, &'m FunctionDecl>,
    name: &str,
    args: usize,
    place: &str,
    path: &str,
    out: &mut Vec<Diagnostic>,
) -> Option<&'m [Param]> {
    let Some(params) = params_of(fs, name) else {
        out.push(messages::undefined_function(path.into(), name, place));
        return None;
    };
    if params.len() != args {
        let detail = format!(
            "it is defined with {} parameter{} but used with {} argument{}",
            params.len(),
            plural(params.len()),
            args,
            plural(args)
        );
        out.push(messages::function_mismatch(path.into(), name, &detail));
        return None;
    }
    Some(params)
}

/// The cost term of action `ai`: function, arity, arguments, and values for the instances that
/// need one.
pub(crate) fn check_action_cost(
    model: &Model,
    ix: &Index,
    ai: usize,
    a: &Action,
    out: &mut Vec<Diagnostic>,
) {
    if model.actions[ai].cost.is_none() {
        return;
    }
    let path = model.action_pointer(ai, "cost");
    let (function, args) = match &model.actions[ai].cost {
        None => return,
        Some(Cost::Number(n)) => {
            if *n > MAX_COST {
                out.push(messages::cost_out_of_range(
                    path,
                    &format!("The cost {n} of action '{}'", a.name),
                    *n,
                    MAX_COST,
                ));
            }
            return;
        }
        Some(Cost::Term { function, .. }) if function == TOTAL_COST => {
            out.push(messages::total_cost_in_cost(path, &a.name));
            return;
        }
        Some(Cost::Term { function, args }) => (function, args),
    };
    let fs = functions(model);
    let place = format!("the cost of action '{}'", a.name);
    let decl = function_of(&fs, function, args.len(), &place, &path, out);
    let mut detail = String::new();
    let mut resolved = true;
    for (k, arg) in args.iter().enumerate() {
        let slot = decl.map(|d| d[k].types.as_slice());
        let ty: Vec<String> = if let Some(p) = a.params.iter().find(|p| &p.name == arg) {
            p.types.clone()
        } else if let Some(&(_, c)) = ix.constants.get(arg.as_str()) {
            vec![c.ty_or_object().to_string()]
        } else {
            resolved = false;
            if !args[..k].contains(arg) {
                let hint = if ix.types.ignoring_case(arg).is_some() {
                    format!(" '{arg}' is a type: a cost term takes parameters of the action or constants of the domain.")
                } else if ix.objects.contains_key(arg.as_str()) {
                    format!(" '{arg}' is an object of the problem: an action can only use its parameters and the constants of the domain.")
                } else {
                    String::new()
                };
                out.push(messages::undeclared_parameter(
                    path.clone(),
                    arg,
                    &a.name,
                    &hint,
                ));
            }
            continue;
        };
        if let Some(slot) = slot.filter(|s| !ix.types.fits(&ty, s)) {
            mismatch(&mut detail, arg, &ty, k, slot);
        }
    }
    if !detail.is_empty() {
        out.push(messages::cost_wrong_type_use(
            path.clone(),
            function,
            &a.name,
            &detail,
        ));
    } else if decl.is_some() && resolved {
        let values = Values::new(model, ix);
        if let Some(m) = Instances::new(model, ix, a, args).missing(function, &values) {
            out.push(messages::missing_function_value(
                path,
                &a.name,
                &format!("{function}({})", args.join(", ")),
                &m,
            ));
        }
    }
}

/// The numeric values of the initial state: declared function, arity, objects of fitting types;
/// one value per ground term; a value a cost term reads at most [`MAX_COST`].
pub(crate) fn check_numeric_init(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    let fs = functions(model);
    let literals = model.problem.init.len();
    let costs: HashSet<&str> = model
        .actions
        .iter()
        .filter_map(|a| match &a.cost {
            Some(Cost::Term { function, .. }) => Some(function.as_str()),
            _ => None,
        })
        .collect();
    let mut first: HashMap<String, (u64, String)> = HashMap::default();
    for (j, n) in model.problem.numeric_init.iter().enumerate() {
        let path = model.adl_pointer("/problem/init", literals, j);
        let term = || format!("{}({})", n.function, n.args.join(", "));
        match first.entry(key(&n.function, n.args.iter().map(String::as_str))) {
            std::collections::hash_map::Entry::Vacant(v) => {
                v.insert((n.value, path.clone()));
            }
            std::collections::hash_map::Entry::Occupied(o) => {
                let (value, at) = o.get();
                if *value != n.value {
                    out.push(messages::conflicting_function_value(
                        path.clone(),
                        &term(),
                        *value,
                        at,
                        n.value,
                    ));
                }
            }
        }
        if n.value > MAX_COST && costs.contains(n.function.as_str()) {
            out.push(messages::cost_out_of_range(
                path.clone(),
                &format!("The value {} of '{}', a cost term,", n.value, term()),
                n.value,
                MAX_COST,
            ));
        }
        let Some(decl) = function_of(
            &fs,
            &n.function,
            n.args.len(),
            "the initial state",
            &path,
            out,
        ) else {
            continue;
        };
        let detail = ground_args(ix, &n.args, Some(decl), &|| path.clone(), out);
        if !detail.is_empty() {
            out.push(messages::function_mismatch(path, &n.function, &detail));
        }
    }
}

/// The ground terms the initial state gives a value, as `function\0arg\0arg` (built once per
/// check run, in the index).
struct Values<'i>(&'i HashSet<String>);

impl<'i> Values<'i> {
    fn new(model: &Model, ix: &'i Index) -> Values<'i> {
        Values(ix.numeric_values.get_or_init(|| {
            model
                .problem
                .numeric_init
                .iter()
                .map(|n| key(&n.function, n.args.iter().map(String::as_str)))
                .collect()
        }))
    }
}

fn key<'a>(function: &str, args: impl Iterator<Item = &'a str>) -> String {
    let mut k = String::new();
    key_into(&mut k, function, args);
    k
}

/// [`key`], written into `k` (its allocation reused).
fn key_into<'a>(k: &mut String, function: &str, args: impl Iterator<Item = &'a str>) {
    k.clear();
    k.push_str(function);
    for a in args {
        k.push('\0');
        k.push_str(a);
    }
}

/// A static precondition literal over the variables of the search (by index) and constants.
struct Constraint<'m> {
    lit: &'m Literal,
    /// Per argument: `Ok(variable index)` or `Err(constant)`.
    args: Vec<Result<usize, &'m str>>,
    /// The constraint is checked once this many variables are bound.
    ready: usize,
}

/// The action's instances, over the parameters of its cost term and those linked to them by
/// static preconditions.
struct Instances<'m> {
    ix: &'m Index<'m>,
    /// The variables, cost-term parameters first, and the objects each may take.
    vars: Vec<&'m str>,
    domains: Vec<Vec<&'m str>>,
    /// Variables of the cost term: the first `cost_vars` of `vars`.
    cost_vars: usize,
    /// Per cost argument: `Ok(variable index)` or `Err(constant)`.
    cost_args: Vec<Result<usize, &'m str>>,
    constraints: Vec<Constraint<'m>>,
}

fn is_static(ix: &Index, l: &Literal) -> bool {
    l.is_equality()
        || (ix.predicates.contains_key(l.predicate.as_str())
            && ix
                .usage
                .get(l.predicate.as_str())
                .is_none_or(|u| !u.in_add_effect && !u.in_del_effect))
}

impl<'m> Instances<'m> {
    fn new(model: &'m Model, ix: &'m Index<'m>, a: &'m Action, args: &'m [String]) -> Self {
        let param = |name: &str| a.params.iter().position(|p| p.name == name);
        let mut vars: Vec<usize> = Vec::new();
        for arg in args {
            if let Some(p) = param(arg) {
                if !vars.contains(&p) {
                    vars.push(p);
                }
            }
        }
        let cost_vars = vars.len();
        let statics: Vec<&Literal> = a
            .preconditions
            .iter()
            .filter(|l| is_static(ix, l))
            .filter(|l| {
                l.args
                    .iter()
                    .all(|x| param(x).is_some() || ix.constants.contains_key(x.as_str()))
            })
            .collect();
        // Close the variables over the static literals that share one with them.
        let mut used = vec![false; statics.len()];
        let mut changed = true;
        while changed {
            changed = false;
            for (i, l) in statics.iter().enumerate() {
                let ps: Vec<usize> = l.args.iter().filter_map(|x| param(x)).collect();
                if !used[i] && ps.iter().any(|p| vars.contains(p)) {
                    used[i] = true;
                    changed = true;
                    for p in ps {
                        if !vars.contains(&p) {
                            vars.push(p);
                        }
                    }
                }
            }
        }
        let var_of = |x: &'m str| -> Result<usize, &'m str> {
            match param(x) {
                Some(p) => Ok(vars.iter().position(|&v| v == p).unwrap_or(usize::MAX)),
                None => Err(x),
            }
        };
        let mut constraints = Vec::new();
        for (i, l) in statics.iter().enumerate() {
            let args: Vec<_> = l.args.iter().map(|x| var_of(x)).collect();
            let all_vars = args.iter().all(|x| x.map_or(true, |v| v != usize::MAX));
            if !all_vars {
                continue; // a static literal over other parameters only
            }
            let ready = args
                .iter()
                .filter_map(|x| x.ok())
                .max()
                .map_or(0, |m| m + 1);
            if used[i] || ready == 0 {
                constraints.push(Constraint {
                    lit: l,
                    args,
                    ready,
                });
            }
        }
        let objects: Vec<&'m crate::model::ObjectDecl> = model
            .problem
            .objects
            .iter()
            .chain(&model.constants)
            .collect();
        let domains = vars
            .iter()
            .map(|&p| {
                let types = &a.params[p].types;
                let mut seen = HashSet::default();
                objects
                    .iter()
                    .filter(|o| types.is_empty() || ix.types.fits(&[o.ty_or_object()], types))
                    .map(|o| o.name.as_str())
                    .filter(|n| seen.insert(*n))
                    .collect()
            })
            .collect();
        Instances {
            ix,
            vars: vars.iter().map(|&p| a.params[p].name.as_str()).collect(),
            domains,
            cost_vars,
            cost_args: args.iter().map(|x| var_of(x)).collect(),
            constraints,
        }
    }

    fn holds(&self, c: &Constraint, binding: &[&str], buf: &mut Vec<String>) -> bool {
        // The strings of `buf` are rewritten in place: no allocation once they have grown.
        buf.resize_with(c.args.len(), String::new);
        for (b, x) in buf.iter_mut().zip(&c.args) {
            b.clear();
            b.push_str(match x {
                Ok(v) => binding[*v],
                Err(k) => k,
            });
        }
        let positive = if c.lit.is_equality() {
            buf.len() == 2 && buf[0] == buf[1]
        } else {
            self.ix
                .init_true
                .contains(&(c.lit.predicate.as_str(), buf.as_slice()))
        };
        positive != c.lit.negated
    }

    /// Whether every constraint that becomes checkable with `depth` variables bound holds.
    fn consistent(&self, binding: &[&str], depth: usize, buf: &mut Vec<String>) -> bool {
        self.constraints
            .iter()
            .filter(|c| c.ready == depth)
            .all(|c| self.holds(c, binding, buf))
    }

    /// The first instance (in object order) whose cost term has no value, with a count of the
    /// others.
    fn missing(&self, function: &str, values: &Values<'_>) -> Option<Missing> {
        let mut buf = Vec::new();
        if !self.consistent(&[], 0, &mut buf) {
            return None;
        }
        let mut s = Search {
            inst: self,
            function,
            values,
            binding: Vec::with_capacity(self.vars.len()),
            nodes: 0,
            first: None,
            count: 0,
            any_valued: false,
            buf,
            key: String::new(),
        };
        s.cost_level();
        let stopped = s.nodes >= MAX_NODES;
        let (example, binding) = s.first?;
        Some(Missing {
            example,
            binding,
            more: s.count - 1,
            stopped,
            partial: s.any_valued,
        })
    }
}

struct Search<'s, 'm> {
    inst: &'s Instances<'m>,
    function: &'s str,
    values: &'s Values<'s>,
    binding: Vec<&'m str>,
    nodes: usize,
    /// The first ground term without a value, with the binding that needs it; how many in all.
    first: Option<(String, String)>,
    count: usize,
    /// Whether some instance allowed by the static preconditions has a value.
    any_valued: bool,
    buf: Vec<String>,
    /// The lookup key of the current ground term (reused).
    key: String,
}

impl<'m> Search<'_, 'm> {
    /// The cost term's arguments under the current binding.
    fn ground(&self) -> impl Iterator<Item = &'m str> + '_ {
        self.inst.cost_args.iter().map(|x| match x {
            Ok(v) => self.binding[*v],
            Err(k) => k,
        })
    }

    /// Binds the cost term's variables; at a full binding, looks the value up and, without one,
    /// asks whether the other linked variables can be bound.
    fn cost_level(&mut self) {
        let depth = self.binding.len();
        if self.nodes >= MAX_NODES {
            return;
        }
        if depth == self.inst.cost_vars {
            let mut k = std::mem::take(&mut self.key);
            key_into(&mut k, self.function, self.ground());
            let valued = self.values.0.contains(&k);
            self.key = k;
            if valued {
                if !self.any_valued && self.extends() {
                    self.any_valued = true;
                }
            } else if self.extends() {
                self.count += 1;
                if self.first.is_none() {
                    let binding: Vec<String> = (0..depth)
                        .map(|v| format!("{} = {}", self.inst.vars[v], self.binding[v]))
                        .collect();
                    let ground: Vec<&str> = self.ground().collect();
                    self.first = Some((
                        format!("{}({})", self.function, ground.join(", ")),
                        binding.join(", "),
                    ));
                }
            }
            return;
        }
        let inst = self.inst;
        for &o in &inst.domains[depth] {
            self.nodes += 1;
            self.binding.push(o);
            if inst.consistent(&self.binding, depth + 1, &mut self.buf) {
                self.cost_level();
            }
            self.binding.pop();
            if self.nodes >= MAX_NODES {
                return;
            }
        }
    }

    /// Whether the remaining variables can be bound so that every static literal holds (the
    /// binding is left as it was).
    fn extends(&mut self) -> bool {
        let depth = self.binding.len();
        if depth == self.inst.vars.len() {
            return true;
        }
        let inst = self.inst;
        for &o in &inst.domains[depth] {
            self.nodes += 1;
            if self.nodes >= MAX_NODES {
                return false;
            }
            self.binding.push(o);
            let ok = inst.consistent(&self.binding, depth + 1, &mut self.buf) && self.extends();
            self.binding.pop();
            if ok {
                return true;
            }
        }
        false
    }
}
