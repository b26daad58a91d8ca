//! Every editor feature of the server, driven as an editor drives it
//! (issue 11, item 2): diagnostics with related information and fixes,
//! imports from open buffers, hover, completion, definition, references,
//! rename, symbols, code actions, inlay hints, semantic tokens, position
//! encodings and the advertised capabilities.

mod common;

use common::Client;
use serde_json::{json, Value};

const URI: &str = "file:///tmp/convc-lsp-features.conv";

/// A clean scenario (the minimal fixture's), with a constant and a probe.
const CLEAN: &str = "// expect: conv::units::mismatch
let carry_mass = 10 t

scenario \"minimal\" {
    title = \"Minimal complete scenario\"
}

drive head {
    motor vfd { rated_speed = 1485 rpm   max_torque = 2000 N*m }
    reducer { ratio = 20   inertia = 30 kg*m^2 }
    pulley { radius = 0.5 m   friction = 0.35 }
}

belt {
    segment carry  { mass = carry_mass   load = 10000 kg   units = 4 }
    pulley  tail   { mass = 500 kg }
    segment return { mass = 8000 kg   units = 4 }
    stiffness  = 1e6 N/m per loop
    damping    = 2e4 N*s/m per loop
    resistance = 5000 N
}

take_up gravity { force = 30000 N   mass = 1000 kg   at = return.end }

start sine { target = 3.88 m/s   time = 30 s }

simulate { until = end_of_start }

probe front = carry.unit[1]

expect {
    max(front.speed) <= 4 m/s
}
";

fn at(text: &str, needle: &str, plus: usize) -> Value {
    let offset = text
        .find(needle)
        .unwrap_or_else(|| panic!("`{needle}` is in the text"))
        + plus;
    let line = text[..offset].matches('\n').count();
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let character: usize = text[line_start..offset].encode_utf16().count();
    json!({ "line": line, "character": character })
}

fn doc_at(text: &str, needle: &str, plus: usize) -> Value {
    json!({ "textDocument": { "uri": URI }, "position": at(text, needle, plus) })
}

fn diagnostics(params: &Value) -> Vec<Value> {
    params["diagnostics"]
        .as_array()
        .cloned()
        .unwrap_or_default()
}

fn codes(params: &Value) -> Vec<String> {
    diagnostics(params)
        .iter()
        .map(|d| d["code"].as_str().unwrap_or("").to_string())
        .collect()
}

fn hover_text(client: &mut Client, text: &str, needle: &str, plus: usize) -> String {
    let result = client.call("textDocument/hover", doc_at(text, needle, plus));
    result["contents"]["value"]
        .as_str()
        .unwrap_or_else(|| panic!("a hover at `{needle}`: {result}"))
        .to_string()
}

fn labels(result: &Value) -> Vec<String> {
    result
        .as_array()
        .unwrap_or_else(|| panic!("a list: {result}"))
        .iter()
        .map(|i| i["label"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn the_clean_scenario_is_clean() {
    let mut client = Client::start();
    let params = client.open(URI, CLEAN, 1);
    assert!(
        diagnostics(&params).iter().all(|d| d["severity"] != 1),
        "{params}"
    );
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn exactly_the_implemented_capabilities_are_advertised_and_each_answers() {
    let (mut client, result) =
        Client::start_with_capabilities(conv_lsp::Analysis::default(), json!({}));
    let caps = result["capabilities"].as_object().unwrap();
    let mut advertised: Vec<&str> = caps.keys().map(String::as_str).collect();
    advertised.sort();
    assert_eq!(
        advertised,
        [
            "codeActionProvider",
            "completionProvider",
            "definitionProvider",
            "documentFormattingProvider",
            "documentSymbolProvider",
            "hoverProvider",
            "inlayHintProvider",
            "positionEncoding",
            "referencesProvider",
            "renameProvider",
            "semanticTokensProvider",
            "textDocumentSync",
        ]
    );
    client.open(URI, CLEAN, 1);
    let position = doc_at(CLEAN, "carry_mass", 0);
    let range =
        json!({ "start": { "line": 0, "character": 0 }, "end": { "line": 40, "character": 0 } });
    for (method, params) in [
        ("textDocument/hover", position.clone()),
        ("textDocument/completion", position.clone()),
        ("textDocument/definition", position.clone()),
        ("textDocument/references", position.clone()),
        ("textDocument/prepareRename", position.clone()),
        (
            "textDocument/rename",
            json!({ "textDocument": { "uri": URI }, "position": position["position"], "newName": "m" }),
        ),
        (
            "textDocument/documentSymbol",
            json!({ "textDocument": { "uri": URI } }),
        ),
        (
            "textDocument/codeAction",
            json!({ "textDocument": { "uri": URI }, "range": range, "context": { "diagnostics": [] } }),
        ),
        (
            "textDocument/inlayHint",
            json!({ "textDocument": { "uri": URI }, "range": range }),
        ),
        (
            "textDocument/semanticTokens/full",
            json!({ "textDocument": { "uri": URI } }),
        ),
        (
            "textDocument/formatting",
            json!({ "textDocument": { "uri": URI }, "options": { "tabSize": 4, "insertSpaces": true } }),
        ),
    ] {
        client.call(method, params);
    }
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn positions_are_utf8_when_the_client_offers_it() {
    let bad = "// Förderband\nscenario \"t\" { /* 😀 */ titel = \"x\" }\n";
    let (mut client, result) = Client::start_with_capabilities(
        conv_lsp::Analysis::default(),
        json!({ "general": { "positionEncodings": ["utf-8", "utf-16"] } }),
    );
    assert_eq!(result["capabilities"]["positionEncoding"], "utf-8");
    let params = client.open(URI, bad, 1);
    let unknown = diagnostics(&params)
        .into_iter()
        .find(|d| d["code"] == "conv::schema::unknown_field")
        .unwrap();
    // `scenario "t" { /* ` is 18 bytes, the emoji 4, ` */ ` 4.
    assert_eq!(
        unknown["range"]["start"],
        json!({ "line": 1, "character": 26 })
    );
    assert_eq!(
        unknown["range"]["end"],
        json!({ "line": 1, "character": 31 })
    );
    // A UTF-8 column in a change: `titel` -> `title`.
    client.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": URI, "version": 2 }, "contentChanges": [
            { "range": { "start": { "line": 1, "character": 26 }, "end": { "line": 1, "character": 31 } }, "text": "title" }
        ] }),
    );
    let params = client.publish(URI, 2);
    assert!(
        !codes(&params).contains(&"conv::schema::unknown_field".to_string()),
        "{params}"
    );
    assert_eq!(client.shutdown(), 0);
    // Without the offer: UTF-16.
    let (client, result) =
        Client::start_with_capabilities(conv_lsp::Analysis::default(), json!({}));
    assert_eq!(result["capabilities"]["positionEncoding"], "utf-16");
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn secondary_labels_are_related_information() {
    let mut client = Client::start();
    let text = CLEAN.replace("pulley { radius", "pulley { radus");
    let params = client.open(URI, &text, 1);
    let d = diagnostics(&params)
        .into_iter()
        .find(|d| d["code"] == "conv::schema::unknown_field")
        .expect("the misspelt field is reported");
    let related = d["relatedInformation"]
        .as_array()
        .expect("related information");
    assert_eq!(related[0]["location"]["uri"], URI);
    assert!(
        related[0]["message"].as_str().unwrap().contains("pulley"),
        "{d}"
    );
    assert_eq!(
        related[0]["location"]["range"]["start"],
        at(&text, "pulley {", 0)
    );
    // Without the capability, the label is in the message.
    let (mut client2, _) =
        Client::start_with_capabilities(conv_lsp::Analysis::default(), json!({}));
    let params = client2.open(URI, &text, 1);
    let d = diagnostics(&params)
        .into_iter()
        .find(|d| d["code"] == "conv::schema::unknown_field")
        .unwrap();
    assert!(
        d.get("relatedInformation").is_none_or(Value::is_null),
        "{d}"
    );
    assert!(
        d["message"]
            .as_str()
            .unwrap()
            .contains("in this `pulley` block"),
        "{d}"
    );
    assert_eq!(client.shutdown(), 0);
    assert_eq!(client2.shutdown(), 0);
}

/// Before: a problem inside a std template was pinned to 0:0.
#[test]
fn a_problem_inside_a_std_template_is_shown_at_its_from() {
    let mut client = Client::start();
    let text = CLEAN
        .replace(
            "let carry_mass",
            "use std::motors::li2022_300kw\nlet carry_mass",
        )
        .replace(
            "motor vfd { rated_speed = 1485 rpm   max_torque = 2000 N*m }",
            "motor induction from li2022_300kw { synchronous_speed = 1000 rpm }",
        );
    let params = client.open(URI, &text, 1);
    let from = at(&text, "li2022_300kw {", 0);
    let inside: Vec<Value> = diagnostics(&params)
        .into_iter()
        .filter(|d| {
            d["message"]
                .as_str()
                .unwrap_or("")
                .contains("(in std::motors:")
        })
        .collect();
    assert!(
        !inside.is_empty(),
        "a diagnostic inside std::motors: {params}"
    );
    for d in &inside {
        assert_eq!(d["range"]["start"], from, "{d}");
        let related = d["relatedInformation"]
            .as_array()
            .expect("the template's place");
        assert!(
            related
                .iter()
                .any(|r| r["message"].as_str().unwrap().starts_with("std::motors:")),
            "{d}"
        );
    }
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn imports_come_from_open_buffers_and_problems_there_are_shown_at_the_use() {
    let dir = tempfile::tempdir().unwrap();
    let lib_path = dir.path().join("lib.conv");
    std::fs::write(&lib_path, "let carry_mass = 10 t\n").unwrap();
    let root_path = dir.path().join("root.conv");
    let root_text = CLEAN.replace("let carry_mass = 10 t", "use \"lib.conv\"");
    std::fs::write(&root_path, &root_text).unwrap();
    let root_uri = conv_lsp::uri::path_to_uri(&root_path);
    let lib_uri = conv_lsp::uri::path_to_uri(&lib_path);
    let mut client = Client::start();
    let params = client.open(&root_uri, &root_text, 1);
    assert!(
        diagnostics(&params).iter().all(|d| d["severity"] != 1),
        "{params}"
    );
    // The library opened with an unsaved mistake: the scenario that imports
    // it sees the buffer, not the disk, and shows the problem at its `use`.
    client.open(&lib_uri, "let carry_mass = 10 tt\n", 1);
    let params = client.wait_for("the importer rechecked", |m| {
        m["method"] == "textDocument/publishDiagnostics"
            && m["params"]["uri"] == json!(root_uri)
            && m["params"]["diagnostics"]
                .as_array()
                .is_some_and(|d| !d.is_empty())
    })["params"]
        .clone();
    let mismatch = diagnostics(&params)
        .into_iter()
        .find(|d| d["code"] == "conv::units::unknown")
        .unwrap_or_else(|| panic!("{params}"));
    assert_eq!(
        mismatch["range"]["start"],
        json!({ "line": 1, "character": 0 }),
        "{mismatch}"
    );
    assert!(
        mismatch["message"]
            .as_str()
            .unwrap()
            .contains("lib.conv:1:"),
        "{mismatch}"
    );
    let related = mismatch["relatedInformation"].as_array().unwrap();
    assert!(
        related
            .iter()
            .any(|r| r["location"]["uri"] == json!(lib_uri)),
        "{mismatch}"
    );
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn hover_on_values_names_fields_and_codes() {
    let mut client = Client::start();
    client.open(URI, CLEAN, 1);
    // A value: dimension, SI value, and the field's display unit.
    let v = hover_text(&mut client, CLEAN, "1485 rpm", 1);
    assert!(v.contains("155.5 rad/s"), "{v}");
    assert!(v.contains("1485 rpm"), "{v}");
    // 10 t in a mass field: 10000 kg in SI and in the field's unit.
    let v = hover_text(&mut client, CLEAN, "10 t", 0);
    assert!(v.contains("1e+04 kg") || v.contains("10000 kg"), "{v}");
    // A `let` name, at its use: the definition and its value.
    let v = hover_text(&mut client, CLEAN, "carry_mass   load", 2);
    assert!(v.contains("let carry_mass = 10 t"), "{v}");
    assert!(v.contains("kg"), "{v}");
    // A field: schema documentation, default and range.
    let v = hover_text(&mut client, CLEAN, "friction", 2);
    assert!(v.contains("pulley.friction"), "{v}");
    assert!(v.contains("range"), "{v}");
    // A diagnostic code: the `convc explain` entry.
    let v = hover_text(&mut client, CLEAN, "conv::units::mismatch", 8);
    assert!(v.starts_with("## `conv::units::mismatch`"), "{v}");
    // A probe.
    let v = hover_text(&mut client, CLEAN, "front.speed", 1);
    assert!(v.contains("probe") && v.contains("carry.unit[1]"), "{v}");
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn hover_on_a_diagnostic_shows_its_catalogue_entry() {
    let mut client = Client::start();
    let text = CLEAN.replace("mass = 500 kg", "mass = 500");
    client.open(URI, &text, 1);
    let v = hover_text(&mut client, &text, "mass = 500", 7);
    assert!(v.contains("## `conv::units::mismatch`"), "{v}");
    assert_eq!(client.shutdown(), 0);
}

fn complete(client: &mut Client, text: &str, needle: &str, plus: usize) -> Vec<String> {
    client.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": URI, "version": 9 }, "contentChanges": [{ "text": text }] }),
    );
    labels(&client.call("textDocument/completion", doc_at(text, needle, plus)))
}

#[test]
fn completion_offers_what_is_valid_at_the_cursor() {
    let mut client = Client::start();
    client.open(URI, CLEAN, 1);
    // Block keywords and the fields not yet written.
    let text = CLEAN.replace(
        "pulley { radius = 0.5 m   friction = 0.35 }",
        "pulley { radius = 0.5 m\n    \n    }",
    );
    let items = complete(&mut client, &text, "0.5 m\n    ", 10);
    assert!(items.contains(&"friction".to_string()), "{items:?}");
    assert!(!items.contains(&"radius".to_string()), "{items:?}");
    let text = CLEAN.replace(
        "    reducer { ratio = 20   inertia = 30 kg*m^2 }\n",
        "    \n",
    );
    let items = complete(&mut client, &text, "N*m }\n    ", 11);
    for kind in ["reducer", "clutch", "gearbox"] {
        assert!(items.contains(&kind.to_string()), "{kind}: {items:?}");
    }
    let items = complete(&mut client, CLEAN, "\nscenario", 1);
    for kw in ["drive", "belt", "let", "probe", "use"] {
        assert!(items.contains(&kw.to_string()), "{kw}: {items:?}");
    }
    // Units of the field's dimension after a number.
    let text = CLEAN.replace("mass = 500 kg", "mass = 500 ");
    let items = complete(&mut client, &text, "mass = 500 ", 11);
    assert!(
        items.contains(&"kg".to_string()) && items.contains(&"t".to_string()),
        "{items:?}"
    );
    assert!(
        !items.contains(&"m".to_string()) && !items.contains(&"N".to_string()),
        "{items:?}"
    );
    // `let` names where a value starts.
    let text = CLEAN.replace("mass = carry_mass", "mass = ");
    let items = complete(&mut client, &text, "carry  { mass = ", 16);
    assert!(items.contains(&"carry_mass".to_string()), "{items:?}");
    // Templates after `from`.
    let text = format!(
        "use std::motors\n{}",
        CLEAN.replace("motor vfd {", "motor induction from  {")
    );
    let items = complete(&mut client, &text, "induction from ", 15);
    assert!(items.contains(&"li2022_300kw".to_string()), "{items:?}");
    // Places.
    let text = CLEAN.replace("at = return.end", "at = ");
    let items = complete(&mut client, &text, "at = ", 5);
    for place in ["return.end", "carry.start", "carry.unit[3]", "tail"] {
        assert!(items.contains(&place.to_string()), "{place}: {items:?}");
    }
    // Probe quantities in `expect`.
    let text = CLEAN.replace("max(front.speed)", "max(front.)");
    let items = complete(&mut client, &text, "front.)", 6);
    for q in ["speed", "tension", "acceleration"] {
        assert!(items.contains(&q.to_string()), "{q}: {items:?}");
    }
    let text = CLEAN.replace("max(front.speed) <= 4 m/s", "");
    let items = complete(&mut client, &text, "expect {\n", 9);
    assert!(
        items.contains(&"max_abs".to_string()) && items.contains(&"front".to_string()),
        "{items:?}"
    );
    // Nothing inside a comment.
    let items = complete(&mut client, CLEAN, "expect: conv", 3);
    assert!(items.is_empty(), "{items:?}");
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn follows_completes_drive_names_not_belt_places() {
    // `follows` names the master drive; offering belt places there (as it
    // once did, the field being typed as a place) would suggest an error.
    let example = include_str!("../../../examples/two-drives/head-tail.conv");
    let text = example.replace("follows      = head", "follows      = ");
    assert_ne!(text, example, "the example's `follows` line moved");
    let mut client = Client::start();
    client.open(URI, &text, 1);
    let items = complete(&mut client, &text, "follows      = ", 15);
    // The master; the drive being written (`tail`, not parsed while its
    // `follows` has no value) is not offered.
    assert_eq!(items, ["head"], "{items:?}");
    assert!(
        !items
            .iter()
            .any(|i| i.ends_with(".start") || i.ends_with(".end")),
        "{items:?}"
    );
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn definition_references_and_rename_of_lets_and_probes() {
    let mut client = Client::start();
    client.open(URI, CLEAN, 1);
    let def = client.call(
        "textDocument/definition",
        doc_at(CLEAN, "carry_mass   load", 1),
    );
    assert_eq!(def["uri"], URI);
    assert_eq!(def["range"]["start"], at(CLEAN, "carry_mass = 10 t", 0));
    let def = client.call("textDocument/definition", doc_at(CLEAN, "front.speed", 1));
    assert_eq!(def["range"]["start"], at(CLEAN, "front = carry", 0));
    let refs = client.call(
        "textDocument/references",
        json!({ "textDocument": { "uri": URI }, "position": at(CLEAN, "carry_mass = 10", 0), "context": { "includeDeclaration": true } }),
    );
    assert_eq!(refs.as_array().unwrap().len(), 2, "{refs}");
    let edit = client.call(
        "textDocument/rename",
        json!({ "textDocument": { "uri": URI }, "position": at(CLEAN, "front.speed", 0), "newName": "head_end" }),
    );
    let edits = edit["changes"][URI].as_array().unwrap();
    assert_eq!(edits.len(), 2, "{edit}");
    assert!(edits.iter().all(|e| e["newText"] == "head_end"));
    // Not a name: refused with an error, and the server keeps serving.
    let id = client.request(
        "textDocument/rename",
        json!({ "textDocument": { "uri": URI }, "position": at(CLEAN, "front.speed", 0), "newName": "2x" }),
    );
    assert!(client.response(id)["error"]["message"]
        .as_str()
        .unwrap()
        .contains("not a name"));
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn definition_of_an_imported_file_and_its_constant() {
    let dir = tempfile::tempdir().unwrap();
    let lib_path = dir.path().join("lib.conv");
    std::fs::write(&lib_path, "// shared\nlet carry_mass = 10 t\n").unwrap();
    let root_path = dir.path().join("root.conv");
    let root_text = CLEAN.replace("let carry_mass = 10 t", "use \"lib.conv\"");
    let root_uri = conv_lsp::uri::path_to_uri(&root_path);
    let lib_uri = conv_lsp::uri::path_to_uri(&std::fs::canonicalize(&lib_path).unwrap());
    let mut client = Client::start();
    client.open(&root_uri, &root_text, 1);
    let position = |needle: &str, plus| json!({ "textDocument": { "uri": root_uri }, "position": at(&root_text, needle, plus) });
    let def = client.call("textDocument/definition", position("lib.conv", 1));
    assert_eq!(def["uri"], json!(lib_uri), "{def}");
    let def = client.call("textDocument/definition", position("carry_mass   load", 1));
    assert_eq!(def["uri"], json!(lib_uri), "{def}");
    assert_eq!(
        def["range"]["start"],
        json!({ "line": 1, "character": 0 }),
        "{def}"
    );
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn document_symbols_list_drives_segments_gears_and_probes() {
    let mut client = Client::start();
    let text = CLEAN.replace(
        "start sine { target = 3.88 m/s   time = 30 s }",
        "start segmented { gear 1 { ramp = 4 s } }",
    );
    client.open(URI, &text, 1);
    let symbols = client.call(
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": URI } }),
    );
    let mut names = Vec::new();
    fn walk(v: &Value, names: &mut Vec<String>) {
        for s in v.as_array().unwrap() {
            names.push(s["name"].as_str().unwrap().to_string());
            if let Some(c) = s.get("children").filter(|c| c.is_array()) {
                walk(c, names);
            }
        }
    }
    walk(&symbols, &mut names);
    for n in [
        "drive head",
        "segment carry",
        "pulley tail",
        "gear 1",
        "front",
        "carry_mass",
    ] {
        assert!(names.contains(&n.to_string()), "{n}: {names:?}");
    }
    assert_eq!(client.shutdown(), 0);
}

/// Applies the single edit of a code action as the client would, with an
/// incremental change, and returns the new version's diagnostics.
fn apply(client: &mut Client, action: &Value, version: i64) -> Value {
    let edit = &action["edit"]["changes"][URI][0];
    client.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": URI, "version": version }, "contentChanges": [
            { "range": edit["range"], "text": edit["newText"] }
        ] }),
    );
    client.publish(URI, version)
}

fn actions_at(client: &mut Client, d: &Value) -> Vec<Value> {
    client
        .call(
            "textDocument/codeAction",
            json!({ "textDocument": { "uri": URI }, "range": d["range"], "context": { "diagnostics": [d] } }),
        )
        .as_array()
        .cloned()
        .unwrap()
}

#[test]
fn quick_fixes_apply_each_suggestion_and_the_diagnostics_clear() {
    for (bad, code, title) in [
        (
            "pulley { radus",
            "conv::schema::unknown_field",
            "replace with `radius`",
        ),
        ("mass = 500 ", "conv::units::mismatch", "add the unit `kg`"),
        (
            "rated_speed = 24.75 Hz",
            "conv::units::mismatch",
            "write the speed in `rev/s`",
        ),
        (
            "mass = carry_mas ",
            "conv::name::unknown",
            "replace with `carry_mass`",
        ),
        (
            "max_torque = 2000 Nm",
            "conv::units::unknown",
            "replace with `N*m`",
        ),
        (
            "rated_speed = 1485 rpn",
            "conv::units::unknown",
            "replace with `rpm`",
        ),
    ] {
        let good = match code {
            "conv::schema::unknown_field" => "pulley { radius",
            "conv::name::unknown" => "mass = carry_mass ",
            _ if bad.starts_with("mass") => "mass = 500 kg",
            _ if bad.starts_with("rated_speed = 24") || bad.ends_with("rpn") => {
                "rated_speed = 1485 rpm"
            }
            _ => "max_torque = 2000 N*m",
        };
        let text = CLEAN.replace(good, bad);
        assert_ne!(text, CLEAN, "{bad}");
        let mut client = Client::start();
        let params = client.open(URI, &text, 1);
        let d = diagnostics(&params)
            .into_iter()
            .find(|d| d["code"] == code)
            .unwrap_or_else(|| panic!("{code}: {params}"));
        let actions = actions_at(&mut client, &d);
        let action = actions
            .iter()
            .find(|a| a["title"] == title)
            .unwrap_or_else(|| panic!("`{title}` among {actions:?}"));
        assert_eq!(action["kind"], "quickfix");
        let params = apply(&mut client, action, 2);
        assert!(
            !codes(&params).contains(&code.to_string()),
            "{bad}: {params}"
        );
        assert!(
            diagnostics(&params).iter().all(|d| d["severity"] != 1),
            "{bad}: {params}"
        );
        assert_eq!(client.shutdown(), 0);
    }
}

#[test]
fn inlay_hints_show_defaults_and_si_values() {
    let mut client = Client::start();
    client.open(URI, CLEAN, 1);
    let hints = client.call(
        "textDocument/inlayHint",
        json!({ "textDocument": { "uri": URI }, "range": { "start": { "line": 0, "character": 0 }, "end": { "line": 99, "character": 0 } } }),
    );
    let labels: Vec<(Value, String)> = hints
        .as_array()
        .unwrap()
        .iter()
        .map(|h| {
            (
                h["position"].clone(),
                h["label"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let rpm = labels
        .iter()
        .find(|(_, l)| l.contains("155.5 rad/s"))
        .unwrap_or_else(|| panic!("{labels:?}"));
    assert_eq!(rpm.0, at(CLEAN, "1485 rpm", 8));
    assert!(
        labels
            .iter()
            .any(|(_, l)| l.contains("output_every = 10 ms")),
        "{labels:?}"
    );
    // `10000 kg` is SI already: no hint after it.
    assert!(
        !labels.iter().any(|(p, _)| *p == at(CLEAN, "10000 kg", 8)),
        "{labels:?}"
    );
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn semantic_tokens_classify_the_text() {
    let (mut client, result) =
        Client::start_with_capabilities(conv_lsp::Analysis::default(), json!({}));
    let legend: Vec<String> = result["capabilities"]["semanticTokensProvider"]["legend"]
        ["tokenTypes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_str().unwrap().to_string())
        .collect();
    client.open(URI, CLEAN, 1);
    let data: Vec<u64> = client.call(
        "textDocument/semanticTokens/full",
        json!({ "textDocument": { "uri": URI } }),
    )["data"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_u64().unwrap())
        .collect();
    assert_eq!(data.len() % 5, 0);
    // Decode into (line, column, length, type).
    let mut tokens = Vec::new();
    let (mut line, mut col) = (0, 0);
    for t in data.chunks(5) {
        if t[0] > 0 {
            line += t[0];
            col = t[1];
        } else {
            col += t[1];
        }
        tokens.push((line, col, t[2], legend[t[3] as usize].clone()));
    }
    let find = |needle: &str| {
        let p = at(CLEAN, needle, 0);
        let (l, c) = (
            p["line"].as_u64().unwrap(),
            p["character"].as_u64().unwrap(),
        );
        tokens
            .iter()
            .find(|t| t.0 == l && t.1 == c)
            .map(|t| (t.2, t.3.clone()))
            .unwrap_or_else(|| panic!("a token at `{needle}`: {tokens:?}"))
    };
    assert_eq!(find("// expect"), (32, "comment".into()));
    assert_eq!(find("let carry"), (3, "keyword".into()));
    assert_eq!(find("carry_mass = 10"), (10, "variable".into()));
    assert_eq!(find("drive head"), (5, "keyword".into()));
    assert_eq!(find("rated_speed"), (11, "property".into()));
    assert_eq!(find("1485 rpm"), (4, "number".into()));
    assert_eq!(find("rpm"), (3, "type".into()));
    assert_eq!(find("\"minimal\""), (9, "string".into()));
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn a_save_republishes_the_diagnostics() {
    let mut client = Client::start();
    client.open(URI, CLEAN, 1);
    client.notify(
        "textDocument/didSave",
        json!({ "textDocument": { "uri": URI } }),
    );
    client.publish(URI, 1);
    assert_eq!(client.shutdown(), 0);
}

#[test]
fn formatting_goes_through_the_fmt_engine() {
    let mut client = Client::start();
    let messy = "scenario \"x\"   {\n  title=\"t\"\n}\n";
    client.open(URI, messy, 1);
    let params = json!({ "textDocument": { "uri": URI }, "options": { "tabSize": 4, "insertSpaces": true } });
    let edits = client.call("textDocument/formatting", params.clone());
    let expected = conv_syntax::format_source(messy).unwrap();
    assert_ne!(expected, messy);
    let edits = edits.as_array().unwrap();
    assert_eq!(edits.len(), 1, "{edits:?}");
    assert_eq!(edits[0]["newText"], json!(expected));
    assert_eq!(
        edits[0]["range"]["start"],
        json!({ "line": 0, "character": 0 })
    );
    assert_eq!(
        edits[0]["range"]["end"],
        json!({ "line": 3, "character": 0 })
    );
    // Formatted text: nothing to change.
    client.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": URI, "version": 2 }, "contentChanges": [{ "text": expected }] }),
    );
    assert_eq!(
        client.call("textDocument/formatting", params.clone()),
        json!([])
    );
    // A text that does not parse is left alone, with a reason.
    client.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": URI, "version": 3 }, "contentChanges": [{ "text": "scenario {" }] }),
    );
    let id = client.request("textDocument/formatting", params);
    let answer = client.response(id);
    assert!(
        answer["error"]["message"]
            .as_str()
            .unwrap()
            .contains("does not parse"),
        "{answer}"
    );
    assert_eq!(client.shutdown(), 0);
}

/// A load case's `loaded` completes the belt's segments (not its pulleys),
/// and hovering the field shows its schema entry.
#[test]
fn a_load_case_completes_segment_names_and_hovers_its_field() {
    let mut client = Client::start();
    let text = format!("{CLEAN}\nload_case full {{ loaded = [] }}\n");
    client.open(URI, &text, 1);
    let items = complete(&mut client, &text, "loaded = [", 10);
    for segment in ["carry", "return"] {
        assert!(items.contains(&segment.to_string()), "{segment}: {items:?}");
    }
    assert!(!items.contains(&"tail".to_string()), "{items:?}");
    let hover = hover_text(&mut client, &text, "loaded =", 2);
    assert!(hover.contains("list of segment names"), "{hover}");
    assert!(hover.contains("the empty belt"), "{hover}");
    assert_eq!(client.shutdown(), 0);
}

/// A stop's `when` block (an event on a condition): completion offers the
/// block in the stop, then the probes and drives, then only the quantities
/// a condition can watch (the schema's lists, not the aggregates or the
/// accelerations of `expect`); hovering `when` shows its schema entry.
#[test]
fn a_stop_condition_completes_its_signals_and_hovers_its_block() {
    let mut client = Client::start();
    let text = format!("{CLEAN}\nstop coast {{\n    \n}}\n");
    client.open(URI, &text, 1);
    let items = complete(&mut client, &text, "stop coast {\n    ", 15);
    assert!(
        items.contains(&"when".to_string()) && items.contains(&"at".to_string()),
        "{items:?}"
    );
    let text = format!("{CLEAN}\nstop coast {{ when {{  }} }}\n");
    let items = complete(&mut client, &text, "when { ", 7);
    assert!(items.contains(&"front".to_string()), "{items:?}");
    assert!(!items.contains(&"max_abs".to_string()), "{items:?}");
    let text = format!("{CLEAN}\nstop coast {{ when {{ front. }} }}\n");
    let items = complete(&mut client, &text, "when { front.", 13);
    for q in ["speed", "position", "tension"] {
        assert!(items.contains(&q.to_string()), "{q}: {items:?}");
    }
    assert!(!items.contains(&"acceleration".to_string()), "{items:?}");
    let text = format!("{CLEAN}\nstop coast {{ when {{ front.speed >= 1 m/s }} }}\n");
    client.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": URI, "version": 10 }, "contentChanges": [{ "text": text }] }),
    );
    let v = hover_text(&mut client, &text, "when {", 1);
    assert!(v.contains("crosses the limit"), "{v}");
    assert_eq!(client.shutdown(), 0);
}
