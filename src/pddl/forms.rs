//! The PDDL forms shared by domain and problem files: typed lists, terms, condition formulas
//! (preconditions and goals) and effects are read by [`super::formula`].

use super::error::{Location, PddlError, Pos, Warning};
use super::sexpr::Sexp;
use crate::model::OBJECT;

/// Where we are: the file name for locations, the warnings collected so far, and the faults of
/// the files that the model must keep as diagnostics (`Origin::findings`).
pub struct Ctx<'a> {
    pub file: &'a str,
    pub warnings: &'a mut Vec<Warning>,
    pub findings: &'a mut Vec<crate::diagnostic::Diagnostic>,
}

impl Ctx<'_> {
    pub fn loc(&self, pos: Pos) -> Location {
        Location::new(self.file, pos)
    }
    /// "expected X, found <node>".
    pub fn expected(&self, node: &Sexp, expected: impl Into<String>) -> PddlError {
        PddlError::syntax(self.loc(node.pos()), expected, node.describe())
    }
    pub fn unsupported(&self, node: &Sexp, feature: &str, detail: &str) -> PddlError {
        PddlError::unsupported(self.loc(node.pos()), feature, detail)
    }
    /// A `(:constraints ...)` section, of a domain or a problem.
    pub fn constraints_unsupported(&self, section: &Sexp) -> PddlError {
        let detail = "state-trajectory constraints are not supported";
        self.unsupported(section, ":constraints", detail)
    }
    pub fn warn(&mut self, pos: Pos, message: impl Into<String>) {
        let location = self.loc(pos);
        self.warnings.push(Warning {
            location,
            message: message.into(),
        });
    }
    /// A fault of the files the import repaired or could not see in the model: a warning now, and
    /// a diagnostic the model keeps.
    pub fn fault(
        &mut self,
        pos: Pos,
        message: impl Into<String>,
        finding: crate::diagnostic::Diagnostic,
    ) {
        self.warn(pos, message);
        self.findings.push(finding);
    }
}

/// A list's items with the list's closing position, so "found end of list" errors point at the `)`.
pub struct Items<'s> {
    pub items: &'s [Sexp],
    pub end: Pos,
    pub i: usize,
}

impl<'s> Items<'s> {
    /// The items of `node`, or "expected <what>" when it is an atom.
    pub fn of(ctx: &Ctx, node: &'s Sexp, what: &str) -> Result<Items<'s>, PddlError> {
        match node {
            Sexp::List { items, end, .. } => Ok(Items {
                items,
                end: *end,
                i: 0,
            }),
            Sexp::Atom { .. } => Err(ctx.expected(node, what)),
        }
    }
    pub fn peek(&self) -> Option<&'s Sexp> {
        self.items.get(self.i)
    }
    pub fn next(&mut self) -> Option<&'s Sexp> {
        let n = self.items.get(self.i);
        self.i += 1;
        n
    }
    pub fn rest(&self) -> &'s [Sexp] {
        self.items.get(self.i..).unwrap_or(&[])
    }
    /// The next item, or "expected <what>, found `)`".
    pub fn need(&mut self, ctx: &Ctx, what: &str) -> Result<&'s Sexp, PddlError> {
        match self.next() {
            Some(n) => Ok(n),
            None => Err(PddlError::syntax(ctx.loc(self.end), what, "`)`")),
        }
    }
    /// The next item as an atom.
    pub fn need_atom(&mut self, ctx: &Ctx, what: &str) -> Result<(&'s str, Pos), PddlError> {
        let n = self.need(ctx, what)?;
        match n.atom() {
            Some(a) => Ok((a, n.pos())),
            None => Err(ctx.expected(n, what)),
        }
    }
    /// Fails unless the list is exhausted.
    pub fn finish(&self, ctx: &Ctx, what: &str) -> Result<(), PddlError> {
        match self.peek() {
            None => Ok(()),
            Some(n) => Err(ctx.expected(n, what)),
        }
    }
}

/// The model's name for a PDDL type: upper case, `object` is [`OBJECT`].
pub fn model_type(pddl: &str) -> String {
    if pddl == "object" {
        OBJECT.to_string()
    } else {
        pddl.to_uppercase()
    }
}

/// Whether an atom can be a plain name (object, predicate, type, action).
pub fn is_name(a: &str) -> bool {
    !a.is_empty() && !a.starts_with(['?', ':', '-']) && a != "-"
}

/// One entry of a typed list: `name` (without `?` for variables), its types as written (PDDL
/// lower case; empty when untyped, several for `either`).
#[derive(Debug)]
pub struct Typed {
    pub name: String,
    pub pos: Pos,
    pub types: Vec<String>,
}

/// What a typed list holds.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum ListKind {
    /// `?x ?y - t` with `either` allowed.
    Variables,
    /// Object, constant or type names; `either` not allowed.
    Names,
}

/// Reads `a b - t c - (either u v) d` from `items`.
pub fn typed_list(ctx: &Ctx, items: &mut Items, kind: ListKind) -> Result<Vec<Typed>, PddlError> {
    let mut out: Vec<Typed> = Vec::new();
    let mut pending = 0usize; // trailing entries of `out` still without a type
    let name_what = match kind {
        ListKind::Variables => "a variable `?name`",
        ListKind::Names => "a name",
    };
    while let Some(node) = items.next() {
        if node.atom() == Some("-") {
            if pending == 0 {
                return Err(ctx.expected(node, format!("{name_what} before `-`")));
            }
            let ty = items.need(ctx, "a type after `-`")?;
            let types = type_ref(ctx, ty, kind == ListKind::Variables)?;
            let n = out.len();
            for t in &mut out[n - pending..] {
                t.types = types.clone();
            }
            pending = 0;
            continue;
        }
        // `?c -compressor` (fridge): the `-` glued to the type, read as `?c - compressor`, as
        // VAL reads it (Fast Downward would take `-compressor` for a second, untyped parameter).
        if let Some(ty) = node.atom().and_then(|a| a.strip_prefix('-')) {
            if pending > 0 && is_name(ty) && kind == ListKind::Variables {
                let n = out.len();
                for t in &mut out[n - pending..] {
                    t.types = vec![ty.to_string()];
                }
                pending = 0;
                continue;
            }
        }
        let name = match (node.atom(), kind) {
            (Some(a), ListKind::Variables) if a.len() > 1 && a.starts_with('?') => {
                a[1..].to_string()
            }
            (Some(a), ListKind::Names) if is_name(a) => a.to_string(),
            _ => return Err(ctx.expected(node, name_what)),
        };
        out.push(Typed {
            name,
            pos: node.pos(),
            types: Vec::new(),
        });
        pending += 1;
    }
    Ok(out)
}

/// A type after `-`: a name, or `(either a b ...)` when allowed.
fn type_ref(ctx: &Ctx, node: &Sexp, either: bool) -> Result<Vec<String>, PddlError> {
    if let Some(a) = node.atom() {
        if is_name(a) {
            return Ok(vec![a.to_string()]);
        }
        return Err(ctx.expected(node, "a type name"));
    }
    let mut it = Items::of(ctx, node, "a type name")?;
    match it.next().and_then(Sexp::atom) {
        Some("either") if either => {}
        Some("either") => {
            return Err(ctx.unsupported(
                node,
                "either",
                "`(either ...)` is supported only for parameters and predicate arguments",
            ))
        }
        _ => return Err(ctx.expected(node, "a type name or `(either ...)`")),
    }
    let mut out = Vec::new();
    while let Some(t) = it.next() {
        match t.atom() {
            Some(a) if is_name(a) => out.push(a.to_string()),
            _ => return Err(ctx.expected(t, "a type name inside `either`")),
        }
    }
    if out.is_empty() {
        return Err(PddlError::syntax(
            ctx.loc(it.end),
            "a type name inside `either`",
            "`)`",
        ));
    }
    Ok(out)
}

/// Model types for a typed-list entry: untyped is `[OBJECT]`.
pub fn model_types(types: &[String]) -> Vec<String> {
    if types.is_empty() {
        vec![OBJECT.to_string()]
    } else {
        types.iter().map(|t| model_type(t)).collect()
    }
}

/// How terms are read: inside an action (variables allowed, `params` are the parameter names) or in
/// a problem (objects only).
pub struct Scope<'p> {
    pub params: Option<&'p [String]>,
}

impl Scope<'_> {
    pub fn term(&self, ctx: &Ctx, node: &Sexp) -> Result<String, PddlError> {
        let a = match node {
            Sexp::Atom { text, .. } => text.as_str(),
            Sexp::List { .. } => return Err(ctx.unsupported(
                node,
                "function terms",
                "arguments must be variables or object names, not function terms (object fluents)",
            )),
        };
        match self.params {
            Some(params) => {
                if let Some(v) = a.strip_prefix('?') {
                    if v.is_empty() {
                        return Err(ctx.expected(node, "a variable name after `?`"));
                    }
                    if !params.iter().any(|p| p == v) {
                        // Never a constant: Fast Downward refuses the file ("Undefined variable").
                        return Err(PddlError::syntax(
                            ctx.loc(node.pos()),
                            "a variable declared in the action's `:parameters` or by a quantifier",
                            format!("the undeclared variable `{a}`"),
                        ));
                    }
                    Ok(v.to_string())
                } else if !is_name(a) {
                    Err(ctx.expected(node, "a variable or an object name"))
                } else if params.iter().any(|p| p == a) {
                    // In the model an argument naming a parameter *is* that parameter.
                    Err(ctx.unsupported(
                        node,
                        "constant named like a parameter",
                        &format!("the constant `{a}` and the parameter `?{a}` cannot be told apart in the model; rename one"),
                    ))
                } else {
                    Ok(a.to_string())
                }
            }
            None if is_name(a) => Ok(a.to_string()),
            None => Err(ctx.expected(node, "an object name")),
        }
    }
}

/// Reads `(p t1 ... tn)` (after checking the head is a plain name) into a literal.
pub fn atom_formula(
    ctx: &Ctx,
    scope: &Scope,
    node: &Sexp,
    what: &str,
) -> Result<(String, Vec<String>), PddlError> {
    let mut it = Items::of(ctx, node, what)?;
    let (head, _) = it.need_atom(ctx, "a predicate name")?;
    if !is_name(head) {
        return Err(ctx.expected(node, "a predicate name"));
    }
    let args = it
        .rest()
        .iter()
        .map(|t| scope.term(ctx, t))
        .collect::<Result<Vec<_>, _>>()?;
    Ok((head.to_string(), args))
}
