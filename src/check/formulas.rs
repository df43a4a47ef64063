//! Checks inside what goes beyond STRIPS: every literal of a formula, a `forall`/
//! `when` effect or a derived predicate's body gets the same checks as an action's literal, with
//! the quantified variables in scope (a quantified variable is not an undeclared parameter); a
//! quantified variable that shadows a parameter or an outer variable is reported, and so is an
//! undeclared type of one; rules that cannot be stratified as Fast Downward
//! stratifies (`model::strata`) are reported at the
//! rule that negates its own predicate. Goal formulas are checked as goal literals are, their variables in scope.

use super::case::variable_clash;
use super::domain::type_hint;
use super::index::Index;
use super::literals::{literal, mismatch, predicate_of};
use super::messages;
use crate::diagnostic::Diagnostic;
use crate::model::formula::{Effect, Formula};
use crate::model::{Action, Literal, Model, Param};

/// A walk over formulas and effects that reports each literal with the variables in scope.
struct Walk<'a, 'm> {
    ix: &'a Index<'m>,
    out: &'a mut Vec<Diagnostic>,
    path: String,
    /// Where the variables live, for messages: "action 'move'", "the goal".
    place: String,
    /// The parameters (of the action or derived predicate), then the quantified variables.
    scope: Vec<Param>,
    /// `Some(action)`: lifted literals (parameters, constants); `None`: the goal (objects).
    action: Option<&'a Action>,
}

impl Walk<'_, '_> {
    fn bind(&mut self, ps: &[Param]) -> usize {
        let n = self.scope.len();
        for (k, p) in ps.iter().enumerate() {
            let outer = self.scope.iter().any(|q| q.name == p.name);
            let repeated = ps[..k].iter().any(|q| q.name == p.name);
            if outer || repeated {
                self.out.push(messages::variable_shadows(
                    self.path.clone(),
                    &p.name,
                    &self.place,
                ));
            } else {
                let in_scope = self.scope.iter().chain(&ps[..k]).map(|q| q.name.as_str());
                if let Some(first) = variable_clash(in_scope, &p.name) {
                    self.out.push(messages::variable_case_clash(
                        self.path.clone(),
                        &p.name,
                        first,
                        &self.place,
                    ));
                }
            }
            for ty in &p.types {
                if !self.ix.types.contains(ty) {
                    let hint = type_hint(self.ix, ty);
                    self.out
                        .push(messages::undefined_type(self.path.clone(), ty, &hint));
                }
            }
        }
        self.scope.extend(ps.iter().cloned());
        n
    }

    fn literal(&mut self, l: &Literal) {
        let path = self.path.clone();
        let path = move || path.clone();
        match self.action {
            Some(a) => {
                // `literal` reads the action's name and parameters only.
                let syn = Action {
                    name: a.name.clone(),
                    params: self.scope.clone(),
                    ..Action::default()
                };
                literal(self.ix, &syn, l, &path, self.out);
            }
            None => self.goal_literal(l, &path),
        }
    }

    /// A goal literal: each argument a variable in scope, an object or a constant.
    fn goal_literal(&mut self, l: &Literal, path: &dyn Fn() -> String) {
        let ix = self.ix;
        let decl = predicate_of(ix, l, path, self.out);
        let mut detail = String::new();
        for (k, arg) in l.args.iter().enumerate() {
            let slot = decl.map(|d| d.params[k].types.as_slice());
            let ty: Vec<String> = if let Some(p) = self.scope.iter().rev().find(|p| &p.name == arg)
            {
                p.types.clone()
            } else if let Some(o) = ix.object(arg) {
                vec![o.ty_or_object().to_string()]
            } else {
                if !l.args[..k].contains(arg) {
                    self.out.push(messages::undefined_object(path(), arg));
                }
                continue;
            };
            if let Some(slot) = slot.filter(|s| !ty.is_empty() && !ix.types.fits(&ty, s)) {
                mismatch(&mut detail, arg, &ty, k, slot);
            }
        }
        if !detail.is_empty() {
            self.out
                .push(messages::predicate_mismatch(path(), &l.predicate, &detail));
        }
    }

    fn formula(&mut self, f: &Formula) {
        match f {
            Formula::Lit(l) => self.literal(l),
            Formula::And(v) | Formula::Or(v) => v.iter().for_each(|g| self.formula(g)),
            Formula::Not(g) => self.formula(g),
            Formula::Imply(a, b) => {
                self.formula(a);
                self.formula(b);
            }
            Formula::Exists(ps, g) | Formula::Forall(ps, g) => {
                let n = self.bind(ps);
                self.formula(g);
                self.scope.truncate(n);
            }
        }
    }

    fn effect(&mut self, e: &Effect) {
        match e {
            Effect::Lit(l) => {
                if l.is_equality() {
                    self.out.push(messages::equality_effect(
                        self.path.clone(),
                        &l.to_string(),
                        &self.place,
                    ));
                }
                self.literal(l)
            }
            Effect::And(v) => v.iter().for_each(|x| self.effect(x)),
            Effect::Forall(ps, x) => {
                let n = self.bind(ps);
                self.effect(x);
                self.scope.truncate(n);
            }
            Effect::When(c, x) => {
                self.formula(c);
                self.effect(x);
            }
        }
    }
}

/// The formulas and effects of action `ai` beyond its literals.
pub(crate) fn check_action(
    model: &Model,
    ix: &Index,
    ai: usize,
    a: &Action,
    out: &mut Vec<Diagnostic>,
) {
    for (field, literals, n) in [
        (
            "preconditions",
            a.preconditions.len(),
            a.precondition_formulas.len(),
        ),
        ("effects", a.effects.len(), a.compound_effects.len()),
    ] {
        if n == 0 {
            continue;
        }
        let list = model.action_pointer(ai, field);
        for j in 0..n {
            let mut w = Walk {
                ix,
                out: &mut *out,
                path: model.adl_pointer(&list, literals, j),
                place: format!("action '{}'", a.name),
                scope: a.params.clone(),
                action: Some(a),
            };
            if field == "preconditions" {
                w.formula(&a.precondition_formulas[j]);
            } else {
                w.effect(&a.compound_effects[j]);
            }
        }
    }
}

/// The derived predicates: each head declared with the same arity, each body checked with the
/// head's parameters in scope.
pub(crate) fn check_derived(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    for (i, d) in model.derived.iter().enumerate() {
        let head_path = format!("{}/signature", model.pointer("/derived", i));
        let head = Literal {
            negated: false,
            predicate: d.name.clone(),
            args: d.params.iter().map(|p| p.name.clone()).collect(),
        };
        let hp = head_path.clone();
        predicate_of(ix, &head, &move || hp.clone(), out);
        let syn = Action {
            name: d.name.clone(),
            ..Action::default()
        };
        let mut w = Walk {
            ix,
            out: &mut *out,
            path: head_path,
            place: format!("the derived predicate '{}'", d.name),
            scope: Vec::new(),
            action: Some(&syn),
        };
        w.bind(&d.params);
        w.path = format!("{}/formula", model.pointer("/derived", i));
        w.formula(&d.formula);
    }
    let fd = crate::model::strata::Rule::FastDownward;
    if let Err(e) = crate::model::strata::stratify(&model.derived, fd) {
        out.push(messages::unstratified_derived(
            format!("{}/formula", model.pointer("/derived", e.rule)),
            &model.derived[e.rule].name,
            &e,
        ));
    }
}

/// The goal's formulas, their variables in scope.
pub(crate) fn check_goal(model: &Model, ix: &Index, out: &mut Vec<Diagnostic>) {
    let literals = model.problem.goal.len();
    for (j, f) in model.problem.goal_formulas.iter().enumerate() {
        let mut w = Walk {
            ix,
            out: &mut *out,
            path: model.adl_pointer("/problem/goal", literals, j),
            place: "the goal".to_string(),
            scope: Vec::new(),
            action: None,
        };
        w.formula(f);
    }
}
