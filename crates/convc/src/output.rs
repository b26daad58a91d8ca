//! Diagnostic output formats: human (miette), JSON lines, GitHub workflow
//! annotations and SARIF 2.1.0 - all from the same `Diagnostic` data.

use conv_syntax::{Diagnostic, Severity, SourceMap, Span};
use serde_json::{json, Value};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Human,
    Json,
    Github,
    Sarif,
}

/// The most diagnostics the human output prints per file; the rest are
/// counted in one line (the machine formats list them all).
pub const MAX_HUMAN_DIAGNOSTICS_PER_FILE: usize = 200;

/// Renders for a terminal; `colour` picks the themed or the plain handler.
/// Each diagnostic shows only the lines around its labels, long lines cut
/// around the label and control characters made visible (see
/// `conv_syntax::excerpt`), so the output is bounded by the number of
/// diagnostics, never by the size of a line or file.
pub fn human(diags: &[Diagnostic], sources: &SourceMap, colour: bool) -> String {
    let theme = if colour {
        miette::GraphicalTheme::unicode()
    } else {
        miette::GraphicalTheme::unicode_nocolor()
    };
    let handler = miette::GraphicalReportHandler::new_themed(theme)
        .with_width(100)
        .with_links(false);
    let mut out = String::new();
    let mut shown_per_file: std::collections::HashMap<Option<u32>, usize> = Default::default();
    let mut hidden_per_file: std::collections::BTreeMap<Option<u32>, usize> = Default::default();
    for d in diags {
        let file = d.primary_span().map(|s| s.file.0);
        let shown = shown_per_file.entry(file).or_default();
        if *shown >= MAX_HUMAN_DIAGNOSTICS_PER_FILE {
            *hidden_per_file.entry(file).or_default() += 1;
            continue;
        }
        *shown += 1;
        let rendered = d.render(sources);
        // Rendering into a String cannot fail.
        let _ = handler.render_report(&mut out, &rendered);
    }
    for (file, hidden) in hidden_per_file {
        let name = file.map_or_else(
            || "(no file)".to_string(),
            |f| conv_syntax::excerpt::shown(&sources.get(conv_syntax::FileId(f)).name),
        );
        out.push_str(&format!(
            "{name}: {hidden} more diagnostic(s) not shown (at most {MAX_HUMAN_DIAGNOSTICS_PER_FILE} per file; `--format json` lists all)\n"
        ));
    }
    out
}

fn range_json(sources: &SourceMap, span: Span) -> Value {
    let file = sources.get(span.file);
    let start = file.line_col_utf16(span.start as usize);
    let end = file.line_col_utf16(span.end as usize);
    json!({
        "start": { "line": start.line, "character": start.character },
        "end": { "line": end.line, "character": end.character },
    })
}

/// One JSON object per diagnostic, positions 0-based with UTF-16 columns as in LSP.
pub fn json_record(d: &Diagnostic, sources: &SourceMap) -> Value {
    let primary = d.primary_span();
    json!({
        "code": d.code,
        "severity": d.severity.as_str(),
        "message": d.message,
        "file": primary.map(|s| sources.get(s.file).name.clone()),
        "range": primary.map(|s| range_json(sources, s)),
        "labels": d.labels.iter().map(|l| json!({
            "message": l.message,
            "primary": l.primary,
            "file": sources.get(l.span.file).name,
            "range": range_json(sources, l.span),
        })).collect::<Vec<_>>(),
        "help": d.help_text(),
        "docs": format!("docs/diagnostics.md#{}", d.docs_anchor()),
    })
}

pub fn json_lines(diags: &[Diagnostic], sources: &SourceMap) -> String {
    let mut out = String::new();
    for d in diags {
        out.push_str(&json_record(d, sources).to_string());
        out.push('\n');
    }
    out
}

/// Escapes a GitHub workflow-command property or message.
fn gh_escape(s: &str, property: bool) -> String {
    // Control characters from the source (escape sequences) never reach the log raw.
    let mut out = conv_syntax::excerpt::shown(s)
        .replace('%', "%25")
        .replace('\r', "%0D")
        .replace('\n', "%0A");
    if property {
        out = out.replace(':', "%3A").replace(',', "%2C");
    }
    out
}

pub fn github(diags: &[Diagnostic], sources: &SourceMap) -> String {
    let mut out = String::new();
    for d in diags {
        let level = match d.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
            Severity::Advice => "notice",
        };
        let mut props = vec![format!("title={}", gh_escape(d.code, true))];
        if let Some(span) = d.primary_span() {
            let file = sources.get(span.file);
            let (line, col) = file.line_col_human(span.start as usize);
            let (end_line, end_col) = file.line_col_human(span.end as usize);
            props.insert(0, format!("file={}", gh_escape(&file.name, true)));
            props.insert(1, format!("line={line}"));
            props.insert(2, format!("col={col}"));
            props.insert(3, format!("endLine={end_line}"));
            props.insert(4, format!("endColumn={end_col}"));
        }
        let mut message = d.message.clone();
        if let Some(help) = d.help_text() {
            message.push('\n');
            message.push_str(&help);
        }
        out.push_str(&format!(
            "::{level} {}::{}\n",
            props.join(","),
            gh_escape(&message, false)
        ));
    }
    out
}

pub fn sarif(diags: &[Diagnostic], sources: &SourceMap) -> String {
    let mut rule_ids: Vec<&str> = diags.iter().map(|d| d.code).collect();
    rule_ids.sort_unstable();
    rule_ids.dedup();
    let rules: Vec<Value> = rule_ids
        .iter()
        .map(|id| {
            json!({
                "id": id,
                "helpUri": format!("docs/diagnostics.md#{}", conv_syntax::diag::anchor_of(id)),
            })
        })
        .collect();
    let results: Vec<Value> = diags
        .iter()
        .map(|d| {
            let level = match d.severity {
                Severity::Error => "error",
                Severity::Warning => "warning",
                Severity::Advice => "note",
            };
            let locations: Vec<Value> = d
                .primary_span()
                .map(|span| {
                    let file = sources.get(span.file);
                    let (line, col) = file.line_col_human(span.start as usize);
                    let (end_line, end_col) = file.line_col_human(span.end as usize);
                    vec![json!({
                        "physicalLocation": {
                            "artifactLocation": { "uri": file.name },
                            "region": { "startLine": line, "startColumn": col, "endLine": end_line, "endColumn": end_col },
                        }
                    })]
                })
                .unwrap_or_default();
            let mut text = d.message.clone();
            if let Some(help) = d.help_text() {
                text.push_str(" (");
                text.push_str(&help.replace('\n', "; "));
                text.push(')');
            }
            json!({
                "ruleId": d.code,
                "ruleIndex": rule_ids.iter().position(|r| *r == d.code),
                "level": level,
                "message": { "text": text },
                "locations": locations,
            })
        })
        .collect();
    let doc = json!({
        "version": "2.1.0",
        "runs": [{
            "tool": { "driver": {
                "name": "convc",
                "version": env!("CARGO_PKG_VERSION"),
                "rules": rules,
            }},
            "results": results,
        }],
    });
    let mut s = serde_json::to_string_pretty(&doc).unwrap_or_default();
    s.push('\n');
    s
}
