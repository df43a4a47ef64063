//! The alignment editor's drawing: the model's names and their counterparts in the reference, the
//! names left unaligned first (marked `!`, the selected one's reason under it), kept in view; the
//! counterpart being picked (its filter and what it leaves), the file field, the last error and
//! the keys. It fills the screen but two rows, so it fits 80x24.

use super::block;
use super::layout::centered;
use crate::tui::align_rows::{row_text, NO_COUNTERPART};
use crate::tui::app::{AlignEditor, App};
use crate::tui::theme::JsonRole;
use ratatui::layout::Rect;
use ratatui::text::Line;
use ratatui::widgets::Paragraph;
use ratatui::Frame;

/// The most counterparts listed at once while picking.
const CHOICES: usize = 6;

pub fn render(app: &App, f: &mut Frame, area: Rect, ed: &AlignEditor) {
    let t = &app.theme;
    let width = area.width.saturating_sub(2).clamp(1, 100);
    let height = area.height.saturating_sub(2).max(3);
    let inner = height.saturating_sub(2) as usize;
    let n = ed.sheet.unaligned();
    let head = match n {
        0 => "every name the comparison needs is aligned".to_string(),
        n => format!("{n} left unaligned (!), listed first"),
    };
    let mut footer: Vec<Line<'static>> = Vec::new();
    if let (Some(p), Some(row)) = (&ed.picking, ed.sheet.rows.get(ed.sel)) {
        footer.push(Line::styled(
            format!("counterpart of {}: {}▏", row.name, p.filter),
            t.json(JsonRole::String),
        ));
        let choices = ed.choices();
        let first = p.sel.saturating_sub(CHOICES - 1);
        for (i, c) in choices.iter().enumerate().skip(first).take(CHOICES) {
            let text = c.as_deref().unwrap_or(NO_COUNTERPART);
            if i == p.sel {
                footer.push(Line::styled(format!("  ▶ {text}"), t.selection()));
            } else {
                footer.push(Line::styled(format!("    {text}"), t.text()));
            }
        }
        if choices.is_empty() {
            footer.push(Line::styled("    no name of that kind matches", t.muted()));
        }
    }
    if let Some(text) = &ed.file {
        footer.push(Line::styled(
            format!("alignment file: {text}▏"),
            t.json(JsonRole::String),
        ));
        if ed.loading.is_some() {
            footer.push(Line::styled("reading it…", t.muted()));
        }
    }
    if ed.checking {
        footer.push(Line::styled(
            "checking it and running the behaviour checks…",
            t.muted(),
        ));
    }
    if let Some(e) = &ed.error {
        footer.push(Line::styled(
            e.clone(),
            t.severity(crate::diagnostic::Severity::Error),
        ));
    }
    let keys = if ed.picking.is_some() {
        "type to filter · ↑ ↓ choose · Enter take it · Esc back"
    } else if ed.file.is_some() {
        "Enter load it (its entries replace those named) · Ctrl-U empty · Esc back"
    } else {
        "Enter pick · Del forget · o load file · Ctrl-S confirm · Esc leave · ? help"
    };
    footer.push(Line::styled(keys, t.muted()));
    let (footer, _) = super::wrap_rows(footer, width.saturating_sub(2).max(1));
    let list_h = inner.saturating_sub(1 + footer.len()).max(1);
    // The selected row and the reason under it stay in view.
    let sel = ed.sel.min(ed.sheet.rows.len().saturating_sub(1));
    let first = (sel + 4).saturating_sub(list_h);
    let mut lines = vec![Line::styled(
        format!("model → reference: {head}"),
        t.muted(),
    )];
    let mut shown = 0;
    for (i, r) in ed.sheet.rows.iter().enumerate().skip(first) {
        if shown >= list_h {
            break;
        }
        let mark = if r.unaligned.is_some() { '!' } else { ' ' };
        let at = if i == sel { '▶' } else { ' ' };
        let style = if i == sel {
            t.selection()
        } else if r.unaligned.is_some() {
            t.severity(crate::diagnostic::Severity::Warning)
        } else {
            t.text()
        };
        lines.push(Line::styled(format!("{at}{mark} {}", row_text(r)), style));
        shown += 1;
        if i == sel {
            if let Some(why) = &r.unaligned {
                let w = width.saturating_sub(7).max(1);
                let (rows, _) = super::wrap_rows(vec![Line::styled(why.clone(), t.muted())], w);
                for row in rows.into_iter().take(list_h.saturating_sub(shown)) {
                    let mut spans = vec![ratatui::text::Span::raw("     ")];
                    spans.extend(row.spans);
                    lines.push(Line::from(spans));
                    shown += 1;
                }
            }
        }
    }
    if ed.sheet.rows.is_empty() {
        lines.push(Line::styled("neither side names anything", t.muted()));
    }
    while lines.len() < 1 + list_h {
        lines.push(Line::raw(""));
    }
    lines.extend(footer);
    let r = centered(area, width, height);
    super::clear(f, r, t);
    let title = format!(
        " Alignment with the reference · {} ",
        ed.fingerprint.short()
    );
    let p = Paragraph::new(lines)
        .style(t.text())
        .block(block(title, true, t));
    f.render_widget(p, r);
}
