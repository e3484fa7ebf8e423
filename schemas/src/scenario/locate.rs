//! Finds where a key path is written in the scenario text, so that a value which parses but
//! cannot be right is reported at its line and column.

use toml::de::{DeTable, DeValue};

/// 1-based (line, column) of the value at `key` (dotted; numeric segments index arrays),
/// or of the deepest enclosing entry that is written out; `None` if nothing of it is.
pub(super) fn line_column(text: &str, key: &str) -> Option<(usize, usize)> {
    let root = DeTable::parse(text).ok()?;
    let mut span = None;
    let mut table = Some(root.get_ref());
    let mut array: Option<&[toml::Spanned<DeValue<'_>>]> = None;
    for segment in key.split('.') {
        let value = if let Some(t) = table.take() {
            t.iter()
                .find(|(k, _)| k.get_ref().as_ref() == segment)
                .map(|(_, v)| v)
        } else if let Some(a) = array.take() {
            segment.parse::<usize>().ok().and_then(|i| a.get(i))
        } else {
            None
        };
        let Some(value) = value else { break };
        span = Some(value.span().start);
        match value.get_ref() {
            DeValue::Table(t) => table = Some(t),
            DeValue::Array(a) => array = Some(a),
            _ => {}
        }
    }
    span.map(|offset| {
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
        (line, column)
    })
}
