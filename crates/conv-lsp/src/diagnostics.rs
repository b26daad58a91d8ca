//! One check of a document: the `convc check` pipeline on its text, and the
//! conversion of its diagnostics to LSP diagnostics (ranges in UTF-16,
//! related information for secondary labels when the client supports it).

use crate::uri::{locate, Location};
use conv_syntax::{Diagnostic, Severity, SourceFile, SourceMap, Span};
use lsp_types as lsp;

/// Runs the pipeline on a document's text and turns the diagnostics of that
/// document into LSP diagnostics.
pub fn check(uri: &str, text: &str, related_information: bool) -> Vec<lsp::Diagnostic> {
    let path = match locate(uri) {
        Location::Path(p) => Some(p),
        Location::NotAFile(_) => None,
    };
    let name = path
        .as_ref()
        .map_or_else(|| uri.to_string(), |p| p.display().to_string());
    let report = convc::check_source(SourceFile::new(name, path, text.to_string()));
    let root = conv_syntax::FileId(0);
    report
        .diagnostics
        .iter()
        .map(|d| to_lsp(d, &report.sources, root, uri, related_information))
        .collect()
}

fn position(sources: &SourceMap, span: Span, end: bool) -> lsp::Position {
    let file = sources.get(span.file);
    let lc = file.line_col_utf16(if end { span.end } else { span.start } as usize);
    lsp::Position {
        line: lc.line,
        character: lc.character,
    }
}

fn range(sources: &SourceMap, span: Span) -> lsp::Range {
    lsp::Range {
        start: position(sources, span, false),
        end: position(sources, span, true),
    }
}

fn to_lsp(
    d: &Diagnostic,
    sources: &SourceMap,
    root: conv_syntax::FileId,
    uri: &str,
    related_information: bool,
) -> lsp::Diagnostic {
    // A problem located in an imported file is shown at the top of this
    // document, with its real place in the message.
    let primary = d.primary_span();
    let in_root = primary.filter(|s| s.file == root);
    let mut message = d.message.clone();
    if let (None, Some(span)) = (in_root, primary) {
        let file = sources.get(span.file);
        let (line, col) = file.line_col_human(span.start as usize);
        message = format!("{message} (in {}:{line}:{col})", file.name);
    }
    if let Some(help) = d.help_text() {
        message.push('\n');
        message.push_str(&help);
    }
    // Related information needs the document's URI as an `lsp::Uri`; a URI
    // the client sent that does not parse as one (raw spaces, backslashes)
    // gets the secondary labels in the message instead, never dropped.
    let parsed_uri: Option<lsp::Uri> = uri.parse().ok();
    let secondary = d
        .labels
        .iter()
        .filter(|l| !l.primary && l.span.file == root);
    let mut related = Vec::new();
    for label in secondary {
        let label_text = label.message.clone().unwrap_or_default();
        match (&parsed_uri, related_information) {
            (Some(uri), true) => related.push(lsp::DiagnosticRelatedInformation {
                location: lsp::Location {
                    uri: uri.clone(),
                    range: range(sources, label.span),
                },
                message: label_text,
            }),
            (None, true) => {
                let (line, col) = sources.get(root).line_col_human(label.span.start as usize);
                message.push_str(&format!("\n{line}:{col}: {label_text}"));
            }
            (_, false) => {}
        }
    }
    lsp::Diagnostic {
        range: in_root.map(|s| range(sources, s)).unwrap_or_default(),
        severity: Some(match d.severity {
            Severity::Error => lsp::DiagnosticSeverity::ERROR,
            Severity::Warning => lsp::DiagnosticSeverity::WARNING,
            Severity::Advice => lsp::DiagnosticSeverity::HINT,
        }),
        code: Some(lsp::NumberOrString::String(d.code.to_string())),
        source: Some("convc".into()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..lsp::Diagnostic::default()
    }
}

/// The diagnostic shown when the checker itself failed on a document: the
/// document is not known to be clean, so an empty list would be wrong.
pub fn internal_error(panic: &str) -> lsp::Diagnostic {
    lsp::Diagnostic {
        range: lsp::Range::default(),
        severity: Some(lsp::DiagnosticSeverity::ERROR),
        source: Some("convc-lsp".into()),
        message: format!(
            "convc could not check this version of the document: the checker failed \
             ({panic}). This is a bug in convc; `convc check` on the file shows the same \
             failure. The language server keeps running."
        ),
        ..lsp::Diagnostic::default()
    }
}
