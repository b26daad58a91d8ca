//! conv-lsp: the language server for `.conv` scenarios. It runs exactly the
//! checks `convc check` runs (the `convc` library's pipeline: parse, check,
//! static design checks - never the solver), so the editor and CI cannot
//! disagree. Only this crate knows JSON-RPC and LSP types.
//!
//! Features: diagnostics on open and change (ranges in UTF-16, related
//! information for secondary labels when the client supports it), hover on
//! a field name (dimension, default and meaning from the schema).

use conv_syntax::ast::{Block, Entry, Item};
use conv_syntax::{Diagnostic, Severity, SourceFile, SourceMap, Span};
use lsp_server::{Connection, Message, Notification, Request, Response};
use lsp_types as lsp;
use std::collections::HashMap;
use std::path::PathBuf;

/// Open documents by URI.
#[derive(Default)]
pub struct Server {
    documents: HashMap<String, String>,
    related_information: bool,
}

/// `file:///a/b%20c.conv` -> `/a/b c.conv`.
pub fn uri_to_path(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file://")?;
    let mut out = Vec::new();
    let bytes = rest.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Ok(b) = u8::from_str_radix(&rest[i + 1..i + 3], 16) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8(out).ok().map(PathBuf::from)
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

impl Server {
    /// Runs the pipeline on an open document and turns the diagnostics of
    /// that document into LSP diagnostics.
    pub fn diagnostics(&self, uri: &str) -> Vec<lsp::Diagnostic> {
        let Some(text) = self.documents.get(uri) else {
            return Vec::new();
        };
        let path = uri_to_path(uri);
        let name = path
            .as_ref()
            .map_or_else(|| uri.to_string(), |p| p.display().to_string());
        let report = convc::check_source(SourceFile::new(name, path, text.clone()));
        let root = conv_syntax::FileId(0);
        report
            .diagnostics
            .iter()
            .map(|d| self.to_lsp(d, &report.sources, root, uri))
            .collect()
    }

    fn to_lsp(
        &self,
        d: &Diagnostic,
        sources: &SourceMap,
        root: conv_syntax::FileId,
        uri: &str,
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
        let related: Vec<lsp::DiagnosticRelatedInformation> = d
            .labels
            .iter()
            .filter(|l| !l.primary && l.span.file == root)
            .filter_map(|l| {
                Some(lsp::DiagnosticRelatedInformation {
                    location: lsp::Location {
                        uri: uri.parse().ok()?,
                        range: range(sources, l.span),
                    },
                    message: l.message.clone().unwrap_or_default(),
                })
            })
            .collect();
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
            related_information: (self.related_information && !related.is_empty())
                .then_some(related),
            ..lsp::Diagnostic::default()
        }
    }

    /// Hover text for the field name under `pos`: its dimension, default and
    /// meaning from the schema.
    pub fn hover(&self, uri: &str, pos: lsp::Position) -> Option<String> {
        let text = self.documents.get(uri)?;
        let file = SourceFile::new("hover", None, text.clone());
        let offset = file.offset_of_utf16(conv_syntax::LineCol {
            line: pos.line,
            character: pos.character,
        });
        let parsed = conv_syntax::parse(conv_syntax::FileId(0), text);
        for item in &parsed.file.items {
            let block = match item {
                Item::Block(b) => b,
                Item::Template(t) => &t.block,
                _ => continue,
            };
            if let Some(h) = hover_in(block, conv_sema::schema::TOP_LEVEL, offset) {
                return Some(h);
            }
        }
        None
    }

    /// Handles one message; returns the messages to send back.
    pub fn handle(&mut self, msg: Message) -> Vec<Message> {
        match msg {
            Message::Request(req) => vec![Message::Response(self.request(req))],
            Message::Notification(n) => self.notification(n),
            Message::Response(_) => Vec::new(),
        }
    }

    fn request(&mut self, req: Request) -> Response {
        if req.method == "textDocument/hover" {
            let params: Result<lsp::HoverParams, _> = serde_json::from_value(req.params);
            let result = params.ok().and_then(|p| {
                let uri = p
                    .text_document_position_params
                    .text_document
                    .uri
                    .as_str()
                    .to_string();
                self.hover(&uri, p.text_document_position_params.position)
            });
            let value = result.map(|text| lsp::Hover {
                contents: lsp::HoverContents::Markup(lsp::MarkupContent {
                    kind: lsp::MarkupKind::Markdown,
                    value: text,
                }),
                range: None,
            });
            return Response::new_ok(req.id, value);
        }
        Response::new_err(
            req.id,
            lsp_server::ErrorCode::MethodNotFound as i32,
            format!("convc-lsp does not handle `{}`", req.method),
        )
    }

    fn notification(&mut self, n: Notification) -> Vec<Message> {
        let uri = match n.method.as_str() {
            "textDocument/didOpen" => {
                let Ok(p) = serde_json::from_value::<lsp::DidOpenTextDocumentParams>(n.params)
                else {
                    return Vec::new();
                };
                let uri = p.text_document.uri.as_str().to_string();
                self.documents.insert(uri.clone(), p.text_document.text);
                uri
            }
            "textDocument/didChange" => {
                let Ok(p) = serde_json::from_value::<lsp::DidChangeTextDocumentParams>(n.params)
                else {
                    return Vec::new();
                };
                let uri = p.text_document.uri.as_str().to_string();
                // Full synchronisation: the last change holds the whole text.
                if let Some(change) = p.content_changes.into_iter().last() {
                    self.documents.insert(uri.clone(), change.text);
                }
                uri
            }
            "textDocument/didClose" => {
                let Ok(p) = serde_json::from_value::<lsp::DidCloseTextDocumentParams>(n.params)
                else {
                    return Vec::new();
                };
                let uri = p.text_document.uri.as_str().to_string();
                self.documents.remove(&uri);
                return vec![publish(&uri, Vec::new())];
            }
            _ => return Vec::new(),
        };
        vec![publish(&uri, self.diagnostics(&uri))]
    }
}

fn publish(uri: &str, diagnostics: Vec<lsp::Diagnostic>) -> Message {
    Message::Notification(Notification::new(
        "textDocument/publishDiagnostics".into(),
        serde_json::json!({ "uri": uri, "diagnostics": diagnostics }),
    ))
}

fn hover_in(
    block: &Block,
    specs: &[&'static conv_sema::schema::BlockSpec],
    offset: usize,
) -> Option<String> {
    if !(block.span.start as usize <= offset && offset <= block.span.end as usize) {
        return None;
    }
    let type_label = block.labels.first().map(|l| l.text());
    let spec = specs
        .iter()
        .copied()
        .filter(|s| s.kind == block.kind.name)
        .find(|s| s.type_name.is_none() || s.type_name.map(str::to_string) == type_label)?;
    for entry in &block.entries {
        match entry {
            Entry::Block(child) => {
                if let Some(h) = hover_in(child, spec.children, offset) {
                    return Some(h);
                }
            }
            Entry::Field(f)
                if (f.name.span.start as usize..=f.name.span.end as usize).contains(&offset) =>
            {
                let fs = spec.field(&f.name.name)?;
                let ty = match fs.ty {
                    conv_sema::schema::FieldType::Quantity(units) => {
                        format!("quantity [{}]", units.join(" or "))
                    }
                    conv_sema::schema::FieldType::Count => "whole number".into(),
                    conv_sema::schema::FieldType::Text => "string".into(),
                    conv_sema::schema::FieldType::List(u) => format!("list of [{u}]"),
                    conv_sema::schema::FieldType::Location => "place in the belt loop".into(),
                };
                let default = match fs.default {
                    conv_sema::schema::Default::Required => "required".to_string(),
                    conv_sema::schema::Default::Optional => "optional".to_string(),
                    conv_sema::schema::Default::Value(_, shown) => format!("default {shown}"),
                };
                return Some(format!(
                    "**{}** `{}.{}` - {ty}, {default}\n\n{}",
                    fs.name,
                    conv_sema::fields::block_title(spec),
                    fs.name,
                    fs.doc
                ));
            }
            _ => {}
        }
    }
    None
}

/// Serves on a connection until the client shuts down.
pub fn serve(connection: &Connection) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let capabilities = lsp::ServerCapabilities {
        text_document_sync: Some(lsp::TextDocumentSyncCapability::Kind(
            lsp::TextDocumentSyncKind::FULL,
        )),
        hover_provider: Some(lsp::HoverProviderCapability::Simple(true)),
        ..lsp::ServerCapabilities::default()
    };
    let init = connection.initialize(serde_json::to_value(capabilities)?)?;
    let params: lsp::InitializeParams = serde_json::from_value(init)?;
    let mut server = Server {
        related_information: params
            .capabilities
            .text_document
            .and_then(|t| t.publish_diagnostics)
            .and_then(|p| p.related_information)
            .unwrap_or(false),
        ..Server::default()
    };
    for msg in &connection.receiver {
        if let Message::Request(req) = &msg {
            if connection.handle_shutdown(req)? {
                return Ok(());
            }
        }
        for out in server.handle(msg) {
            connection.sender.send(out)?;
        }
    }
    Ok(())
}
