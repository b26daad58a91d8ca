//! The server as an editor drives it: diagnostics, hover, URIs, lifecycle.

mod common;

use common::Client;
use serde_json::{json, Value};

const BAD: &str = "// Förderband\nscenario \"t\" { /* 😀 */ titel = \"x\" }\n";
const URI: &str = "file:///tmp/lsp-test.conv";

fn unknown_field(params: &Value) -> Value {
    params["diagnostics"]
        .as_array()
        .expect("a diagnostics list")
        .iter()
        .find(|d| d["code"] == "conv::schema::unknown_field")
        .unwrap_or_else(|| panic!("the misspelt field is reported: {params}"))
        .clone()
}

#[test]
fn diagnostics_arrive_with_utf16_ranges_and_codes() {
    let mut client = Client::start();
    let params = client.open(URI, BAD, 1);
    let unknown = unknown_field(&params);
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
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn hover_shows_the_schema_entry_of_a_field() {
    let mut client = Client::start();
    let text = "drive head {\n    pulley { radius = 0.5 m }\n}\n";
    client.open(URI, text, 1);
    let id = client.request(
        "textDocument/hover",
        json!({ "textDocument": { "uri": URI }, "position": { "line": 1, "character": 14 } }),
    );
    let answer = client.response(id);
    let value = answer["result"]["contents"]["value"]
        .as_str()
        .unwrap_or_else(|| panic!("a hover: {answer}"))
        .to_string();
    assert!(value.contains("pulley.radius"), "{value}");
    assert!(value.contains("[m]"), "{value}");
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn file_uris_decode_to_paths() {
    assert_eq!(
        conv_lsp::uri_to_path("file:///a/b%20c.conv"),
        Some(std::path::PathBuf::from("/a/b c.conv"))
    );
    assert_eq!(conv_lsp::uri_to_path("untitled:1"), None);
}

/// Seven unusual URIs, four of which were dropped without a word before:
/// each gets its diagnostics under exactly the URI the client sent.
#[test]
fn unusual_uris_get_their_diagnostics() {
    let mut client = Client::start();
    let uris = [
        "untitled:Untitled-1",
        "file:///tmp/with%20space.conv",
        "file:///tmp/raw space.conv",
        "file:///C:/Users/me/belt.conv",
        "file:///c%3A/Users/me/belt.conv",
        "file:///C:\\Users\\me\\belt.conv",
        "file:///tmp/%E6%97%A5%E6%9C%AC.conv",
        "file://fileserver/share/belt.conv",
    ];
    for (i, uri) in uris.iter().enumerate() {
        let params = client.open(uri, BAD, i as i64 + 1);
        unknown_field(&params);
    }
    // The URIs that name no local file are explained in the log.
    let notes: Vec<String> = client
        .drain()
        .iter()
        .filter(|m| m["method"] == "window/logMessage")
        .map(|m| m["params"]["message"].as_str().unwrap().to_string())
        .collect();
    assert!(
        notes.iter().any(|n| n.contains("untitled:Untitled-1")),
        "{notes:?}"
    );
    assert!(notes.iter().any(|n| n.contains("fileserver")), "{notes:?}");
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn a_request_after_shutdown_is_refused_with_invalid_request() {
    let mut client = Client::start();
    let id = client.request("shutdown", Value::Null);
    assert_eq!(client.response(id)["result"], Value::Null);
    let late = client.request(
        "textDocument/hover",
        json!({ "textDocument": { "uri": URI }, "position": { "line": 0, "character": 0 } }),
    );
    let answer = client.response(late);
    assert_eq!(answer["error"]["code"], json!(-32600), "{answer}");
    client.notify("exit", Value::Null);
    assert_eq!(client.close(), 0);
}

#[test]
fn exit_without_shutdown_ends_with_status_1() {
    let client = Client::start();
    client.notify("exit", Value::Null);
    assert_eq!(client.close(), 1);
}

#[test]
fn requests_before_initialize_are_refused() {
    let mut client = Client::spawn(conv_lsp::Analysis::default());
    let id = client.request(
        "textDocument/hover",
        json!({ "textDocument": { "uri": URI }, "position": { "line": 0, "character": 0 } }),
    );
    assert_eq!(client.response(id)["error"]["code"], json!(-32002));
    assert_eq!(client.close(), 1);
}

#[test]
fn incremental_changes_edit_the_text_in_utf16_positions() {
    let mut client = Client::start();
    client.open(URI, BAD, 1);
    // Replace `titel` (line 1, UTF-16 columns 24..29, after the emoji) with
    // `title`: the diagnostic goes.
    client.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": URI, "version": 2 }, "contentChanges": [
            { "range": { "start": { "line": 1, "character": 24 }, "end": { "line": 1, "character": 29 } }, "text": "title" }
        ] }),
    );
    let params = client.publish(URI, 2);
    let codes: Vec<&Value> = params["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| &d["code"])
        .collect();
    assert!(
        !codes.contains(&&json!("conv::schema::unknown_field")),
        "{params}"
    );
    // And back, in two changes of one notification.
    client.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": URI, "version": 3 }, "contentChanges": [
            { "range": { "start": { "line": 1, "character": 24 }, "end": { "line": 1, "character": 29 } }, "text": "" },
            { "range": { "start": { "line": 1, "character": 24 }, "end": { "line": 1, "character": 24 } }, "text": "titel" }
        ] }),
    );
    unknown_field(&client.publish(URI, 3));
    assert_eq!(client.shutdown(), 0);
}
