//! Reading the model's fields beyond STRIPS: which list entries are plain literals and which are
//! formulas, compound effects or numeric values, an action's `"cost"`, the problem's `"metric"`,
//! the `"derived"` rules and the `"origin"` mark of an imported model. Every unreadable part becomes a diagnostic, as in `read`.

use super::formula::{Cost, Derived, Effect, Formula, FunctionDecl, NumericFact};
use super::formula_syntax as fsyntax;
use super::read_fields::{shape, syntax_diag, Entry, Reader, DERIVED_KEYS, ORIGIN_KEY};
use super::syntax::{self, SyntaxError};
use super::Literal;
use serde_json::{Map, Value};

pub(super) fn precondition_entry(s: &str) -> Result<Entry<Literal, Formula>, SyntaxError> {
    Ok(match fsyntax::parse_formula(s)? {
        Formula::Lit(l) => Entry::Plain(l),
        f => Entry::Beyond(f),
    })
}

pub(super) fn effect_entry(s: &str) -> Result<Entry<Literal, Effect>, SyntaxError> {
    Ok(match fsyntax::parse_effect(s)? {
        Effect::Lit(l) => Entry::Plain(l),
        e => Entry::Beyond(e),
    })
}

/// An initial fact or a numeric value; the error reported is the one that read further.
pub(super) fn init_entry(s: &str) -> Result<Entry<Literal, NumericFact>, SyntaxError> {
    match syntax::parse_literal(s) {
        Ok(l) => Ok(Entry::Plain(l)),
        Err(e) => match fsyntax::parse_numeric_fact(s) {
            Ok(f) => Ok(Entry::Beyond(f)),
            Err(n) if n.column > e.column => Err(n),
            Err(_) => Err(e),
        },
    }
}

pub(super) fn function_decl(s: &str) -> Result<FunctionDecl, SyntaxError> {
    syntax::parse_signature(s).map(|sig| FunctionDecl {
        name: sig.name,
        params: sig.params,
    })
}

impl Reader {
    /// An action's `"cost"`: a whole number, or a string holding a number or a function term.
    pub(super) fn cost(&mut self, a: &Map<String, Value>, path: &str) -> Option<Cost> {
        let at = format!("{path}/cost");
        let what = "a whole number such as 3 or a function term such as \"road_length(from, to)\"";
        match a.get("cost")? {
            Value::Number(n) => match n.as_u64() {
                Some(k) => Some(Cost::Number(k)),
                None => {
                    self.diags.push(shape(
                        &at,
                        "The cost must be a whole number of at least 0",
                        what,
                        &Value::Number(n.clone()),
                    ));
                    None
                }
            },
            Value::String(s) => match fsyntax::parse_cost(s) {
                Ok(c) => Some(c),
                Err(e) => {
                    self.diags.push(syntax_diag(&at, s, what, &e));
                    None
                }
            },
            Value::Null => None,
            other => {
                self.diags.push(shape(
                    &at,
                    "The cost must be a number or a string",
                    what,
                    other,
                ));
                None
            }
        }
    }

    /// `"origin": "pddl"`, or `{"from": "pddl", "findings": [diagnostic, ...]}` for a model
    /// imported from files with faults (see [`super::Origin`]).
    pub(super) fn origin(&mut self, obj: &Map<String, Value>) {
        let expected = "\"pddl\", or {\"from\": \"pddl\", \"findings\": [...]} with the import's diagnostics, or leave the field out";
        let found = match obj.get(ORIGIN_KEY) {
            None => return,
            Some(Value::String(s)) if s == "pddl" => {
                self.model.origin.imported = true;
                return;
            }
            Some(Value::Object(o))
                if o.get("from").and_then(Value::as_str) == Some("pddl")
                    && o.keys().all(|k| k == "from" || k == "findings") =>
            {
                match o.get("findings").map(|f| {
                    serde_json::from_value::<Vec<crate::diagnostic::Diagnostic>>(f.clone())
                }) {
                    None => {
                        self.model.origin.imported = true;
                        return;
                    }
                    Some(Ok(findings)) => {
                        self.model.origin.imported = true;
                        self.model.origin.findings = findings;
                        return;
                    }
                    Some(Err(_)) => &obj[ORIGIN_KEY],
                }
            }
            Some(other) => other,
        };
        self.diags.push(shape(
            "/origin",
            "The field 'origin' marks a model imported from PDDL",
            expected,
            found,
        ));
    }

    /// The problem's `"metric"`: only `minimize(total-cost())`.
    pub(super) fn metric(&mut self, p: &Map<String, Value>) -> bool {
        let what = "the string \"minimize(total-cost())\"";
        match p.get("metric") {
            None | Some(Value::Null) => false,
            Some(Value::String(s)) => match fsyntax::parse_metric(s) {
                Ok(()) => true,
                Err(e) => {
                    self.diags.push(syntax_diag("/problem/metric", s, what, &e));
                    false
                }
            },
            Some(other) => {
                self.diags.push(shape(
                    "/problem/metric",
                    "The metric must be a string",
                    what,
                    other,
                ));
                false
            }
        }
    }

    /// `"derived": [{"signature": "above(x: BLOCK, y: BLOCK)", "formula": "..."}]`.
    pub(super) fn derived(&mut self, obj: &Map<String, Value>) {
        let items = match obj.get("derived") {
            None | Some(Value::Null) => return,
            Some(Value::Array(a)) => a,
            Some(other) => {
                self.diags.push(shape(
                    "/derived",
                    "The field 'derived' must be a list",
                    "a list of objects with signature and formula",
                    other,
                ));
                return;
            }
        };
        let mut kept = Vec::new();
        let each = "Each derived predicate must be an object";
        let expected = "an object with signature and formula";
        for (i, item) in items.iter().enumerate() {
            let path = format!("/derived/{i}");
            let Some(d) = self.object(&path, item, each, expected) else {
                continue;
            };
            self.unknown_keys(d, &path, DERIVED_KEYS);
            let sig = self.string_field(d, &path, "signature", true);
            let body = self.string_field(d, &path, "formula", true);
            if sig.is_empty() || body.is_empty() {
                continue;
            }
            let sig = match syntax::parse_signature(&sig) {
                Ok(s) => s,
                Err(e) => {
                    let what = "a predicate head such as \"above(x: BLOCK, y: BLOCK)\"";
                    self.diags
                        .push(syntax_diag(&format!("{path}/signature"), &sig, what, &e));
                    continue;
                }
            };
            let formula = match fsyntax::parse_formula(&body) {
                Ok(f) => f,
                Err(e) => {
                    let what = "a formula such as \"or(on(x, y), exists(z: BLOCK): and(on(x, z), above(z, y)))\"";
                    self.diags
                        .push(syntax_diag(&format!("{path}/formula"), &body, what, &e));
                    continue;
                }
            };
            self.model.derived.push(Derived {
                name: sig.name,
                params: sig.params,
                formula,
            });
            kept.push(i);
        }
        self.model.source_map.record("/derived", kept);
    }
}
