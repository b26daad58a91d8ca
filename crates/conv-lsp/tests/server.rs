//! The server over an in-memory connection, as an editor drives it.

use lsp_server::{Connection, Message, Notification, Request, RequestId};
use serde_json::{json, Value};
use std::time::Duration;

const BAD: &str = "// Förderband\nscenario \"t\" { /* 😀 */ titel = \"x\" }\n";

fn recv(client: &Connection) -> Message {
    client
        .receiver
        .recv_timeout(Duration::from_secs(20))
        .expect("the server answers")
}

fn start() -> (Connection, std::thread::JoinHandle<()>) {
    let (server, client) = Connection::memory();
    let handle = std::thread::spawn(move || {
        conv_lsp::serve(&server).expect("serves");
    });
    client
        .sender
        .send(Message::Request(Request::new(
            RequestId::from(1),
            "initialize".into(),
            json!({ "capabilities": { "textDocument": { "publishDiagnostics": { "relatedInformation": true } } } }),
        )))
        .unwrap();
    assert!(matches!(recv(&client), Message::Response(_)));
    client
        .sender
        .send(Message::Notification(Notification::new(
            "initialized".into(),
            json!({}),
        )))
        .unwrap();
    (client, handle)
}

fn open(client: &Connection, text: &str) -> Value {
    client
        .sender
        .send(Message::Notification(Notification::new(
            "textDocument/didOpen".into(),
            json!({ "textDocument": { "uri": "file:///tmp/lsp-test.conv", "languageId": "conv", "version": 1, "text": text } }),
        )))
        .unwrap();
    match recv(client) {
        Message::Notification(n) => {
            assert_eq!(n.method, "textDocument/publishDiagnostics");
            n.params
        }
        other => panic!("{other:?}"),
    }
}

fn shutdown(client: Connection, handle: std::thread::JoinHandle<()>) {
    client
        .sender
        .send(Message::Request(Request::new(
            RequestId::from(99),
            "shutdown".into(),
            json!(null),
        )))
        .unwrap();
    let _ = recv(&client);
    client
        .sender
        .send(Message::Notification(Notification::new(
            "exit".into(),
            json!(null),
        )))
        .unwrap();
    handle.join().unwrap();
}

#[test]
fn diagnostics_arrive_with_utf16_ranges_and_codes() {
    let (client, handle) = start();
    let params = open(&client, BAD);
    let diags = params["diagnostics"].as_array().unwrap();
    let unknown = diags
        .iter()
        .find(|d| d["code"] == "conv::schema::unknown_field")
        .expect("the misspelt field is reported");
    // `titel` starts after `scenario "t" { /* 😀 */ ` on line 1 (0-based):
    // 15 + 3 characters, the emoji counts 2 UTF-16 units, then 4 more.
    assert_eq!(
        unknown["range"]["start"],
        json!({ "line": 1, "character": 24 })
    );
    assert_eq!(
        unknown["range"]["end"],
        json!({ "line": 1, "character": 29 })
    );
    assert!(unknown["message"]
        .as_str()
        .unwrap()
        .contains("did you mean `title`"));
    shutdown(client, handle);
}

#[test]
fn hover_shows_the_schema_entry_of_a_field() {
    let (client, handle) = start();
    let text = "drive head {\n    pulley { radius = 0.5 m }\n}\n";
    let _ = open(&client, text);
    client
        .sender
        .send(Message::Request(Request::new(
            RequestId::from(2),
            "textDocument/hover".into(),
            json!({ "textDocument": { "uri": "file:///tmp/lsp-test.conv" }, "position": { "line": 1, "character": 14 } }),
        )))
        .unwrap();
    let Message::Response(r) = recv(&client) else {
        panic!()
    };
    let value = r.result.expect("a hover")["contents"]["value"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(value.contains("pulley.radius"), "{value}");
    assert!(value.contains("[m]"), "{value}");
    shutdown(client, handle);
}

#[test]
fn file_uris_decode_to_paths() {
    assert_eq!(
        conv_lsp::uri_to_path("file:///a/b%20c.conv"),
        Some(std::path::PathBuf::from("/a/b c.conv"))
    );
    assert_eq!(conv_lsp::uri_to_path("untitled:1"), None);
}
