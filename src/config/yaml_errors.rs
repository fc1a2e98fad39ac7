//! Parse errors in words a user can act on: the field as a path (`moving_body.com_mm[1]`), and a
//! message without the parser's internals (Rust type names, option names).
//!
//! serde-saphyr reports where it failed (line and column) and serde's message
//! (`invalid length 2, expected an array of length 3`, `data did not match any variant of
//! untagged enum ExcitationSpec`, `duplicate mapping key: name, set DuplicateKeyPolicy in
//! Options if acceptable`). [`field_at`] replays the YAML events up to that position to name the
//! field; [`reword`] turns the message into one that says what was expected.

use serde_saphyr::granit_parser::{Event, Parser};

/// What the parser knows about the node at an error position.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct NodeAt {
    /// Dotted path of the field (`geometry.joints.base_mm[2]`); empty at the document root.
    pub path: String,
    /// The scalar written there, when the node is a scalar value (not a key).
    pub scalar: Option<String>,
    /// The node is a mapping key (its path ends with it).
    pub is_key: bool,
    /// The keys of the mapping the node is in, in file order (for "choose one of").
    pub sibling_keys: Vec<String>,
}

impl NodeAt {
    /// The path of the collection that holds the node (`geometry` for `geometry.joints`).
    pub fn parent_path(&self) -> &str {
        match self.path.rfind(['.', '[']) {
            Some(i) => &self.path[..i],
            None => "",
        }
    }
}

/// Whether serde's message says that two alternatives of one enum were given (then the field
/// to name is the mapping that holds them, not the second key).
pub fn is_two_alternatives(message: &str) -> bool {
    message.contains("expected end of mapping after enum variant value")
}

enum Frame {
    Map {
        path: String,
        expecting_key: bool,
        key: Option<String>,
        keys: Vec<String>,
    },
    Seq {
        path: String,
        index: usize,
    },
}

impl Frame {
    /// Path of the node that comes next in this collection.
    fn child_path(&self, key_scalar: Option<&str>) -> (String, bool) {
        match self {
            Frame::Map {
                path,
                expecting_key,
                key,
                ..
            } => {
                let name = if *expecting_key {
                    key_scalar.unwrap_or("?")
                } else {
                    key.as_deref().unwrap_or("?")
                };
                let joined = if path.is_empty() {
                    name.to_string()
                } else {
                    format!("{path}.{name}")
                };
                (joined, *expecting_key)
            }
            Frame::Seq { path, index } => (format!("{path}[{index}]"), false),
        }
    }

    /// A child node (key, value or item) is complete.
    fn advance(&mut self, key_scalar: Option<&str>) {
        match self {
            Frame::Map {
                expecting_key,
                key,
                keys,
                ..
            } => {
                if *expecting_key {
                    let k = key_scalar.unwrap_or("?").to_string();
                    keys.push(k.clone());
                    *key = Some(k);
                }
                *expecting_key = !*expecting_key;
            }
            Frame::Seq { index, .. } => *index += 1,
        }
    }
}

/// The node that starts at `line` (1-based) and `column` (1-based, as serde-saphyr counts), or
/// else the last node that starts before it. `None` when the text cannot be replayed that far.
pub fn field_at(text: &str, line: usize, column: usize) -> Option<NodeAt> {
    let target = (line, column.saturating_sub(1));
    let mut stack: Vec<Frame> = Vec::new();
    let mut best: Option<(NodeAt, usize)> = None;
    let mut past = false;
    for item in Parser::new_from_str(text) {
        let Ok((event, span)) = item else { break };
        past = past || (span.start.line(), span.start.col()) > target;
        let scalar = match &event {
            Event::Scalar { value, .. } => Some(value.to_string()),
            _ => None,
        };
        let is_node = matches!(
            event,
            Event::Scalar { .. }
                | Event::SequenceStart { .. }
                | Event::MappingStart { .. }
                | Event::Alias { .. }
        );
        if is_node {
            let (path, is_key) = stack
                .last()
                .map(|f| f.child_path(scalar.as_deref()))
                .unwrap_or_default();
            if !past {
                // Among nodes at the same position (a mapping and its first key), the last
                // (deepest) wins.
                let node = NodeAt {
                    path: path.clone(),
                    scalar: scalar.clone().filter(|_| !is_key),
                    is_key,
                    sibling_keys: Vec::new(),
                };
                best = Some((node, stack.len()));
            }
            match event {
                Event::SequenceStart { .. } => stack.push(Frame::Seq { path, index: 0 }),
                Event::MappingStart { .. } => stack.push(Frame::Map {
                    path,
                    expecting_key: true,
                    key: None,
                    keys: Vec::new(),
                }),
                _ => {
                    if let Some(f) = stack.last_mut() {
                        f.advance(scalar.as_deref());
                    }
                }
            }
        } else if matches!(event, Event::SequenceEnd { .. } | Event::MappingEnd { .. }) {
            let closed = stack.pop();
            // The mapping that holds the node closes: its keys, those after the node too.
            if let (Some((node, depth)), Some(Frame::Map { keys, .. })) = (&mut best, &closed) {
                if past && stack.len() + 1 == *depth {
                    node.sibling_keys = keys.clone();
                    break;
                }
            }
            if let Some(f) = stack.last_mut() {
                f.advance(None);
            }
        }
        if past && best.is_none() {
            break;
        }
    }
    best.map(|(node, _)| node)
}

/// Untagged enums of the input files, by serde's name for them, and what each accepts.
const UNTAGGED: &[(&str, &str)] = &[
    (
        "ExcitationSpec",
        "expected an excitation: a number in [0, 1] or a list of [t_s, e] points",
    ),
    ("MusclesSpec", "expected `all` or a list of muscle names"),
];

/// A parser message in the user's terms: what was expected, what was found, with no Rust type
/// names or parser option names. `node` is what [`field_at`] found at the error position.
pub fn reword(message: &str, node: Option<&NodeAt>) -> String {
    let got = node
        .and_then(|n| n.scalar.as_deref())
        .map(|s| format!(", got `{}`", shorten(s)))
        .unwrap_or_default();
    if let Some(rest) = message.strip_prefix("invalid length ") {
        // "invalid length 2, expected an array of length 3"
        if let Some((n, expected)) = rest.split_once(", expected ") {
            let want = expected
                .strip_prefix("an array of length ")
                .map(|k| format!("a list of exactly {k} values"))
                .unwrap_or_else(|| plain_expected(expected));
            return format!("expected {want}, got {n}");
        }
    }
    if message.starts_with("duplicate mapping key") {
        let key = message
            .strip_prefix("duplicate mapping key: ")
            .and_then(|r| r.split(", set ").next())
            .filter(|k| !k.contains("DuplicateKeyPolicy"));
        return match key {
            Some(k) => format!("key `{k}` is given twice in the same mapping (give each key once)"),
            None => "a key is given twice in the same mapping (give each key once)".into(),
        };
    }
    if message.starts_with("non-finite float") || message.contains("not a finite number") {
        return format!("expected a finite number{got}");
    }
    if is_two_alternatives(message) {
        let keys = node.map(|n| n.sibling_keys.clone()).unwrap_or_default();
        return if keys.len() > 1 {
            format!(
                "choose one of {}: they are alternatives, give only one",
                keys.iter()
                    .map(|k| format!("`{k}`"))
                    .collect::<Vec<_>>()
                    .join(" or ")
            )
        } else {
            "choose one of the alternatives: give only one key here".into()
        };
    }
    if let Some(i) = message.find("untagged enum ") {
        let name: String = message[i + "untagged enum ".len()..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let what = UNTAGGED
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, w)| w.to_string())
            .unwrap_or_else(|| "the value has none of the accepted forms".into());
        return format!("{what}{got}");
    }
    // serde-saphyr's "invalid u64" (a whole number could not be read).
    if let Some(ty) = message.strip_prefix("invalid ") {
        if let Some(kind) = number_kind(ty.trim_end_matches('.')) {
            return format!("expected {kind}{got}");
        }
    }
    match message {
        "invalid floating point" => return format!("expected a number{got}"),
        "expected mapping start" => return format!("expected a mapping (`key: value` pairs){got}"),
        "expected sequence start" => return format!("expected a list{got}"),
        "expected string scalar" | "expected scalar" => {
            return "expected a single value, not a list or a mapping".into()
        }
        _ => {}
    }
    // serde's own "invalid type: X, expected Y" and "invalid value: X, expected Y": Rust type
    // names out.
    if let Some((found, expected)) = message
        .strip_prefix("invalid type: ")
        .or_else(|| message.strip_prefix("invalid value: "))
        .and_then(|r| r.split_once(", expected "))
    {
        return format!("expected {}, got {found}", plain_expected(expected));
    }
    message.replace("struct ", "").replace("enum ", "")
}

/// A Rust number type in words: `u64` is "a whole number >= 0".
fn number_kind(ty: &str) -> Option<&'static str> {
    match ty {
        "u8" | "u16" | "u32" | "u64" | "u128" | "usize" => Some("a whole number >= 0"),
        "i8" | "i16" | "i32" | "i64" | "i128" | "isize" => Some("a whole number"),
        "f32" | "f64" => Some("a number"),
        _ => None,
    }
}

/// serde's "expected" phrase without Rust type names.
fn plain_expected(expected: &str) -> String {
    let e = expected.trim();
    if let Some(kind) = number_kind(e) {
        return kind.into();
    }
    if e.starts_with("struct ") || e.starts_with("a map") {
        "a mapping (`key: value` pairs)".into()
    } else if e.starts_with("enum ") {
        "one of the documented keys".into()
    } else if e.starts_with("a sequence") || e.starts_with("an array") || e.starts_with("tuple") {
        "a list".into()
    } else {
        e.to_string()
    }
}

/// At most 40 characters of a scalar, for messages.
fn shorten(s: &str) -> String {
    let mut out: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        out.push_str("...");
    }
    out.escape_debug().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_through_block_and_flow_collections() {
        let text = "a:\n  b: [1, .nan, 3]\n  m:\n    - [1, 2]\n    - [3]\n";
        let n = field_at(text, 2, 13).unwrap();
        assert_eq!(n.path, "a.b[1]");
        assert_eq!(n.scalar.as_deref(), Some(".nan"));
        assert_eq!(field_at(text, 2, 3).unwrap().path, "a.b");
        assert!(field_at(text, 2, 3).unwrap().is_key);
        assert_eq!(field_at(text, 5, 7).unwrap().path, "a.m[1]");
    }

    #[test]
    fn rewords_without_internals() {
        let text = "g:\n  x: {p: 1}\n  y: {q: 2}\n";
        let node = field_at(text, 3, 3);
        assert_eq!(node.as_ref().unwrap().path, "g.y");
        let m = reword(
            "expected end of mapping after enum variant value",
            node.as_ref(),
        );
        assert_eq!(
            m,
            "choose one of `x` or `y`: they are alternatives, give only one"
        );
        let m = reword(
            "duplicate mapping key: name, set DuplicateKeyPolicy in Options if acceptable",
            None,
        );
        assert!(
            !m.contains("DuplicateKeyPolicy") && m.contains("`name`"),
            "{m}"
        );
        let m = reword(
            "data did not match any variant of untagged enum ExcitationSpec",
            None,
        );
        assert!(
            !m.contains("ExcitationSpec") && m.contains("[t_s, e]"),
            "{m}"
        );
        assert_eq!(
            reword("invalid length 2, expected an array of length 3", None),
            "expected a list of exactly 3 values, got 2"
        );
        assert_eq!(reword("invalid u64", None), "expected a whole number >= 0");
        assert_eq!(
            reword("invalid value: integer `-1`, expected usize", None),
            "expected a whole number >= 0, got integer `-1`"
        );
    }
}
