//! Parsers for the model's strings beyond STRIPS: formulas (`and(...)`, `or(...)`, `not f`,
//! `imply(f, g)`, `exists(x: T): f`, `forall(x: T): f`), effects (`forall(x: T): e`,
//! `when(f): e`, `and(e, ...)`), numeric facts (`road_length(a, b) = 7`), cost terms and the metric.
//!
//! A plain literal parses exactly as [`super::syntax::parse_literal`] parses it; the keywords
//! `and or not imply exists forall when` are recognised case-insensitively before a `(`.

use super::formula::{Cost, Effect, Formula, NumericFact};
use super::syntax::{self, Cursor, SyntaxError};
use super::Param;

/// Deeper nesting than this is refused (a formula is written by hand or by an LLM, never this deep).
const MAX_DEPTH: usize = 64;

fn too_deep(c: &Cursor, depth: usize) -> Result<(), SyntaxError> {
    if depth > MAX_DEPTH {
        Err(c.err("a formula (nesting is too deep)"))
    } else {
        Ok(())
    }
}

/// `(x: T, y: A | B)` followed by `:` — the variables of a quantifier (at least one).
fn quantified(c: &mut Cursor, kw: &str) -> Result<Vec<Param>, SyntaxError> {
    c.expect('(', &format!("`(` after `{kw}`"))?;
    let mut params = Vec::new();
    loop {
        if !params.is_empty() && c.eat(')') {
            break;
        }
        params.push(syntax::param(c)?);
        if c.eat(',') {
            continue;
        }
        c.expect(')', "`,` or `)`")?;
        break;
    }
    c.expect(':', &format!("`:` after `{kw}(...)`, then the formula"))?;
    Ok(params)
}

/// `(f, g, ...)` after `and` / `or`.
fn formulas(c: &mut Cursor, kw: &str, depth: usize) -> Result<Vec<Formula>, SyntaxError> {
    c.expect('(', &format!("`(` after `{kw}`"))?;
    let mut out = Vec::new();
    loop {
        if c.eat(')') {
            return Ok(out);
        }
        out.push(formula_in(c, depth + 1)?);
        if c.eat(',') {
            continue;
        }
        c.expect(')', "`,` or `)`")?;
        return Ok(out);
    }
}

pub(super) fn formula_in(c: &mut Cursor, depth: usize) -> Result<Formula, SyntaxError> {
    too_deep(c, depth)?;
    c.ws();
    if c.eat('!') || c.keyword("not") {
        return Ok(formula_in(c, depth + 1)?.negate());
    }
    if c.keyword("and") {
        return Ok(Formula::And(formulas(c, "and", depth)?));
    }
    if c.keyword("or") {
        return Ok(Formula::Or(formulas(c, "or", depth)?));
    }
    if c.keyword("imply") {
        c.expect('(', "`(` after `imply`")?;
        let a = formula_in(c, depth + 1)?;
        c.expect(',', "`,` between the two formulas of `imply`")?;
        let b = formula_in(c, depth + 1)?;
        c.eat(',');
        c.expect(')', "`)` closing `imply(`")?;
        return Ok(Formula::Imply(Box::new(a), Box::new(b)));
    }
    for kw in ["exists", "forall"] {
        if c.keyword(kw) {
            let ps = quantified(c, kw)?;
            let body = Box::new(formula_in(c, depth + 1)?);
            return Ok(if kw == "exists" {
                Formula::Exists(ps, body)
            } else {
                Formula::Forall(ps, body)
            });
        }
    }
    if c.eat('(') {
        let inner = formula_in(c, depth + 1)?;
        c.expect(')', "`)`")?;
        return Ok(inner);
    }
    let at = c.pos;
    if c.keyword("when") && c.peek() == Some('(') {
        c.pos = at;
        return Err(c.err("a condition (`when` is an effect)"));
    }
    c.pos = at;
    plain_literal(c, depth).map(Formula::Lit)
}

/// The keywords of formulas and effects: a literal cannot be named by one (it would print as
/// `or()`, which reads as the keyword).
const KEYWORDS: &[&str] = &["and", "or", "not", "imply", "exists", "forall", "when"];

/// A literal whose predicate is not a keyword.
fn plain_literal(c: &mut Cursor, depth: usize) -> Result<super::Literal, SyntaxError> {
    let at = c.pos;
    let l = syntax::literal_in(c, depth)?;
    if KEYWORDS.iter().any(|k| l.predicate.eq_ignore_ascii_case(k)) {
        c.pos = at;
        c.ws();
        return Err(c.err(&format!(
            "a literal (`{}` is a keyword, not a predicate: write `{}(...)`)",
            l.predicate, l.predicate
        )));
    }
    Ok(l)
}

fn effect_in(c: &mut Cursor, depth: usize) -> Result<Effect, SyntaxError> {
    too_deep(c, depth)?;
    c.ws();
    if c.keyword("and") {
        c.expect('(', "`(` after `and`")?;
        let mut out = Vec::new();
        loop {
            if c.eat(')') {
                break;
            }
            out.push(effect_in(c, depth + 1)?);
            if c.eat(',') {
                continue;
            }
            c.expect(')', "`,` or `)`")?;
            break;
        }
        return Ok(Effect::And(out));
    }
    if c.keyword("forall") {
        let ps = quantified(c, "forall")?;
        return Ok(Effect::Forall(ps, Box::new(effect_in(c, depth + 1)?)));
    }
    if c.keyword("when") {
        c.expect('(', "`(` after `when`")?;
        let cond = formula_in(c, depth + 1)?;
        c.expect(')', "`)` closing `when(`")?;
        c.expect(':', "`:` after `when(...)`, then the effect")?;
        return Ok(Effect::When(cond, Box::new(effect_in(c, depth + 1)?)));
    }
    let at = c.pos;
    for kw in ["or", "imply", "exists"] {
        if c.keyword(kw) && c.peek() == Some('(') {
            c.pos = at;
            return Err(c.err(&format!(
                "an effect (`{kw}` is a condition: write it inside `when(...)`)"
            )));
        }
        c.pos = at;
    }
    if c.peek() == Some('(') {
        c.pos += 1;
        let inner = effect_in(c, depth + 1)?;
        c.expect(')', "`)`")?;
        return Ok(inner);
    }
    plain_literal(c, depth).map(Effect::Lit)
}

/// Parses a precondition, goal or derived-predicate formula.
pub fn parse_formula(s: &str) -> Result<Formula, SyntaxError> {
    let mut c = Cursor::new(s);
    let f = formula_in(&mut c, 0)?;
    c.end()?;
    Ok(f)
}

/// Parses an effect entry.
pub fn parse_effect(s: &str) -> Result<Effect, SyntaxError> {
    let mut c = Cursor::new(s);
    let e = effect_in(&mut c, 0)?;
    c.end()?;
    Ok(e)
}

fn number(c: &mut Cursor) -> Result<u64, SyntaxError> {
    c.ws();
    let start = c.pos;
    while c.peek().is_some_and(|ch| ch.is_ascii_digit()) {
        c.pos += 1;
    }
    let digits: String = c.chars[start..c.pos].iter().collect();
    if digits.is_empty() || c.peek().is_some_and(|ch| ch == '.' || ch.is_alphanumeric()) {
        c.pos = start;
        return Err(c.err("a whole number (0, 1, 2, ...)"));
    }
    digits.parse().map_err(|_| {
        c.pos = start;
        c.err("a whole number small enough")
    })
}

fn term(c: &mut Cursor, what: &str) -> Result<(String, Vec<String>), SyntaxError> {
    let function = c.name(what)?;
    c.expect('(', &format!("`(` after the function name `{function}`"))?;
    Ok((function, syntax::args(c)?))
}

/// Parses `road_length(a, b) = 7` (or `total-cost() = 0`): a numeric initial value.
pub fn parse_numeric_fact(s: &str) -> Result<NumericFact, SyntaxError> {
    let mut c = Cursor::new(s);
    let (function, args) = term(&mut c, "a function name")?;
    c.expect('=', "`=` and a number after the function term")?;
    let value = number(&mut c)?;
    c.end()?;
    Ok(NumericFact {
        function,
        args,
        value,
    })
}

/// Parses an action's cost written as a string: a number or `road_length(from, to)`.
pub fn parse_cost(s: &str) -> Result<Cost, SyntaxError> {
    let mut c = Cursor::new(s);
    c.ws();
    let cost = if c.peek().is_some_and(|ch| ch.is_ascii_digit()) {
        Cost::Number(number(&mut c)?)
    } else {
        let (function, args) = term(
            &mut c,
            "a number or a function term such as `road_length(from, to)`",
        )?;
        Cost::Term { function, args }
    };
    c.end()?;
    Ok(cost)
}

/// Parses the problem's metric: only `minimize(total-cost())` (also without the inner `()`).
pub fn parse_metric(s: &str) -> Result<(), SyntaxError> {
    let mut c = Cursor::new(s);
    let what = "`minimize(total-cost())`, the only metric of classical planning with action costs";
    if !c.keyword("minimize") || !c.eat('(') || !c.keyword("total-cost") {
        return Err(c.err(what));
    }
    if c.eat('(') {
        c.expect(')', what)?;
    }
    c.expect(')', what)?;
    c.end()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Literal, Param};

    fn lit(s: &str) -> Formula {
        Formula::Lit(syntax::parse_literal(s).unwrap())
    }

    #[test]
    fn formulas_parse_and_print_canonically() {
        let f =
            parse_formula("forall(b: BALL): imply(at(b, r), not(or(free(g), b == c)))").unwrap();
        assert_eq!(
            f,
            Formula::Forall(
                vec![Param::new("b", "BALL")],
                Box::new(Formula::Imply(
                    Box::new(lit("at(b, r)")),
                    Box::new(Formula::Not(Box::new(Formula::Or(vec![
                        lit("free(g)"),
                        lit("b == c")
                    ]))))
                ))
            )
        );
        assert_eq!(
            f.to_string(),
            "forall(b: BALL): imply(at(b, r), not(or(free(g), b == c)))"
        );
        assert_eq!(parse_formula("NOT not(at(b))").unwrap(), lit("at(b)"));
        assert_eq!(parse_formula("not(at(b))").unwrap(), lit("not at(b)"));
        assert_eq!(parse_formula(" and( ) ").unwrap(), Formula::And(vec![]));
        assert_eq!(
            parse_formula("exists(x, y: A | B,): p(x)")
                .unwrap()
                .to_string(),
            "exists(x, y: A | B): p(x)"
        );
        // A literal reads exactly as the STRIPS literal reader reads it.
        for s in [
            "at(b, r)",
            "not at(b,r)",
            "!free(g)",
            "a != b",
            "handempty",
            "=(a, b)",
        ] {
            assert_eq!(parse_formula(s).unwrap(), lit(s), "{s}");
        }
        // Names that merely start with a keyword are predicates.
        assert_eq!(
            parse_formula("forall_done(x)").unwrap(),
            lit("forall_done(x)")
        );
    }

    #[test]
    fn bad_formulas_say_where() {
        assert_eq!(
            parse_formula("forall(b: BALL) at(b)").unwrap_err().column,
            17
        );
        assert_eq!(parse_formula("forall(): p").unwrap_err().column, 8);
        assert_eq!(parse_formula("and(p(x), q(x)").unwrap_err().column, 15);
        assert_eq!(parse_formula("imply(p(x))").unwrap_err().column, 11);
        let deep = format!("{}p{}", "and(".repeat(100), ")".repeat(100));
        assert!(parse_formula(&deep)
            .unwrap_err()
            .expected
            .contains("too deep"));
    }

    #[test]
    fn effects() {
        let e =
            parse_effect("forall(b: BALL): when(at(b, r)): and(not at(b, r), at(b, s))").unwrap();
        assert_eq!(
            e.to_string(),
            "forall(b: BALL): when(at(b, r)): and(not at(b, r), at(b, s))"
        );
        assert_eq!(
            parse_effect("not at(b, r)").unwrap(),
            Effect::Lit(Literal::neg("at", &["b", "r"]))
        );
        assert!(parse_effect("when(p): ").is_err());
        assert!(parse_effect("or(p, q)").is_err());
    }

    #[test]
    fn numbers_costs_and_metric() {
        let f = parse_numeric_fact("road_length(a, b) = 7").unwrap();
        assert_eq!(f.to_string(), "road_length(a, b) = 7");
        assert_eq!(parse_numeric_fact("total-cost() = 0").unwrap().value, 0);
        assert_eq!(parse_numeric_fact("f(a) = 1.5").unwrap_err().column, 8);
        assert_eq!(parse_numeric_fact("f(a) = -1").unwrap_err().column, 8);
        assert_eq!(parse_cost("12").unwrap(), Cost::Number(12));
        assert_eq!(parse_cost("len(a, b)").unwrap().to_string(), "len(a, b)");
        assert!(parse_cost("len").is_err());
        assert!(parse_metric("minimize(total-cost())").is_ok());
        assert!(parse_metric("minimize (total-cost)").is_ok());
        assert!(parse_metric("maximize(total-cost())").is_err());
    }
}
