//! Semantic colour themes from `themes/*.toml`: views ask for a role (`severity(Error)`, `border(focused)`),
//! never for a colour. Roles are a closed set ([`Role`]): a theme is one colour per role, looked up by
//! index when drawing. The dark theme is embedded; a user theme overrides only the roles it names, and a
//! broken theme file is reported while the default stays in use.

use crate::diagnostic::Severity;
use ratatui::style::{Color, Modifier, Style};
use std::path::Path;

pub const DARK: &str = include_str!("../../themes/dark.toml");
pub const LIGHT: &str = include_str!("../../themes/light.toml");
pub const HIGH_CONTRAST: &str = include_str!("../../themes/high-contrast.toml");

/// Every role a theme colours; its name in a theme file is `section.key` ([`Role::name`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    UiBackground,
    UiText,
    UiMuted,
    UiBorder,
    UiBorderFocused,
    UiTitle,
    UiTitleFocused,
    UiSelectionBg,
    UiHighlightBg,
    UiStatusBg,
    UiStatusFg,
    UiSpinner,
    SeverityError,
    SeverityWarning,
    SeverityInfo,
    SeverityOk,
    Json(JsonRole),
    DiffAdded,
    DiffRemoved,
    Plan(PlanRole),
}

/// The parts of a line of JSON that are coloured apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JsonRole {
    Key,
    String,
    Number,
    Literal,
    Punctuation,
}

/// The parts of the step-4 pane that are coloured apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlanRole {
    Step,
    Unreachable,
    Unused,
    VerdictOk,
    VerdictBad,
}

/// The roles with their names in a theme file, in the order a theme stores their colours.
const ROLES: [(Role, &str); 28] = [
    (Role::UiBackground, "ui.background"),
    (Role::UiText, "ui.text"),
    (Role::UiMuted, "ui.muted"),
    (Role::UiBorder, "ui.border"),
    (Role::UiBorderFocused, "ui.border_focused"),
    (Role::UiTitle, "ui.title"),
    (Role::UiTitleFocused, "ui.title_focused"),
    (Role::UiSelectionBg, "ui.selection_bg"),
    (Role::UiHighlightBg, "ui.highlight_bg"),
    (Role::UiStatusBg, "ui.status_bg"),
    (Role::UiStatusFg, "ui.status_fg"),
    (Role::UiSpinner, "ui.spinner"),
    (Role::SeverityError, "severity.error"),
    (Role::SeverityWarning, "severity.warning"),
    (Role::SeverityInfo, "severity.info"),
    (Role::SeverityOk, "severity.ok"),
    (Role::Json(JsonRole::Key), "json.key"),
    (Role::Json(JsonRole::String), "json.string"),
    (Role::Json(JsonRole::Number), "json.number"),
    (Role::Json(JsonRole::Literal), "json.literal"),
    (Role::Json(JsonRole::Punctuation), "json.punctuation"),
    (Role::DiffAdded, "diff.added"),
    (Role::DiffRemoved, "diff.removed"),
    (Role::Plan(PlanRole::Step), "plan.step"),
    (Role::Plan(PlanRole::Unreachable), "plan.unreachable"),
    (Role::Plan(PlanRole::Unused), "plan.unused"),
    (Role::Plan(PlanRole::VerdictOk), "plan.verdict_ok"),
    (Role::Plan(PlanRole::VerdictBad), "plan.verdict_bad"),
];

impl Role {
    /// Where the role's colour is kept in a theme.
    fn index(self) -> usize {
        ROLES.iter().position(|(r, _)| *r == self).unwrap_or(0)
    }

    /// The role named `section.key` in a theme file.
    pub fn named(name: &str) -> Option<Role> {
        ROLES.iter().find(|(_, n)| *n == name).map(|(r, _)| *r)
    }

    /// Its name in a theme file: `section.key`.
    pub fn name(self) -> &'static str {
        ROLES[self.index()].1
    }
}

/// What is wrong with a theme file, in its own terms (a TOML error says where).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ThemeError {
    #[error("{line}:{column}: {message}")]
    Toml {
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{0}")]
    TomlUnplaced(String),
    #[error("unknown role `{0}`")]
    UnknownRole(String),
    #[error("`{0}` must be a string")]
    NotAString(String),
    #[error("`{role}`: unknown colour `{colour}`")]
    UnknownColour { role: String, colour: String },
    #[error("unexpected entry `{0}`")]
    UnexpectedEntry(String),
}

/// A colour for every role (the terminal's default for one no theme file named).
#[derive(Clone, Debug, PartialEq)]
pub struct Theme {
    pub name: String,
    colors: [Color; ROLES.len()],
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

/// What a theme file says: its name (if it gives one) and the colours of the roles it names.
struct ThemeFile {
    name: Option<String>,
    roles: Vec<(Role, Color)>,
}

/// Reads `section.key = "colour"` pairs; unknown roles and bad colours are errors naming them.
fn parse_roles(text: &str) -> Result<ThemeFile, ThemeError> {
    let v: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        // With its place: line:column of where the TOML stops making sense.
        match e.span() {
            Some(span) => {
                let before = text.get(..span.start).unwrap_or(text);
                ThemeError::Toml {
                    line: before.matches('\n').count() + 1,
                    column: before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1,
                    message: e.message().to_string(),
                }
            }
            None => ThemeError::TomlUnplaced(e.message().to_string()),
        }
    })?;
    let mut name = None;
    let mut roles = Vec::new();
    for (section, val) in &v {
        match val {
            toml::Value::String(s) if section == "name" => name = Some(s.clone()),
            toml::Value::Table(t) => {
                for (key, c) in t {
                    let named = format!("{section}.{key}");
                    let Some(role) = Role::named(&named) else {
                        return Err(ThemeError::UnknownRole(named));
                    };
                    let Some(s) = c.as_str() else {
                        return Err(ThemeError::NotAString(named));
                    };
                    let Some(color) = parse_color(s) else {
                        return Err(ThemeError::UnknownColour {
                            role: named,
                            colour: s.to_string(),
                        });
                    };
                    roles.push((role, color));
                }
            }
            _ => return Err(ThemeError::UnexpectedEntry(section.clone())),
        }
    }
    Ok(ThemeFile { name, roles })
}

impl Default for Theme {
    fn default() -> Self {
        // The embedded file is tested; an impossible failure degrades to terminal defaults.
        let blank = Theme {
            name: "dark".into(),
            colors: [Color::Reset; ROLES.len()],
        };
        blank.overlay(DARK).unwrap_or(blank)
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
    pub fn overlay(&self, text: &str) -> Result<Theme, ThemeError> {
        let ThemeFile { name, roles } = parse_roles(text)?;
        let mut t = self.clone();
        if let Some(n) = name {
            t.name = n;
        }
        for (role, color) in roles {
            t.colors[role.index()] = color;
        }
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
        let broken = |e: &dyn std::fmt::Display| {
            (
                Theme::default(),
                Some(format!("theme {spec}: {e}; using the default")),
            )
        };
        match std::fs::read_to_string(Path::new(spec)) {
            Ok(text) => match Theme::default().overlay(&text) {
                Ok(t) => (t, None),
                Err(e) => broken(&e),
            },
            Err(e) => broken(&e),
        }
    }

    fn color(&self, role: Role) -> Color {
        self.colors[role.index()]
    }
    fn fg(&self, role: Role) -> Style {
        Style::default().fg(self.color(role))
    }

    pub fn base(&self) -> Style {
        Style::default()
            .fg(self.color(Role::UiText))
            .bg(self.color(Role::UiBackground))
    }
    pub fn text(&self) -> Style {
        self.fg(Role::UiText)
    }
    pub fn muted(&self) -> Style {
        self.fg(Role::UiMuted)
    }
    pub fn border(&self, focused: bool) -> Style {
        self.fg(if focused {
            Role::UiBorderFocused
        } else {
            Role::UiBorder
        })
    }
    pub fn title(&self, focused: bool) -> Style {
        if focused {
            self.fg(Role::UiTitleFocused).add_modifier(Modifier::BOLD)
        } else {
            self.fg(Role::UiTitle)
        }
    }
    pub fn selection(&self) -> Style {
        Style::default().bg(self.color(Role::UiSelectionBg))
    }
    pub fn highlight(&self) -> Style {
        Style::default().bg(self.color(Role::UiHighlightBg))
    }
    pub fn status(&self) -> Style {
        Style::default()
            .fg(self.color(Role::UiStatusFg))
            .bg(self.color(Role::UiStatusBg))
    }
    pub fn spinner(&self) -> Style {
        self.fg(Role::UiSpinner)
    }
    pub fn severity(&self, s: Severity) -> Style {
        self.fg(match s {
            Severity::Error => Role::SeverityError,
            Severity::Warning => Role::SeverityWarning,
            Severity::Info => Role::SeverityInfo,
        })
    }
    pub fn ok(&self) -> Style {
        self.fg(Role::SeverityOk)
    }
    pub fn json(&self, role: JsonRole) -> Style {
        self.fg(Role::Json(role))
    }
    pub fn diff_added(&self) -> Style {
        self.fg(Role::DiffAdded)
    }
    pub fn diff_removed(&self) -> Style {
        self.fg(Role::DiffRemoved)
    }
    pub fn plan(&self, role: PlanRole) -> Style {
        self.fg(Role::Plan(role))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_themes_define_every_role() {
        assert!(ROLES.len() > 25);
        for (i, (role, name)) in ROLES.iter().enumerate() {
            assert_eq!(role.index(), i, "{name} is listed once");
            assert_eq!(Role::named(name), Some(*role));
        }
        for name in ["dark", "light", "high-contrast"] {
            let roles = parse_roles(match name {
                "dark" => DARK,
                "light" => LIGHT,
                _ => HIGH_CONTRAST,
            })
            .unwrap()
            .roles;
            let missing: Vec<_> = ROLES
                .iter()
                .filter(|(r, _)| !roles.iter().any(|(x, _)| x == r))
                .map(|(_, n)| n)
                .collect();
            assert!(missing.is_empty(), "{name} lacks {missing:?}");
            assert!(Theme::builtin(name).is_some());
        }
    }

    #[test]
    fn partial_and_broken_themes() {
        let t = Theme::default()
            .overlay("[severity]\nerror = \"#ff0000\"\n")
            .unwrap();
        assert_eq!(t.color(Role::SeverityError), Color::Rgb(255, 0, 0));
        assert_eq!(
            t.color(Role::SeverityWarning),
            Theme::default().color(Role::SeverityWarning)
        );
        let e = Theme::default()
            .overlay("[severity]\nerorr = \"red\"")
            .unwrap_err();
        assert_eq!(e.to_string(), "unknown role `severity.erorr`");
        assert_eq!(
            Theme::default()
                .overlay("[ui]\ntext = \"purple-ish\"")
                .unwrap_err()
                .to_string(),
            "`ui.text`: unknown colour `purple-ish`"
        );
        assert!(Theme::default().overlay("not toml [").is_err());
        assert_eq!(
            Theme::default()
                .overlay("title = 3")
                .unwrap_err()
                .to_string(),
            "unexpected entry `title`"
        );
        // A TOML error says where: line and column.
        let e = Theme::default()
            .overlay("[ui]\ntext = \"#fff\"\nbroken line ü\n")
            .unwrap_err();
        assert!(
            matches!(e, ThemeError::Toml { line: 3, .. }) && e.to_string().starts_with("3:"),
            "{e}"
        );
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.toml");
        std::fs::write(&p, "[ui]\ntext = 3").unwrap();
        let (t, err) = Theme::resolve(Some(p.to_str().unwrap()));
        assert_eq!(t, Theme::default());
        assert!(err.unwrap().contains("`ui.text` must be a string"));
    }
}
