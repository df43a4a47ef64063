//! The one boundary every drawn cell passes: a ratatui `Backend` wrapper that replaces control
//! characters in each cell's symbol (through `text::visible`) before the inner backend writes it, so
//! no model name, LLM reply or provider error can send an escape sequence to the terminal.
//!
//! Everything else (cursor, clear, size, flush) is passed through unchanged.

use crate::text;
use ratatui::backend::{Backend, ClearType, WindowSize};
use ratatui::buffer::Cell;
use ratatui::layout::{Position, Size};
use std::borrow::Cow;
use std::io;

/// Wraps a backend (the real `CrosstermBackend`, or `TestBackend` in tests).
pub struct SafeBackend<B> {
    inner: B,
}

impl<B> SafeBackend<B> {
    pub fn new(inner: B) -> Self {
        SafeBackend { inner }
    }
    pub fn inner(&self) -> &B {
        &self.inner
    }
}

/// The symbol with each control character replaced by its visible stand-in; a symbol made only of
/// controls (a `\r\n` cluster) becomes the stand-in of its first, so the cell stays one column.
fn safe_symbol(symbol: &str) -> Option<String> {
    if !symbol.chars().any(text::is_control) {
        return None;
    }
    let printable = symbol.chars().any(|c| !text::is_control(c));
    let out: String = if printable {
        // A control inside a cluster (rare): each shown by its stand-in.
        symbol
            .chars()
            .map(|c| text::visible(c).unwrap_or(c))
            .collect()
    } else {
        symbol.chars().find_map(text::visible).into_iter().collect()
    };
    Some(out)
}

impl<B: Backend> Backend for SafeBackend<B> {
    fn draw<'a, I>(&mut self, content: I) -> io::Result<()>
    where
        I: Iterator<Item = (u16, u16, &'a Cell)>,
    {
        let cells: Vec<(u16, u16, Cow<'a, Cell>)> = content
            .map(|(x, y, cell)| match safe_symbol(cell.symbol()) {
                None => (x, y, Cow::Borrowed(cell)),
                Some(s) => {
                    let mut c = cell.clone();
                    c.set_symbol(&s);
                    (x, y, Cow::Owned(c))
                }
            })
            .collect();
        self.inner
            .draw(cells.iter().map(|(x, y, c)| (*x, *y, c.as_ref())))
    }
    fn append_lines(&mut self, n: u16) -> io::Result<()> {
        self.inner.append_lines(n)
    }
    fn hide_cursor(&mut self) -> io::Result<()> {
        self.inner.hide_cursor()
    }
    fn show_cursor(&mut self) -> io::Result<()> {
        self.inner.show_cursor()
    }
    fn get_cursor_position(&mut self) -> io::Result<Position> {
        self.inner.get_cursor_position()
    }
    fn set_cursor_position<P: Into<Position>>(&mut self, position: P) -> io::Result<()> {
        self.inner.set_cursor_position(position)
    }
    fn clear(&mut self) -> io::Result<()> {
        self.inner.clear()
    }
    fn clear_region(&mut self, clear_type: ClearType) -> io::Result<()> {
        self.inner.clear_region(clear_type)
    }
    fn size(&self) -> io::Result<Size> {
        self.inner.size()
    }
    fn window_size(&mut self) -> io::Result<WindowSize> {
        self.inner.window_size()
    }
    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ratatui::backend::TestBackend;
    use ratatui::buffer::Buffer;
    use ratatui::widgets::{Block, Borders, Paragraph};
    use ratatui::Terminal;

    use crate::text::HOSTILE;

    /// The first drawn cell that holds a raw control character.
    fn raw_control(b: &Buffer) -> Option<&str> {
        b.content
            .iter()
            .map(|c| c.symbol())
            .find(|s| s.chars().any(text::is_control))
    }

    #[test]
    fn every_named_sequence_is_replaced_in_the_drawn_cells() {
        for h in HOSTILE {
            let mut term = Terminal::new(SafeBackend::new(TestBackend::new(40, 4))).unwrap();
            let text = format!("model{h}name");
            term.draw(|f| {
                let p = Paragraph::new(text.as_str())
                    .block(Block::default().borders(Borders::ALL).title(text.as_str()));
                f.render_widget(p, f.area());
            })
            .unwrap();
            let buf = term.backend().inner().buffer().clone();
            assert_eq!(raw_control(&buf), None, "{h:?}: a raw control in a cell");
            let row: String = (0..40).map(|x| buf[(x, 1)].symbol().to_string()).collect();
            assert!(row.contains("model"), "{h:?}: {row}");
            assert!(row.contains("name"), "{h:?}: {row}");
        }
    }

    #[test]
    fn a_raw_control_cell_is_replaced_even_if_a_widget_wrote_it_directly() {
        let mut term = Terminal::new(SafeBackend::new(TestBackend::new(8, 1))).unwrap();
        term.draw(|f| {
            let buf = f.buffer_mut();
            buf[(0, 0)].set_symbol("\u{1b}");
            buf[(1, 0)].set_symbol("\u{7}");
            buf[(2, 0)].set_symbol("\u{9b}");
            buf[(3, 0)].set_symbol("\r\n");
            buf[(4, 0)].set_symbol("x");
        })
        .unwrap();
        let buf = term.backend().inner().buffer().clone();
        assert_eq!(raw_control(&buf), None, "a raw control in a cell");
        let row: Vec<&str> = (0..5).map(|x| buf[(x, 0)].symbol()).collect();
        assert_eq!(row, ["\u{241b}", "\u{2407}", "\u{fffd}", "\u{240d}", "x"]);
    }

    #[test]
    fn clean_symbols_are_untouched() {
        assert_eq!(safe_symbol("a"), None);
        assert_eq!(safe_symbol("é"), None);
        assert_eq!(safe_symbol("│"), None);
    }
}
