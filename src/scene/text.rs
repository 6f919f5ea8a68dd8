//! Text that comes from the user, made safe to show and to use: long text cut short, parser
//! errors quoted around their place, scene names that can name a file.

/// The longest excerpt of a scene file line that an error message quotes.
pub(super) const QUOTED_LINE_CHARS: usize = 80;

/// `text` cut to at most `max` characters, with "…" where it was cut.
pub fn clipped(text: &str, max: usize) -> String {
    match text.char_indices().nth(max) {
        Some((cut, _)) => format!("{}…", &text[..cut]),
        None => text.to_string(),
    }
}

/// A TOML error in the parser's own layout (position, the line with a caret under the place,
/// the problem), with the quoted line cut to a window around the place: a line of a hundred
/// megabytes is not echoed back whole.
pub(super) fn parse_error_message(text: &str, error: &toml::de::Error) -> String {
    let Some(span) = error.span() else {
        return error.message().to_string();
    };
    let mut start = span.start.min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let line_number = text[..line_start].matches('\n').count() + 1;
    let column = text[line_start..start].chars().count() + 1;
    let line = &text[line_start..line_end];
    // A window of the line that holds the column, with the caret under it.
    let skip = (column - 1).saturating_sub(QUOTED_LINE_CHARS / 2);
    let window: String = line.chars().skip(skip).take(QUOTED_LINE_CHARS).collect();
    let cut_before = if skip > 0 { "…" } else { "" };
    let cut_after = if line.chars().count() > skip + QUOTED_LINE_CHARS {
        "…"
    } else {
        ""
    };
    let caret_at = column - 1 - skip + cut_before.chars().count();
    let gutter = " ".repeat(line_number.to_string().len());
    format!(
        "TOML parse error at line {line_number}, column {column}\n{gutter} |\n{line_number} | {cut_before}{window}{cut_after}\n{gutter} | {}^\n{}",
        " ".repeat(caret_at),
        clipped(error.message().trim_end(), 4 * QUOTED_LINE_CHARS)
    )
}

/// Whether `name` can name the default recording `<name>.rrd` in the working folder: one plain
/// file name of letters, digits, `-`, `_`, `.` and `+`, not starting with a dot.
pub fn is_safe_name(name: &str) -> bool {
    !name.is_empty()
        && name.chars().count() <= 100
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | '.' | '+'))
}

/// A file stem made safe as a scene name: every other character becomes `-`.
pub(super) fn safe_name_from(stem: &str) -> String {
    let name: String = clipped(stem, 100)
        .trim_end_matches('…')
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || matches!(c, '-' | '_' | '.' | '+') {
                c
            } else {
                '-'
            }
        })
        .collect();
    let name = name.trim_start_matches('.');
    if name.is_empty() {
        "scene".to_string()
    } else {
        name.to_string()
    }
}
