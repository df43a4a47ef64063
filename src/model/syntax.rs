//! Parsers for the strings inside the JSON model: signatures, literals, typed names.
//!
//! They accept what LLMs actually write — extra whitespace, `not(at(a, b))`, `!at(a, b)`, trailing commas,
//! `a == b` / `a != b` / `a = b`, a zero-argument predicate with or without `()` — and report anything else
//! with a 1-based character column and what was expected.

use super::{Literal, ObjectDecl, Param, PredicateDecl, TypeDecl, EQUALITY};
use std::fmt;

/// A string that could not be read, with the 1-based character column of the problem.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SyntaxError {
    pub column: usize,
    pub expected: String,
    pub found: String,
}

impl fmt::Display for SyntaxError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "column {}: expected {}, found {}",
            self.column, self.expected, self.found
        )
    }
}

impl std::error::Error for SyntaxError {}

/// A name followed by an optional parenthesised typed parameter list: predicate declarations and
/// action signatures share this form.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Signature {
    pub name: String,
    pub params: Vec<Param>,
}

pub(super) struct Cursor<'a> {
    pub(super) chars: Vec<char>,
    pub(super) pos: usize,
    _src: &'a str,
}

fn is_name_char(c: char) -> bool {
    !(c.is_whitespace()
        || matches!(
            c,
            '(' | ')' | ',' | ':' | '|' | '=' | '!' | '"' | '[' | ']' | '{' | '}' | ';'
        ))
}

impl<'a> Cursor<'a> {
    pub(super) fn new(src: &'a str) -> Self {
        Cursor {
            chars: src.chars().collect(),
            pos: 0,
            _src: src,
        }
    }
    pub(super) fn ws(&mut self) {
        while self.pos < self.chars.len() && self.chars[self.pos].is_whitespace() {
            self.pos += 1;
        }
    }
    pub(super) fn peek(&self) -> Option<char> {
        self.chars.get(self.pos).copied()
    }
    pub(super) fn peek_at(&self, k: usize) -> Option<char> {
        self.chars.get(self.pos + k).copied()
    }
    pub(super) fn eat(&mut self, c: char) -> bool {
        self.ws();
        if self.peek() == Some(c) {
            self.pos += 1;
            true
        } else {
            false
        }
    }
    pub(super) fn found(&self) -> String {
        match self.peek() {
            None => "end of text".to_string(),
            Some(_) => {
                let rest: String = self.chars[self.pos..].iter().take(12).collect();
                format!("`{rest}`")
            }
        }
    }
    pub(super) fn err(&self, expected: &str) -> SyntaxError {
        SyntaxError {
            column: self.pos + 1,
            expected: expected.to_string(),
            found: self.found(),
        }
    }
    pub(super) fn expect(&mut self, c: char, what: &str) -> Result<(), SyntaxError> {
        if self.eat(c) {
            Ok(())
        } else {
            Err(self.err(what))
        }
    }
    pub(super) fn name(&mut self, what: &str) -> Result<String, SyntaxError> {
        self.ws();
        let start = self.pos;
        while self.peek().is_some_and(is_name_char) {
            self.pos += 1;
        }
        if self.pos == start {
            return Err(self.err(what));
        }
        // A control character could drive the user's terminal wherever the name is shown: refused.
        if let Some(k) = (start..self.pos).find(|&k| crate::text::is_control(self.chars[k])) {
            return Err(SyntaxError {
                column: k + 1,
                expected: format!("{what} without control characters"),
                found: crate::text::describe_control(self.chars[k]),
            });
        }
        Ok(self.chars[start..self.pos].iter().collect())
    }
    pub(super) fn end(&mut self) -> Result<(), SyntaxError> {
        self.ws();
        if self.pos < self.chars.len() {
            Err(self.err("end of text"))
        } else {
            Ok(())
        }
    }
    /// Consumes a keyword (case-insensitive) when followed by a non-name character.
    pub(super) fn keyword(&mut self, kw: &str) -> bool {
        self.ws();
        let n = kw.chars().count();
        let word: String = self.chars[self.pos..].iter().take(n).collect();
        if word.eq_ignore_ascii_case(kw) && !self.peek_at(n).is_some_and(is_name_char) {
            self.pos += n;
            true
        } else {
            false
        }
    }
}

/// Parses `type (| type)*` after a colon.
fn types(c: &mut Cursor) -> Result<Vec<String>, SyntaxError> {
    let mut out = vec![c.name("a type name")?];
    while c.eat('|') {
        out.push(c.name("a type name after `|`")?);
    }
    Ok(out)
}

pub(super) fn param(c: &mut Cursor) -> Result<Param, SyntaxError> {
    let name = c.name("a parameter name")?;
    let types = if c.eat(':') { types(c)? } else { Vec::new() };
    Ok(Param { name, types })
}

fn signature_in(c: &mut Cursor) -> Result<Signature, SyntaxError> {
    let name = c.name("a name")?;
    let mut params = Vec::new();
    if c.eat('(') {
        loop {
            if c.eat(')') {
                break;
            }
            params.push(param(c)?);
            if c.eat(',') {
                continue;
            }
            c.expect(')', "`,` or `)`")?;
            break;
        }
    }
    Ok(Signature { name, params })
}

/// Parses `name(p: T, q: A | B, r)` (the parentheses may be omitted when there are no parameters).
pub fn parse_signature(s: &str) -> Result<Signature, SyntaxError> {
    let mut c = Cursor::new(s);
    let sig = signature_in(&mut c)?;
    c.end()?;
    Ok(sig)
}

/// Parses a predicate declaration, e.g. `at(ball: BALL, room: ROOM)`.
pub fn parse_predicate_decl(s: &str) -> Result<PredicateDecl, SyntaxError> {
    parse_signature(s).map(|sig| PredicateDecl {
        name: sig.name,
        params: sig.params,
    })
}

pub(super) fn args(c: &mut Cursor) -> Result<Vec<String>, SyntaxError> {
    let mut out = Vec::new();
    loop {
        if c.eat(')') {
            return Ok(out);
        }
        out.push(c.name("an argument")?);
        if c.eat(',') {
            continue;
        }
        c.expect(')', "`,` or `)`")?;
        return Ok(out);
    }
}

/// After a first name: `(args)`, an equality operator and a second term, or nothing.
pub(super) fn atom_after_name(c: &mut Cursor, first: String) -> Result<Literal, SyntaxError> {
    c.ws();
    match (c.peek(), c.peek_at(1)) {
        (Some('='), Some('=')) => {
            c.pos += 2;
            let rhs = c.name("a term after `==`")?;
            Ok(Literal {
                negated: false,
                predicate: EQUALITY.into(),
                args: vec![first, rhs],
            })
        }
        (Some('!'), Some('=')) => {
            c.pos += 2;
            let rhs = c.name("a term after `!=`")?;
            Ok(Literal {
                negated: true,
                predicate: EQUALITY.into(),
                args: vec![first, rhs],
            })
        }
        (Some('='), _) => {
            c.pos += 1;
            let rhs = c.name("a term after `=`")?;
            Ok(Literal {
                negated: false,
                predicate: EQUALITY.into(),
                args: vec![first, rhs],
            })
        }
        (Some('('), _) => {
            c.pos += 1;
            let args = args(c)?;
            Ok(Literal {
                negated: false,
                predicate: first,
                args,
            })
        }
        _ => Ok(Literal {
            negated: false,
            predicate: first,
            args: Vec::new(),
        }),
    }
}

pub(super) fn literal_in(c: &mut Cursor, depth: usize) -> Result<Literal, SyntaxError> {
    if depth > 16 {
        return Err(c.err("a literal (nesting is too deep)"));
    }
    c.ws();
    if c.eat('!') {
        return literal_in(c, depth + 1).map(negate);
    }
    if c.keyword("not") {
        if c.eat('(') {
            let inner = literal_in(c, depth + 1)?;
            c.expect(')', "`)` closing `not(`")?;
            return Ok(negate(inner));
        }
        return literal_in(c, depth + 1).map(negate);
    }
    if c.eat('(') {
        let inner = literal_in(c, depth + 1)?;
        c.expect(')', "`)`")?;
        return Ok(inner);
    }
    if c.peek() == Some('=') {
        // `=(a, b)`
        c.pos += 1;
        c.expect('(', "`(` after `=`")?;
        let args = args(c)?;
        return Ok(Literal {
            negated: false,
            predicate: EQUALITY.into(),
            args,
        });
    }
    let first = c.name("a predicate name")?;
    atom_after_name(c, first)
}

fn negate(l: Literal) -> Literal {
    Literal {
        negated: !l.negated,
        ..l
    }
}

/// Parses a literal: `at(ball, room)`, `not at(ball, room)`, `not(at(ball, room))`, `!free(g)`,
/// `handempty`, `a == b`, `a != b`, `a = b`.
pub fn parse_literal(s: &str) -> Result<Literal, SyntaxError> {
    let mut c = Cursor::new(s);
    let lit = literal_in(&mut c, 0)?;
    c.end()?;
    Ok(lit)
}

/// Parses `name: TYPE` or `name` (a declaration of an object or constant).
pub fn parse_object_decl(s: &str) -> Result<ObjectDecl, SyntaxError> {
    let mut c = Cursor::new(s);
    let name = c.name("an object name")?;
    let ty = if c.eat(':') {
        Some(c.name("a type name")?)
    } else {
        None
    };
    c.end()?;
    Ok(ObjectDecl { name, ty })
}

/// Parses `CHILD: PARENT` or `ROOT`.
pub fn parse_type_decl(s: &str) -> Result<TypeDecl, SyntaxError> {
    let mut c = Cursor::new(s);
    let name = c.name("a type name")?;
    let parent = if c.eat(':') {
        Some(c.name("a parent type name")?)
    } else {
        None
    };
    c.end()?;
    Ok(TypeDecl { name, parent })
}

/// Control characters and terminal escape sequences (a bell, a clipboard write, a title change, a
/// screen clear, a C1 introducer) that a name must not carry: what the tests of every reader try.
#[cfg(test)]
pub(crate) const CONTROL_SEQUENCES: &[&str] = &[
    "\u{1b}",
    "\u{7}",
    "\u{1b}]52;c;aGk=\u{7}",
    "\u{1b}]0;title\u{7}",
    "\u{1b}[2J",
    "\u{9b}",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signatures() {
        let s = parse_signature(" pick( ball : BALL , room: ROOM, g: GRIPPER, ) ").unwrap();
        assert_eq!(s.name, "pick");
        assert_eq!(s.params.len(), 3);
        assert_eq!(s.params[2], Param::new("g", "GRIPPER"));
        assert_eq!(parse_signature("noop").unwrap().params, vec![]);
        assert_eq!(parse_signature("noop()").unwrap().params, vec![]);
        let e = parse_signature("x(a: A b: B)").unwrap_err();
        assert_eq!(e.column, 8);
        assert_eq!(
            parse_signature("p(x: A | B)").unwrap().params[0].types,
            vec!["A", "B"]
        );
        assert_eq!(
            parse_signature("p(x)").unwrap().params[0],
            Param::untyped("x")
        );
        assert!(parse_signature("p(x: )").is_err());
        assert!(parse_signature("").is_err());
    }

    #[test]
    fn literals() {
        assert_eq!(
            parse_literal("at(b, r)").unwrap(),
            Literal::pos("at", &["b", "r"])
        );
        assert_eq!(
            parse_literal("not at(b,r)").unwrap(),
            Literal::neg("at", &["b", "r"])
        );
        assert_eq!(
            parse_literal("not(at(b, r))").unwrap(),
            Literal::neg("at", &["b", "r"])
        );
        assert_eq!(
            parse_literal("NOT (at(b, r))").unwrap(),
            Literal::neg("at", &["b", "r"])
        );
        assert_eq!(
            parse_literal("!at(b, r)").unwrap(),
            Literal::neg("at", &["b", "r"])
        );
        assert_eq!(
            parse_literal("handempty").unwrap(),
            Literal::pos("handempty", &[])
        );
        assert_eq!(
            parse_literal("nothing(x)").unwrap(),
            Literal::pos("nothing", &["x"])
        );
        assert_eq!(
            parse_literal("a == b").unwrap(),
            Literal::pos("=", &["a", "b"])
        );
        assert_eq!(
            parse_literal("a != b").unwrap(),
            Literal::neg("=", &["a", "b"])
        );
        assert_eq!(
            parse_literal("not a = b").unwrap(),
            Literal::neg("=", &["a", "b"])
        );
        assert_eq!(
            parse_literal("=(a, b)").unwrap(),
            Literal::pos("=", &["a", "b"])
        );
        assert_eq!(
            parse_literal("at(b, r,)").unwrap(),
            Literal::pos("at", &["b", "r"])
        );
        assert!(parse_literal("at(b, r").is_err());
        assert!(parse_literal("at(b r)").is_err());
        assert!(parse_literal("").is_err());
        assert_eq!(parse_literal("at(b, r) x").unwrap_err().column, 10);
    }

    #[test]
    fn display_round_trips() {
        for s in [
            "at(b, r)",
            "not at(b, r)",
            "a == b",
            "a != b",
            "handempty()",
        ] {
            assert_eq!(parse_literal(s).unwrap().to_string(), s);
        }
    }

    #[test]
    fn names_with_control_characters_are_refused_at_their_column() {
        for &seq in CONTROL_SEQUENCES {
            let e = parse_signature(&format!("pick{seq}(b: BALL)")).expect_err(seq);
            assert_eq!(e.column, 5, "{seq:?}: {e}");
            assert!(e.expected.contains("without control characters"), "{e}");
            assert!(!e.found.chars().any(crate::text::is_control), "{e}");
            let e = parse_literal(&format!("at(b{seq}, r)")).expect_err(seq);
            assert_eq!(e.column, 5, "{seq:?}: {e}");
            let e = parse_object_decl(&format!("ball{seq}: BALL")).expect_err(seq);
            assert_eq!(e.column, 5, "{seq:?}: {e}");
            let e = parse_type_decl(&format!("BALL: T{seq}")).expect_err(seq);
            assert_eq!(e.column, 8, "{seq:?}: {e}");
        }
    }

    #[test]
    fn declarations() {
        assert_eq!(
            parse_object_decl("ball1 : BALL").unwrap(),
            ObjectDecl::new("ball1", "BALL")
        );
        assert_eq!(
            parse_type_decl("SMALL_BALL: BALL")
                .unwrap()
                .parent
                .as_deref(),
            Some("BALL")
        );
        assert!(parse_type_decl("A: B: C").is_err());
    }
}
