//! Prompt templates: one Markdown file per LLM step, `{{placeholder}}` substitution, embedded in the
//! binary and overridable from a directory. An unknown or unfilled placeholder is an error, never a
//! silent blank in what the LLM reads.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The LLM steps of the pipeline, each with its prompt: its file name and the placeholders it must
/// use. Journals name them in snake case.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum Step {
    /// Step 1: goal → textual plan.
    Plan,
    /// Step 2: textual plan → JSON model.
    Model,
    /// Step 3.2: model + diagnostics → corrected model.
    Correct,
    /// Step 4 feedback (our extension): model + reachability findings → corrected model.
    Feedback,
    /// Behaviour feedback (our extension): model + the failing cases of a test suite → corrected
    /// model.
    Behaviour,
}

impl Step {
    pub const ALL: [Step; 5] = [
        Step::Plan,
        Step::Model,
        Step::Correct,
        Step::Feedback,
        Step::Behaviour,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Step::Plan => "step 1: textual plan",
            Step::Model => "step 2: JSON model",
            Step::Correct => "step 3: correction",
            Step::Feedback => "step 4: reachability feedback",
            Step::Behaviour => "step 4: behaviour feedback",
        }
    }

    pub fn file_name(self) -> &'static str {
        match self {
            Step::Plan => "step1-plan.md",
            Step::Model => "step2-model.md",
            Step::Correct => "step3-correct.md",
            Step::Feedback => "step4-feedback.md",
            Step::Behaviour => "step4-behaviour.md",
        }
    }

    /// The placeholders this step's template may (and must) use.
    pub fn placeholders(self) -> &'static [&'static str] {
        match self {
            Step::Plan => &["goal"],
            Step::Model => &["format", "plan"],
            Step::Correct => &["model", "count", "diagnostics"],
            Step::Feedback => &["model", "plan_result", "count", "findings"],
            Step::Behaviour => &["model", "suite", "count", "cases"],
        }
    }

    fn embedded(self) -> &'static str {
        match self {
            Step::Plan => include_str!("../../prompts/step1-plan.md"),
            Step::Model => include_str!("../../prompts/step2-model.md"),
            Step::Correct => include_str!("../../prompts/step3-correct.md"),
            Step::Feedback => include_str!("../../prompts/step4-feedback.md"),
            Step::Behaviour => include_str!("../../prompts/step4-behaviour.md"),
        }
    }
}

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum PromptError {
    #[error("{file}:{line}: unknown placeholder {{{{{name}}}}} (this step knows: {known})")]
    Unknown {
        file: String,
        line: usize,
        name: String,
        known: String,
    },
    #[error("{file}: placeholder {{{{{name}}}}} is never used; the LLM would not see it")]
    Unused { file: String, name: String },
    #[error("{file}:{line}: unclosed `{{{{`")]
    Unclosed { file: String, line: usize },
    #[error("{file}: no value given for placeholder {{{{{name}}}}}")]
    Unfilled { file: String, name: String },
    #[error("cannot read prompt {file}: {message}")]
    Io { file: String, message: String },
}

/// A validated template for one step.
#[derive(Clone, Debug)]
pub struct Template {
    step: Step,
    file: String,
    text: String,
}

/// Byte ranges of `{{name}}` occurrences, with the line each starts on.
fn placeholders(file: &str, text: &str) -> Result<Vec<(usize, usize, String, usize)>, PromptError> {
    let mut out = Vec::new();
    let mut i = 0;
    while let Some(rel) = text[i..].find("{{") {
        let start = i + rel;
        let line = text[..start].matches('\n').count() + 1;
        let Some(close) = text[start + 2..].find("}}") else {
            return Err(PromptError::Unclosed {
                file: file.to_string(),
                line,
            });
        };
        let end = start + 2 + close + 2;
        let name = text[start + 2..end - 2].trim().to_string();
        out.push((start, end, name, line));
        i = end;
    }
    Ok(out)
}

impl Template {
    /// Parses and validates a template text for `step`.
    pub fn new(
        step: Step,
        file: impl Into<String>,
        text: impl Into<String>,
    ) -> Result<Template, PromptError> {
        let file = file.into();
        let text = text.into();
        let found = placeholders(&file, &text)?;
        let known = step.placeholders();
        let mut used = BTreeSet::new();
        for (_, _, name, line) in &found {
            if !known.contains(&name.as_str()) {
                return Err(PromptError::Unknown {
                    file,
                    line: *line,
                    name: name.clone(),
                    known: known.join(", "),
                });
            }
            used.insert(name.as_str());
        }
        if let Some(missing) = known.iter().find(|k| !used.contains(**k)) {
            return Err(PromptError::Unused {
                file,
                name: missing.to_string(),
            });
        }
        Ok(Template { step, file, text })
    }

    /// The template shipped in the binary.
    pub fn embedded(step: Step) -> Template {
        // The embedded templates are tested below; fall back to the raw text if that test was ignored.
        Template::new(step, step.file_name(), step.embedded()).unwrap_or(Template {
            step,
            file: step.file_name().into(),
            text: step.embedded().into(),
        })
    }

    /// `dir/<file>` when present, else the embedded template.
    pub fn load(step: Step, dir: Option<&Path>) -> Result<Template, PromptError> {
        let Some(dir) = dir else {
            return Ok(Template::embedded(step));
        };
        let path = dir.join(step.file_name());
        if !path.exists() {
            return Ok(Template::embedded(step));
        }
        let text = std::fs::read_to_string(&path).map_err(|e| PromptError::Io {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        Template::new(step, path.display().to_string(), text)
    }

    pub fn step(&self) -> Step {
        self.step
    }

    /// Fills every placeholder; a missing value is an error. Values are inserted verbatim (a value that
    /// itself contains `{{x}}` is not expanded again).
    pub fn render(&self, values: &BTreeMap<&str, String>) -> Result<String, PromptError> {
        let found = placeholders(&self.file, &self.text)?;
        let mut out = String::with_capacity(
            self.text.len() + values.values().map(String::len).sum::<usize>(),
        );
        let mut last = 0;
        for (start, end, name, _) in found {
            let Some(v) = values.get(name.as_str()) else {
                return Err(PromptError::Unfilled {
                    file: self.file.clone(),
                    name,
                });
            };
            out.push_str(&self.text[last..start]);
            out.push_str(v);
            last = end;
        }
        out.push_str(&self.text[last..]);
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_templates_are_valid() {
        for step in Step::ALL {
            Template::new(step, step.file_name(), step.embedded()).unwrap();
        }
    }

    #[test]
    fn renders_and_rejects_unknown_or_unfilled() {
        let t = Template::new(Step::Plan, "t.md", "Goal: {{ goal }}!").unwrap();
        let mut v = BTreeMap::new();
        assert!(matches!(t.render(&v), Err(PromptError::Unfilled { .. })));
        v.insert("goal", "carry {{goal}} balls".to_string());
        assert_eq!(t.render(&v).unwrap(), "Goal: carry {{goal}} balls!");
        let e = Template::new(Step::Plan, "t.md", "a\n{{goal}} {{gaol}}").unwrap_err();
        assert_eq!(
            e.to_string(),
            "t.md:2: unknown placeholder {{gaol}} (this step knows: goal)"
        );
        assert!(matches!(
            Template::new(Step::Plan, "t.md", "no placeholder"),
            Err(PromptError::Unused { .. })
        ));
        assert!(matches!(
            Template::new(Step::Plan, "t.md", "{{goal"),
            Err(PromptError::Unclosed { .. })
        ));
    }

    #[test]
    fn a_directory_overrides_the_embedded_template() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("step1-plan.md"), "custom {{goal}}").unwrap();
        let t = Template::load(Step::Plan, Some(dir.path())).unwrap();
        let v = BTreeMap::from([("goal", "x".to_string())]);
        assert_eq!(t.render(&v).unwrap(), "custom x");
        let t = Template::load(Step::Model, Some(dir.path())).unwrap();
        assert!(t
            .render(&BTreeMap::from([
                ("format", "F".into()),
                ("plan", "P".into())
            ]))
            .unwrap()
            .contains("F"));
    }
}
