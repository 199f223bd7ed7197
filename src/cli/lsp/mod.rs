//! `secc lsp`: a Language Server Protocol server on standard input and output.
//!
//! Thin by design: the language knowledge is [`secc::index`] (hover, definition, completion,
//! symbols) and [`secc::compile_str`] (diagnostics, exactly those of `secc check`); this module
//! converts positions (UTF-16, [`position`]) and URIs ([`uri`]) and runs the loop. The loop is
//! synchronous: one message is read, answered, and the next read, so a test can drive
//! [`serve`] with any reader and writer.

mod position;
mod uri;

use super::Exit;
use lsp_server::{ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types as lsp;
use position::Lines;
use secc::index::{self, CompletionKind, DeclKind, Index};
use std::collections::HashMap;
use std::io::{BufRead, Read as _, Write};

/// Arguments of `secc lsp`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Talk over standard input and output (the only transport; accepted because editors
    /// pass it).
    #[arg(long)]
    pub stdio: bool,
}

/// Runs `secc lsp` until the client says `exit` or closes standard input.
pub fn run(_args: &Args) -> Exit {
    let stdin = std::io::stdin();
    let stdout = std::io::stdout();
    serve(&mut stdin.lock(), &mut stdout.lock())
}

/// Serves one client: reads messages from `input`, writes replies to `output`. Exit 0 after
/// `shutdown` then `exit`, 1 for `exit` (or the end of input) without `shutdown`, as the
/// protocol says; 2 when the output cannot be written.
pub fn serve(input: &mut impl BufRead, output: &mut impl Write) -> Exit {
    let mut server = Server::default();
    loop {
        let message = match read_message(input) {
            Ok(Some(body)) => match serde_json::from_str::<Message>(&body) {
                Ok(message) => message,
                Err(e) => {
                    errln!("secc lsp: ignoring a message that is not JSON-RPC: {e}");
                    continue;
                }
            },
            Ok(None) => return server.exit_code(),
            Err(Framing::Malformed(why)) => {
                errln!("secc lsp: ignoring a malformed message: {why}");
                continue;
            }
            Err(Framing::Io(e)) => {
                return super::error::fail(&super::error::CliError::ReadStdin {
                    error: e.to_string(),
                });
            }
        };
        if matches!(&message, Message::Notification(n) if n.method == "exit") {
            return server.exit_code();
        }
        for reply in server.handle(message) {
            if let Err(e) = reply.write(output) {
                return super::error::fail(&super::error::CliError::WriteStdout {
                    error: e.to_string(),
                });
            }
        }
    }
}

/// Why a message could not be read.
enum Framing {
    /// Bad headers or body: skipped, the next message is read.
    Malformed(String),
    /// The input itself failed: the server stops.
    Io(std::io::Error),
}

/// The largest message body read: a whole ontology file, JSON-escaped, with room to spare.
fn max_body() -> u64 {
    4 * secc::limits::ONTOLOGY.bytes()
}

/// The longest header line read; clients send two short ones.
const MAX_HEADER: u64 = 4096;

/// Reads one `Content-Length`-framed body. `None` at the end of the input. Unlike
/// `lsp_server::Message::read`, a huge `Content-Length` is refused rather than allocated, and
/// an error leaves the input at the next message where it can.
fn read_message<R: BufRead>(input: &mut R) -> Result<Option<String>, Framing> {
    let mut length: Option<u64> = None;
    let mut line = String::new();
    loop {
        line.clear();
        let read = (&mut *input)
            .take(MAX_HEADER)
            .read_line(&mut line)
            .map_err(|e| match e.kind() {
                std::io::ErrorKind::InvalidData => {
                    Framing::Malformed("a header is not UTF-8".into())
                }
                _ => Framing::Io(e),
            })?;
        if read == 0 {
            return Ok(None);
        }
        let header = line.trim_end_matches(['\r', '\n']);
        if header.is_empty() {
            break;
        }
        if let Some((name, value)) = header.split_once(':') {
            if name.trim().eq_ignore_ascii_case("content-length") {
                length = value.trim().parse().ok();
            }
        }
    }
    let Some(length) = length else {
        return Err(Framing::Malformed("no valid Content-Length header".into()));
    };
    let max = max_body();
    if length > max {
        // Skip the body, so the next message is found.
        std::io::copy(&mut (&mut *input).take(length), &mut std::io::sink())
            .map_err(Framing::Io)?;
        return Err(Framing::Malformed(format!(
            "a body of {length} bytes, more than the {max} read"
        )));
    }
    let mut body = Vec::new();
    (&mut *input)
        .take(length)
        .read_to_end(&mut body)
        .map_err(Framing::Io)?;
    String::from_utf8(body)
        .map(Some)
        .map_err(|_| Framing::Malformed("the body is not UTF-8".into()))
}

/// An open document: its text, its index, and the URIs its last diagnostics went to (itself
/// and included files), to clear them later.
struct Document {
    text: String,
    index: Index,
    published: Vec<lsp::Uri>,
}

/// The server's state between messages.
#[derive(Default)]
struct Server {
    initialized: bool,
    shut_down: bool,
    documents: HashMap<lsp::Uri, Document>,
}

impl Server {
    fn exit_code(&self) -> Exit {
        if self.shut_down {
            Exit::Success
        } else {
            Exit::Failure
        }
    }

    /// The replies to one message (responses and notifications).
    fn handle(&mut self, message: Message) -> Vec<Message> {
        match message {
            Message::Request(request) => vec![Message::Response(self.request(request))],
            Message::Notification(n) if self.initialized && !self.shut_down => self.notification(n),
            // Before `initialize` and after `shutdown` notifications are dropped (the spec).
            Message::Notification(_) | Message::Response(_) => Vec::new(),
        }
    }

    fn request(&mut self, request: Request) -> Response {
        let Request { id, method, params } = request;
        if method == "initialize" && !self.initialized {
            self.initialized = true;
            return ok(id, initialize_result());
        }
        if !self.initialized {
            return error(
                id,
                ErrorCode::ServerNotInitialized,
                "send `initialize` first",
            );
        }
        if self.shut_down {
            return error(id, ErrorCode::InvalidRequest, "the server is shutting down");
        }
        // One arm a request, each advertised in `capabilities`.
        match method.as_str() {
            "initialize" => error(id, ErrorCode::InvalidRequest, "already initialized"),
            "shutdown" => {
                self.shut_down = true;
                ok(id, serde_json::Value::Null)
            }
            "textDocument/hover" => self.answer(id, params, Self::hover),
            "textDocument/definition" => self.answer(id, params, Self::definition),
            "textDocument/completion" => self.answer(id, params, Self::completion),
            "textDocument/documentSymbol" => self.answer(id, params, Self::symbols),
            "textDocument/formatting" => self.answer(id, params, Self::format),
            _ => error(
                id,
                ErrorCode::MethodNotFound,
                &format!("`{method}` is not supported"),
            ),
        }
    }

    /// Decodes a request's parameters, runs `handler`, and encodes its result (`null` when it
    /// has none, as the protocol allows for every request here).
    fn answer<P, R>(
        &self,
        id: RequestId,
        params: serde_json::Value,
        handler: fn(&Self, P) -> Option<R>,
    ) -> Response
    where
        P: serde::de::DeserializeOwned,
        R: serde::Serialize,
    {
        match serde_json::from_value::<P>(params) {
            Ok(params) => match serde_json::to_value(handler(self, params)) {
                Ok(value) => ok(id, value),
                Err(e) => error(id, ErrorCode::InternalError, &e.to_string()),
            },
            Err(e) => error(id, ErrorCode::InvalidParams, &e.to_string()),
        }
    }

    fn notification(&mut self, n: Notification) -> Vec<Message> {
        match n.method.as_str() {
            "textDocument/didOpen" => {
                match serde_json::from_value::<lsp::DidOpenTextDocumentParams>(n.params) {
                    Ok(p) => self.update(p.text_document.uri, p.text_document.text),
                    Err(e) => invalid_notification("didOpen", &e),
                }
            }
            "textDocument/didChange" => {
                match serde_json::from_value::<lsp::DidChangeTextDocumentParams>(n.params) {
                    // Full sync: the last change holds the whole text.
                    Ok(p) => match p.content_changes.into_iter().next_back() {
                        Some(change) => self.update(p.text_document.uri, change.text),
                        None => Vec::new(),
                    },
                    Err(e) => invalid_notification("didChange", &e),
                }
            }
            "textDocument/didClose" => {
                match serde_json::from_value::<lsp::DidCloseTextDocumentParams>(n.params) {
                    Ok(p) => self.close(&p.text_document.uri),
                    Err(e) => invalid_notification("didClose", &e),
                }
            }
            _ => Vec::new(),
        }
    }

    /// A document's new text: index it, compile it, publish its diagnostics, and clear those of
    /// files that no longer have any.
    fn update(&mut self, uri: lsp::Uri, text: String) -> Vec<Message> {
        let name = document_name(&uri);
        let index = Index::build(&text, &name);
        let mut by_file = diagnostics_by_file(&text, &name, &uri);
        let previous = self
            .documents
            .remove(&uri)
            .map(|d| d.published)
            .unwrap_or_default();
        // The document itself always gets a notification, empty when it is clean.
        if !by_file.iter().any(|(u, _)| *u == uri) {
            by_file.push((uri.clone(), Vec::new()));
        }
        for old in previous {
            if !by_file.iter().any(|(u, _)| *u == old) {
                by_file.push((old, Vec::new()));
            }
        }
        let published = by_file.iter().map(|(u, _)| u.clone()).collect();
        self.documents.insert(
            uri,
            Document {
                text,
                index,
                published,
            },
        );
        by_file.into_iter().map(|(u, d)| publish(u, d)).collect()
    }

    fn close(&mut self, uri: &lsp::Uri) -> Vec<Message> {
        let Some(document) = self.documents.remove(uri) else {
            return Vec::new();
        };
        document
            .published
            .into_iter()
            .map(|u| publish(u, Vec::new()))
            .collect()
    }

    /// The open document and the byte offset of a position in it.
    fn at(&self, at: &lsp::TextDocumentPositionParams) -> Option<(&Document, usize)> {
        let document = self.documents.get(&at.text_document.uri)?;
        let offset = Lines::new(&document.text).offset(at.position);
        Some((document, offset))
    }

    fn hover(&self, p: lsp::HoverParams) -> Option<lsp::Hover> {
        let (document, offset) = self.at(&p.text_document_position_params)?;
        let index = &document.index;
        let hover = index.hover(index.root(), offset)?;
        Some(lsp::Hover {
            contents: lsp::HoverContents::Markup(lsp::MarkupContent {
                kind: lsp::MarkupKind::Markdown,
                value: hover.markdown,
            }),
            range: Some(Lines::new(&document.text).range(hover.span)),
        })
    }

    fn definition(&self, p: lsp::GotoDefinitionParams) -> Option<lsp::GotoDefinitionResponse> {
        let (document, offset) = self.at(&p.text_document_position_params)?;
        let index = &document.index;
        let location = match index.definition(index.root(), offset)? {
            index::Definition::Decl { file, span } => {
                let source = index.file(file)?;
                let uri = if file == index.root() {
                    p.text_document_position_params.text_document.uri.clone()
                } else {
                    uri::of_file(&source.name)?
                };
                lsp::Location::new(uri, Lines::new(&source.text).range(span))
            }
            index::Definition::File(path) => {
                let start = lsp::Position::new(0, 0);
                let uri = uri::of_file(path.to_str()?)?;
                lsp::Location::new(uri, lsp::Range::new(start, start))
            }
        };
        Some(lsp::GotoDefinitionResponse::Scalar(location))
    }

    fn completion(&self, p: lsp::CompletionParams) -> Option<lsp::CompletionResponse> {
        let (document, offset) = self.at(&p.text_document_position)?;
        let index = &document.index;
        let items = index
            .completions(index.root(), offset)
            .into_iter()
            .map(|c| lsp::CompletionItem {
                kind: Some(completion_kind(c.kind)),
                detail: Some(c.detail),
                documentation: (!c.documentation.is_empty()).then_some(
                    lsp::Documentation::MarkupContent(lsp::MarkupContent {
                        kind: lsp::MarkupKind::Markdown,
                        value: c.documentation,
                    }),
                ),
                label: c.label,
                ..lsp::CompletionItem::default()
            })
            .collect();
        Some(lsp::CompletionResponse::Array(items))
    }

    /// `secc fmt` of the open text, as one edit replacing it all (none when it is formatted);
    /// a file with syntax errors is left as it is, as `secc fmt` leaves it (its diagnostics are
    /// already published).
    fn format(&self, p: lsp::DocumentFormattingParams) -> Option<Vec<lsp::TextEdit>> {
        let document = self.documents.get(&p.text_document.uri)?;
        let formatted =
            secc::format_str(&document.text, &document_name(&p.text_document.uri)).ok()?;
        if formatted == document.text {
            return Some(Vec::new());
        }
        let whole = Lines::new(&document.text).range(secc::syntax::ast::Span {
            start: 0,
            end: document.text.len(),
        });
        Some(vec![lsp::TextEdit::new(whole, formatted)])
    }

    fn symbols(&self, p: lsp::DocumentSymbolParams) -> Option<lsp::DocumentSymbolResponse> {
        let document = self.documents.get(&p.text_document.uri)?;
        let index = &document.index;
        let lines = Lines::new(&document.text);
        #[allow(
            deprecated,
            reason = "`deprecated` is a required field of lsp-types' struct"
        )]
        let symbols = index
            .symbols(index.root())
            .into_iter()
            .map(|s| lsp::DocumentSymbol {
                name: s.name,
                detail: Some(s.kind.word().to_string()),
                kind: symbol_kind(s.kind),
                tags: None,
                deprecated: None,
                range: lines.range(s.extent),
                selection_range: lines.range(s.span),
                children: None,
            })
            .collect();
        Some(lsp::DocumentSymbolResponse::Nested(symbols))
    }
}

/// The name a document is compiled under (what `secc check` would call it): its path, or for a
/// buffer that is no file its URI.
fn document_name(uri: &lsp::Uri) -> String {
    uri::to_path(uri).unwrap_or_else(|| uri.as_str().to_string())
}

/// What the server does, and nothing more.
fn capabilities() -> lsp::ServerCapabilities {
    lsp::ServerCapabilities {
        text_document_sync: Some(lsp::TextDocumentSyncCapability::Kind(
            lsp::TextDocumentSyncKind::FULL,
        )),
        hover_provider: Some(lsp::HoverProviderCapability::Simple(true)),
        definition_provider: Some(lsp::OneOf::Left(true)),
        completion_provider: Some(lsp::CompletionOptions {
            // `(` starts a role, `:` a SEC row's cells or topology cases, `,` a transform, `/`
            // a sub-category, a space the next word of a line.
            trigger_characters: Some(["(", ":", ",", "/", " "].map(String::from).to_vec()),
            ..lsp::CompletionOptions::default()
        }),
        document_symbol_provider: Some(lsp::OneOf::Left(true)),
        document_formatting_provider: Some(lsp::OneOf::Left(true)),
        ..lsp::ServerCapabilities::default()
    }
}

fn initialize_result() -> lsp::InitializeResult {
    lsp::InitializeResult {
        capabilities: capabilities(),
        server_info: Some(lsp::ServerInfo {
            name: "secc".into(),
            version: Some(env!("CARGO_PKG_VERSION").into()),
        }),
    }
}

fn ok(id: RequestId, result: impl serde::Serialize) -> Response {
    match serde_json::to_value(result) {
        // Serializing a `Value` again cannot fail.
        Ok(value) => Response::new_ok(id, value),
        Err(e) => error(id, ErrorCode::InternalError, &e.to_string()),
    }
}

fn error(id: RequestId, code: ErrorCode, message: &str) -> Response {
    Response::new_err(id, code as i32, message.to_string())
}

fn invalid_notification(method: &str, e: &serde_json::Error) -> Vec<Message> {
    errln!("secc lsp: ignoring `{method}` with bad parameters: {e}");
    Vec::new()
}

fn publish(uri: lsp::Uri, diagnostics: Vec<lsp::Diagnostic>) -> Message {
    let params = lsp::PublishDiagnosticsParams {
        uri,
        diagnostics,
        version: None,
    };
    Message::Notification(Notification {
        method: "textDocument/publishDiagnostics".into(),
        params: serde_json::to_value(params).unwrap_or_default(),
    })
}

/// `secc check`'s diagnostics of a document, grouped by the file they are in (the document,
/// or a file it includes), in the order the compiler gives them.
fn diagnostics_by_file(
    text: &str,
    name: &str,
    uri: &lsp::Uri,
) -> Vec<(lsp::Uri, Vec<lsp::Diagnostic>)> {
    let report = match secc::compile_str(text, name) {
        Ok(compiled) => compiled.warnings,
        Err(report) => report,
    };
    let mut out: Vec<(lsp::Uri, Vec<lsp::Diagnostic>)> = Vec::new();
    for d in &report.diagnostics {
        let file_uri = if d.file.name == name {
            Some(uri.clone())
        } else {
            uri::of_file(&d.file.name)
        };
        let Some(file_uri) = file_uri else { continue };
        let converted = convert(d, &file_uri);
        match out.iter_mut().find(|(u, _)| *u == file_uri) {
            Some((_, list)) => list.push(converted),
            None => out.push((file_uri, vec![converted])),
        }
    }
    out
}

/// One diagnostic: its code and message as `secc check` prints them, the first label as the
/// range, the other labels (and the help) as related information.
fn convert(d: &secc::check::Diagnostic, uri: &lsp::Uri) -> lsp::Diagnostic {
    let lines = Lines::new(&d.file.text);
    let labels: Vec<(lsp::Range, String)> = miette::Diagnostic::labels(&d.error)
        .into_iter()
        .flatten()
        .map(|l| {
            let span = secc::syntax::ast::Span {
                start: l.offset(),
                end: l.offset() + l.len(),
            };
            (lines.range(span), l.label().unwrap_or("").to_string())
        })
        .collect();
    let range = labels.first().map_or_else(lsp::Range::default, |(r, _)| *r);
    let mut related: Vec<lsp::DiagnosticRelatedInformation> = labels
        .iter()
        .skip(1)
        .map(|(range, message)| lsp::DiagnosticRelatedInformation {
            location: lsp::Location::new(uri.clone(), *range),
            message: message.clone(),
        })
        .collect();
    if let Some(help) = d.help() {
        related.push(lsp::DiagnosticRelatedInformation {
            location: lsp::Location::new(uri.clone(), range),
            message: format!("help: {help}"),
        });
    }
    lsp::Diagnostic {
        range,
        severity: Some(if d.is_warning() {
            lsp::DiagnosticSeverity::WARNING
        } else {
            lsp::DiagnosticSeverity::ERROR
        }),
        code: Some(lsp::NumberOrString::String(d.code())),
        code_description: errors_doc(&d.code()).map(|href| lsp::CodeDescription { href }),
        source: Some("secc".into()),
        message: d.to_string(),
        related_information: (!related.is_empty()).then_some(related),
        ..lsp::Diagnostic::default()
    }
}

/// The section of `docs/errors.md` about a code, as a `file://` URL: only when the docs are on
/// this machine (a build from a checkout), since the project has no published URL to point at.
fn errors_doc(code: &str) -> Option<lsp::Uri> {
    let doc = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/errors.md");
    if code.is_empty() || !doc.is_file() {
        return None;
    }
    // GitHub-style anchors: the heading is the code in backticks, so the anchor is the code.
    let uri = uri::from_path(doc.to_str()?)?;
    format!("{}#{code}", uri.as_str()).parse().ok()
}

fn completion_kind(kind: CompletionKind) -> lsp::CompletionItemKind {
    match kind {
        CompletionKind::Keyword | CompletionKind::Pattern => lsp::CompletionItemKind::KEYWORD,
        CompletionKind::Decl(DeclKind::Role) | CompletionKind::AnyRole => {
            lsp::CompletionItemKind::CLASS
        }
        CompletionKind::Decl(DeclKind::Property) => lsp::CompletionItemKind::PROPERTY,
        CompletionKind::Decl(DeclKind::Tool) => lsp::CompletionItemKind::STRUCT,
        CompletionKind::Decl(DeclKind::Category | DeclKind::Subcategory) => {
            lsp::CompletionItemKind::ENUM
        }
        CompletionKind::Decl(DeclKind::Action) | CompletionKind::Primitive => {
            lsp::CompletionItemKind::FUNCTION
        }
        CompletionKind::Cell | CompletionKind::Topology | CompletionKind::Transform => {
            lsp::CompletionItemKind::ENUM_MEMBER
        }
    }
}

fn symbol_kind(kind: DeclKind) -> lsp::SymbolKind {
    match kind {
        DeclKind::Role => lsp::SymbolKind::CLASS,
        DeclKind::Property => lsp::SymbolKind::PROPERTY,
        DeclKind::Tool => lsp::SymbolKind::STRUCT,
        DeclKind::Category => lsp::SymbolKind::ENUM,
        DeclKind::Subcategory => lsp::SymbolKind::ENUM_MEMBER,
        DeclKind::Action => lsp::SymbolKind::FUNCTION,
    }
}
