//! `convc explain CODE`: the entry of docs/diagnostics.md for a code. The
//! catalogue is compiled in, so the binary explains itself without the docs.

pub const CATALOG: &str = include_str!("../../../docs/diagnostics.md");

/// The codes of a run rather than of a text: they have catalogue entries
/// but no fixture, since a scenario that passes `convc check` reaches them
/// only through the solver. The registry is conv-sim's.
pub const RUN_CODES: &[&str] = conv_sim::codes::ALL;

/// The section of the catalogue headed by `code`, if any.
pub fn explain(code: &str) -> Option<String> {
    let heading = format!("## `{code}`");
    let start = CATALOG.find(&heading)?;
    let rest = &CATALOG[start..];
    let end = rest[heading.len()..]
        .find("\n## ")
        .map_or(rest.len(), |i| i + heading.len());
    Some(rest[..end].trim_end().to_string())
}

/// Every code the catalogue documents, in order.
pub fn codes() -> Vec<&'static str> {
    CATALOG
        .lines()
        .filter_map(|l| l.strip_prefix("## `").and_then(|r| r.strip_suffix('`')))
        .collect()
}
