//! Semantic colour themes from `themes/*.toml`: views ask for a role (`severity(Error)`, `border(focused)`),
//! never for a colour. The dark theme is embedded; a user theme overrides only the roles it names, and a
//! broken theme file is reported while the default stays in use.

use crate::diagnostic::Severity;
use ratatui::style::{Color, Modifier, Style};
use std::collections::BTreeMap;
use std::path::Path;

pub const DARK: &str = include_str!("../../themes/dark.toml");
pub const LIGHT: &str = include_str!("../../themes/light.toml");
pub const HIGH_CONTRAST: &str = include_str!("../../themes/high-contrast.toml");

/// Every role, as `section.key`, with the colour it resolves to.
#[derive(Clone, Debug, PartialEq)]
pub struct Theme {
    pub name: String,
    roles: BTreeMap<String, Color>,
}

fn parse_color(s: &str) -> Option<Color> {
    let s = s.trim();
    if let Some(hex) = s.strip_prefix('#') {
        if hex.len() == 6 {
            let v = u32::from_str_radix(hex, 16).ok()?;
            return Some(Color::Rgb((v >> 16) as u8, (v >> 8) as u8, v as u8));
        }
        return None;
    }
    Some(match s.to_ascii_lowercase().replace('-', "_").as_str() {
        "black" => Color::Black,
        "red" => Color::Red,
        "green" => Color::Green,
        "yellow" => Color::Yellow,
        "blue" => Color::Blue,
        "magenta" => Color::Magenta,
        "cyan" => Color::Cyan,
        "gray" | "grey" => Color::Gray,
        "darkgray" | "dark_gray" | "darkgrey" => Color::DarkGray,
        "light_red" => Color::LightRed,
        "light_green" => Color::LightGreen,
        "light_yellow" => Color::LightYellow,
        "light_blue" => Color::LightBlue,
        "light_magenta" => Color::LightMagenta,
        "light_cyan" => Color::LightCyan,
        "white" => Color::White,
        "reset" | "default" => Color::Reset,
        _ => return None,
    })
}

/// Reads `section.key = "colour"` pairs; unknown roles and bad colours are errors naming them.
fn parse_roles(
    text: &str,
    known: Option<&BTreeMap<String, Color>>,
) -> Result<(Option<String>, BTreeMap<String, Color>), String> {
    let v: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        // With its place: line:column of where the TOML stops making sense.
        match e.span() {
            Some(span) => {
                let before = text.get(..span.start).unwrap_or(text);
                let line = before.matches('\n').count() + 1;
                let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                format!("{line}:{column}: {}", e.message())
            }
            None => e.message().to_string(),
        }
    })?;
    let mut name = None;
    let mut roles = BTreeMap::new();
    for (section, val) in &v {
        match val {
            toml::Value::String(s) if section == "name" => name = Some(s.clone()),
            toml::Value::Table(t) => {
                for (key, c) in t {
                    let role = format!("{section}.{key}");
                    if let Some(k) = known {
                        if !k.contains_key(&role) {
                            return Err(format!("unknown role `{role}`"));
                        }
                    }
                    let s = c
                        .as_str()
                        .ok_or_else(|| format!("`{role}` must be a string"))?;
                    let color =
                        parse_color(s).ok_or_else(|| format!("`{role}`: unknown colour `{s}`"))?;
                    roles.insert(role, color);
                }
            }
            _ => return Err(format!("unexpected entry `{section}`")),
        }
    }
    Ok((name, roles))
}

impl Default for Theme {
    fn default() -> Self {
        // The embedded file is tested; an impossible failure degrades to terminal defaults.
        let (name, roles) = parse_roles(DARK, None).unwrap_or_default();
        Theme {
            name: name.unwrap_or_else(|| "dark".into()),
            roles,
        }
    }
}

impl Theme {
    /// A built-in theme by name (`dark`, `light`, `high-contrast`).
    pub fn builtin(name: &str) -> Option<Theme> {
        let text = match name {
            "dark" => DARK,
            "light" => LIGHT,
            "high-contrast" => HIGH_CONTRAST,
            _ => return None,
        };
        Theme::default().overlay(text).ok()
    }

    /// This theme with the roles named in `text` replaced.
    pub fn overlay(&self, text: &str) -> Result<Theme, String> {
        let (name, roles) = parse_roles(text, Some(&self.roles))?;
        let mut t = self.clone();
        if let Some(n) = name {
            t.name = n;
        }
        t.roles.extend(roles);
        Ok(t)
    }

    /// Resolves `--theme`: a built-in name or a TOML file (a partial theme over the dark default).
    /// On error the default is returned with the message.
    pub fn resolve(spec: Option<&str>) -> (Theme, Option<String>) {
        let Some(spec) = spec else {
            return (Theme::default(), None);
        };
        if let Some(t) = Theme::builtin(spec) {
            return (t, None);
        }
        match std::fs::read_to_string(Path::new(spec)) {
            Ok(text) => match Theme::default().overlay(&text) {
                Ok(t) => (t, None),
                Err(e) => (
                    Theme::default(),
                    Some(format!("theme {spec}: {e}; using the default")),
                ),
            },
            Err(e) => (
                Theme::default(),
                Some(format!("theme {spec}: {e}; using the default")),
            ),
        }
    }

    fn color(&self, role: &str) -> Color {
        self.roles.get(role).copied().unwrap_or(Color::Reset)
    }
    fn fg(&self, role: &str) -> Style {
        Style::default().fg(self.color(role))
    }

    pub fn base(&self) -> Style {
        Style::default()
            .fg(self.color("ui.text"))
            .bg(self.color("ui.background"))
    }
    pub fn text(&self) -> Style {
        self.fg("ui.text")
    }
    pub fn muted(&self) -> Style {
        self.fg("ui.muted")
    }
    pub fn border(&self, focused: bool) -> Style {
        self.fg(if focused {
            "ui.border_focused"
        } else {
            "ui.border"
        })
    }
    pub fn title(&self, focused: bool) -> Style {
        let s = self.fg(if focused {
            "ui.title_focused"
        } else {
            "ui.title"
        });
        if focused {
            s.add_modifier(Modifier::BOLD)
        } else {
            s
        }
    }
    pub fn selection(&self) -> Style {
        Style::default().bg(self.color("ui.selection_bg"))
    }
    pub fn highlight(&self) -> Style {
        Style::default().bg(self.color("ui.highlight_bg"))
    }
    pub fn status(&self) -> Style {
        Style::default()
            .fg(self.color("ui.status_fg"))
            .bg(self.color("ui.status_bg"))
    }
    pub fn spinner(&self) -> Style {
        self.fg("ui.spinner")
    }
    pub fn severity(&self, s: Severity) -> Style {
        self.fg(match s {
            Severity::Error => "severity.error",
            Severity::Warning => "severity.warning",
            Severity::Info => "severity.info",
        })
    }
    pub fn ok(&self) -> Style {
        self.fg("severity.ok")
    }
    pub fn json(&self, role: &str) -> Style {
        self.fg(&format!("json.{role}"))
    }
    pub fn diff_added(&self) -> Style {
        self.fg("diff.added")
    }
    pub fn diff_removed(&self) -> Style {
        self.fg("diff.removed")
    }
    pub fn plan(&self, role: &str) -> Style {
        self.fg(&format!("plan.{role}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_themes_define_every_role_of_the_default() {
        let d = Theme::default();
        assert!(d.roles.len() > 25);
        for name in ["dark", "light", "high-contrast"] {
            let (_, roles) = parse_roles(
                match name {
                    "dark" => DARK,
                    "light" => LIGHT,
                    _ => HIGH_CONTRAST,
                },
                None,
            )
            .unwrap();
            let missing: Vec<_> = d.roles.keys().filter(|k| !roles.contains_key(*k)).collect();
            assert!(missing.is_empty(), "{name} lacks {missing:?}");
            assert!(Theme::builtin(name).is_some());
        }
    }

    #[test]
    fn partial_and_broken_themes() {
        let t = Theme::default()
            .overlay("[severity]\nerror = \"#ff0000\"\n")
            .unwrap();
        assert_eq!(t.color("severity.error"), Color::Rgb(255, 0, 0));
        assert_eq!(
            t.color("severity.warning"),
            Theme::default().color("severity.warning")
        );
        assert!(Theme::default()
            .overlay("[severity]\nerorr = \"red\"")
            .unwrap_err()
            .contains("erorr"));
        assert!(Theme::default()
            .overlay("[ui]\ntext = \"purple-ish\"")
            .is_err());
        assert!(Theme::default().overlay("not toml [").is_err());
        // A TOML error says where: line and column.
        let e = Theme::default()
            .overlay("[ui]\ntext = \"#fff\"\nbroken line ü\n")
            .unwrap_err();
        assert!(e.starts_with("3:"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.toml");
        std::fs::write(&p, "[ui]\ntext = 3").unwrap();
        let (t, err) = Theme::resolve(Some(p.to_str().unwrap()));
        assert_eq!(t, Theme::default());
        assert!(err.unwrap().contains("must be a string"));
    }
}
