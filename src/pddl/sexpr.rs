//! The S-expression reader under the PDDL importer: tokens with `line:col`, `;` comments, CRLF,
//! lower-cased atoms (PDDL is case-insensitive), a bound on nesting depth, and no control characters
//! in atoms (they could drive the terminal that shows a name).

use super::error::{Location, PddlError, Pos};

/// Deepest nesting accepted. Supported PDDL never goes beyond a dozen levels; the bound keeps the
/// recursive passes over the tree (and its drop) far from the stack limit on hostile input.
pub const MAX_DEPTH: usize = 64;

/// One node: an atom (lower-cased) or a parenthesised list.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Sexp {
    Atom {
        text: String,
        pos: Pos,
    },
    List {
        items: Vec<Sexp>,
        pos: Pos,
        end: Pos,
    },
}

impl Sexp {
    pub fn pos(&self) -> Pos {
        match self {
            Sexp::Atom { pos, .. } | Sexp::List { pos, .. } => *pos,
        }
    }
    pub fn atom(&self) -> Option<&str> {
        match self {
            Sexp::Atom { text, .. } => Some(text),
            Sexp::List { .. } => None,
        }
    }
    pub fn list(&self) -> Option<&[Sexp]> {
        match self {
            Sexp::List { items, .. } => Some(items),
            Sexp::Atom { .. } => None,
        }
    }
    /// How the node is described in "found ..." messages.
    pub fn describe(&self) -> String {
        match self {
            Sexp::Atom { text, .. } => format!("`{}`", shorten(text)),
            Sexp::List { items, .. } => match items.first() {
                None => "`()`".to_string(),
                Some(Sexp::Atom { text, .. }) => format!("`({} ...)`", shorten(text)),
                Some(Sexp::List { .. }) => "a list".to_string(),
            },
        }
    }
}

fn shorten(s: &str) -> String {
    if s.chars().count() > 30 {
        let head: String = s.chars().take(30).collect();
        format!("{head}...")
    } else {
        s.to_string()
    }
}

/// Reads all top-level expressions of `text`. `file` names the source in error locations.
pub fn read_all(file: &str, text: &str) -> Result<Vec<Sexp>, PddlError> {
    let mut lx = Lexer::new(text);
    // Iterative: a stack of open lists, bounded by MAX_DEPTH.
    let mut stack: Vec<(Pos, Vec<Sexp>)> = Vec::new();
    let mut top = Vec::new();
    let loc = |p: Pos| Location::new(file, p);
    while let Some((tok, pos)) = lx.next_token() {
        match tok {
            Tok::Open => {
                if stack.len() >= MAX_DEPTH {
                    return Err(PddlError::syntax(
                        loc(pos),
                        format!("at most {MAX_DEPTH} levels of nested parentheses"),
                        "a deeper `(`",
                    ));
                }
                stack.push((pos, Vec::new()));
            }
            Tok::Close => match stack.pop() {
                Some((open, items)) => {
                    let node = Sexp::List {
                        items,
                        pos: open,
                        end: pos,
                    };
                    match stack.last_mut() {
                        Some((_, parent)) => parent.push(node),
                        None => top.push(node),
                    }
                }
                None => {
                    return Err(PddlError::syntax(
                        loc(pos),
                        "`(` or end of file",
                        "`)` with no matching `(`",
                    ))
                }
            },
            Tok::Atom(text) => {
                // A control character in a name could drive the terminal wherever it is shown.
                if let Some((k, c)) = crate::text::first_control(&text) {
                    let at = Pos {
                        line: pos.line,
                        col: pos.col + k,
                    };
                    return Err(PddlError::syntax(
                        loc(at),
                        "a name without control characters",
                        crate::text::describe_control(c),
                    ));
                }
                let node = Sexp::Atom { text, pos };
                match stack.last_mut() {
                    Some((_, parent)) => parent.push(node),
                    None => top.push(node),
                }
            }
        }
    }
    if let Some((open, _)) = stack.last() {
        return Err(PddlError::syntax(
            loc(lx.pos()),
            format!("`)` closing the `(` at {}:{}", open.line, open.col),
            "end of file",
        ));
    }
    Ok(top)
}

enum Tok {
    Open,
    Close,
    Atom(String),
}

struct Lexer<'a> {
    chars: std::iter::Peekable<std::str::Chars<'a>>,
    line: usize,
    col: usize,
}

impl<'a> Lexer<'a> {
    fn new(text: &'a str) -> Self {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        Lexer {
            chars: text.chars().peekable(),
            line: 1,
            col: 1,
        }
    }
    fn pos(&self) -> Pos {
        Pos {
            line: self.line,
            col: self.col,
        }
    }
    fn bump(&mut self) -> Option<char> {
        let c = self.chars.next()?;
        match c {
            '\n' => {
                self.line += 1;
                self.col = 1;
            }
            '\r' => {
                // CRLF counts once (at the `\n`); a lone CR is a line break of its own.
                if self.chars.peek() != Some(&'\n') {
                    self.line += 1;
                    self.col = 1;
                }
            }
            _ => self.col += 1,
        }
        Some(c)
    }
    fn next_token(&mut self) -> Option<(Tok, Pos)> {
        loop {
            let c = *self.chars.peek()?;
            if c.is_whitespace() {
                self.bump();
            } else if c == ';' {
                while let Some(&c) = self.chars.peek() {
                    if c == '\n' || c == '\r' {
                        break;
                    }
                    self.bump();
                }
            } else {
                break;
            }
        }
        let pos = self.pos();
        let c = self.bump()?;
        let tok = match c {
            '(' => Tok::Open,
            ')' => Tok::Close,
            _ => {
                let mut s = String::new();
                s.extend(c.to_lowercase());
                while let Some(&c) = self.chars.peek() {
                    if c.is_whitespace() || matches!(c, '(' | ')' | ';') {
                        break;
                    }
                    self.bump();
                    s.extend(c.to_lowercase());
                }
                Tok::Atom(s)
            }
        };
        Some((tok, pos))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_comments_and_crlf() {
        let t = read_all("f", "; head\r\n(Define (Domain X)) ; tail\r\n  (a)").unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t[0].pos(), Pos { line: 2, col: 1 });
        let items = t[0].list().unwrap();
        assert_eq!(items[0].atom(), Some("define"));
        assert_eq!(items[1].list().unwrap()[1].atom(), Some("x"));
        assert_eq!(items[1].list().unwrap()[1].pos(), Pos { line: 2, col: 17 });
        assert_eq!(t[1].pos(), Pos { line: 3, col: 3 });
    }

    #[test]
    fn unbalanced_and_deep() {
        let e = read_all("f", "(a (b)").unwrap_err().to_string();
        assert_eq!(
            e,
            "f:1:7: expected `)` closing the `(` at 1:1, found end of file"
        );
        let e = read_all("f", "(a))").unwrap_err().to_string();
        assert!(e.starts_with("f:1:4: expected `(` or end of file"), "{e}");
        let deep = "(".repeat(100_000);
        let e = read_all("f", &deep).unwrap_err().to_string();
        assert!(e.starts_with("f:1:65: expected at most 64 levels"), "{e}");
    }

    #[test]
    fn atoms_with_control_characters_are_refused_at_their_place() {
        for &seq in crate::model::syntax::CONTROL_SEQUENCES {
            let text = format!("(define (domain x)\n  (:predicates (at{seq} ?b)))");
            let e = read_all("f", &text).unwrap_err().to_string();
            assert!(
                e.starts_with("f:2:19: expected a name without control characters, found U+"),
                "{seq:?}: {e}"
            );
            assert!(!e.chars().any(crate::text::is_control), "{e:?}");
        }
        // Control characters that are whitespace separate tokens, in comments they are dropped.
        assert!(read_all("f", "(a\u{b}b) ; \u{1b}[2J").is_ok());
    }

    #[test]
    fn depth_bound_holds() {
        let deep = "(".repeat(100_000);
        let e = read_all("f", &deep).unwrap_err().to_string();
        assert!(e.starts_with("f:1:65: expected at most 64 levels"), "{e}");
    }
}
