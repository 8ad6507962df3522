//! Diagnostics: located messages with labels and a hint, and their rustc-style plain rendering.
//!
//! The front end never stops at the first problem it can recover from: parsing stops at the
//! first syntax error, but checking reports every inconsistency it finds. Rendering is plain
//! text (no colour) so it can be snapshot-tested; [`Diagnostics`] also implements
//! [`miette::Diagnostic`] for embedders that prefer miette's reporters.

use std::fmt;
use std::ops::Range;

/// A secondary location with a short message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Label {
    pub span: Range<usize>,
    pub message: String,
}

/// One problem in a source text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// Byte range of the primary location.
    pub span: Range<usize>,
    /// What is wrong, lowercase, no trailing period.
    pub message: String,
    /// Short text under the caret of the primary span.
    pub primary_label: Option<String>,
    /// Further locations that explain the problem.
    pub labels: Vec<Label>,
    /// How to fix it.
    pub hint: Option<String>,
}

impl Diagnostic {
    pub fn new(span: Range<usize>, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            span,
            message: message.into(),
            primary_label: None,
            labels: Vec::new(),
            hint: None,
        }
    }

    /// Text under the primary caret.
    pub fn with_label(mut self, text: impl Into<String>) -> Diagnostic {
        self.primary_label = Some(text.into());
        self
    }

    /// A secondary location.
    pub fn with_secondary(mut self, span: Range<usize>, text: impl Into<String>) -> Diagnostic {
        self.labels.push(Label {
            span,
            message: text.into(),
        });
        self
    }

    pub fn with_hint(mut self, hint: impl Into<String>) -> Diagnostic {
        self.hint = Some(hint.into());
        self
    }

    pub fn maybe_hint(mut self, hint: Option<String>) -> Diagnostic {
        if hint.is_some() {
            self.hint = hint;
        }
        self
    }
}

/// Every diagnostic found in one source text, in source order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Diagnostics {
    list: Vec<Diagnostic>,
}

impl Diagnostics {
    pub fn new(mut list: Vec<Diagnostic>) -> Diagnostics {
        list.sort_by(|a, b| {
            (a.span.start, a.span.end, &a.message).cmp(&(b.span.start, b.span.end, &b.message))
        });
        list.dedup_by(|a, b| a.span == b.span && a.message == b.message);
        Diagnostics { list }
    }

    pub fn single(d: Diagnostic) -> Diagnostics {
        Diagnostics { list: vec![d] }
    }

    pub fn iter(&self) -> impl Iterator<Item = &Diagnostic> {
        self.list.iter()
    }

    pub fn as_slice(&self) -> &[Diagnostic] {
        &self.list
    }

    pub fn len(&self) -> usize {
        self.list.len()
    }

    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Rustc-style text for every diagnostic: `error: message`, `--> file:line:col`, the source
    /// line with a caret under the span, labels, and the hint. Plain, no colour.
    pub fn render(&self, file_name: &str, source: &str) -> String {
        let index = LineIndex::new(source);
        let mut out = String::new();
        for d in &self.list {
            render_one(&mut out, d, file_name, source, &index);
        }
        let n = self.list.len();
        out.push_str(&format!(
            "error: {} diagnostic{} in {}\n",
            n,
            if n == 1 { "" } else { "s" },
            file_name
        ));
        out
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.list.as_slice() {
            [] => write!(f, "no diagnostics"),
            [one] => write!(f, "{}", one.message),
            [first, rest @ ..] => write!(f, "{} (and {} more)", first.message, rest.len()),
        }
    }
}

impl std::error::Error for Diagnostics {}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Diagnostic {}

impl miette::Diagnostic for Diagnostic {
    fn help<'a>(&'a self) -> Option<Box<dyn fmt::Display + 'a>> {
        self.hint
            .as_ref()
            .map(|h| Box::new(h.clone()) as Box<dyn fmt::Display>)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        let primary = miette::LabeledSpan::new_primary_with_span(
            self.primary_label.clone(),
            self.span.clone(),
        );
        let rest = self
            .labels
            .iter()
            .map(|l| miette::LabeledSpan::new_with_span(Some(l.message.clone()), l.span.clone()));
        Some(Box::new(std::iter::once(primary).chain(rest)))
    }
}

impl miette::Diagnostic for Diagnostics {
    fn related<'a>(&'a self) -> Option<Box<dyn Iterator<Item = &'a dyn miette::Diagnostic> + 'a>> {
        Some(Box::new(
            self.list.iter().map(|d| d as &dyn miette::Diagnostic),
        ))
    }
}

/// Byte offset → (line, column) lookups.
struct LineIndex {
    starts: Vec<usize>,
}

impl LineIndex {
    fn new(source: &str) -> LineIndex {
        let mut starts = vec![0];
        for (i, b) in source.bytes().enumerate() {
            if b == b'\n' {
                starts.push(i + 1);
            }
        }
        LineIndex { starts }
    }

    /// 0-based line of a byte offset.
    fn line(&self, offset: usize) -> usize {
        match self.starts.binary_search(&offset) {
            Ok(i) => i,
            Err(i) => i - 1,
        }
    }
}

fn clamp_to_char(source: &str, mut offset: usize) -> usize {
    offset = offset.min(source.len());
    while !source.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

/// Where the text of a line starts: its first byte, after a leading byte-order mark on the
/// first line (the mark is not text: no column counts it and no snippet shows it).
fn line_start(source: &str, index: &LineIndex, line: usize) -> usize {
    if line == 0 && source.starts_with('\u{feff}') {
        '\u{feff}'.len_utf8()
    } else {
        index.starts[line]
    }
}

/// The text of a line without its newline (or the first line's byte-order mark).
fn line_text<'a>(source: &'a str, index: &LineIndex, line: usize) -> &'a str {
    let start = line_start(source, index, line);
    let end = index
        .starts
        .get(line + 1)
        .map(|&s| s - 1)
        .unwrap_or(source.len());
    source[start..end].trim_end_matches('\r')
}

/// A source line as shown: tabs as four spaces, other control characters as U+FFFD (one
/// column each, so carets stay aligned).
fn shown_line(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '\t' => "    ".to_string(),
            c if c.is_control() => '\u{FFFD}'.to_string(),
            c => c.to_string(),
        })
        .collect()
}

/// Display width of `text` (tabs are 4 columns, every other char 1).
fn width(text: &str) -> usize {
    text.chars().map(|c| if c == '\t' { 4 } else { 1 }).sum()
}

/// Source lines wider than this are shown as a window of this many columns.
const MAX_SHOWN_WIDTH: usize = 200;
/// How many columns of a long line are shown before its first marker.
const WINDOW_LEAD: usize = 40;

/// A span's start and end as shown: on a character boundary, and not inside the first line's
/// byte-order mark.
fn shown_span(source: &str, index: &LineIndex, span: &Range<usize>) -> (usize, usize) {
    let start = clamp_to_char(source, span.start).max(line_start(source, index, 0));
    let end = clamp_to_char(source, span.end.max(start)).max(start);
    (start, end)
}

fn render_one(out: &mut String, d: &Diagnostic, file: &str, source: &str, index: &LineIndex) {
    let (start, end) = shown_span(source, index, &d.span);
    let line = index.line(start);
    let text = line_text(source, index, line);
    let col = source[line_start(source, index, line)..start]
        .chars()
        .count()
        + 1;
    let gutter = (line + 1).to_string().len().max(
        d.labels
            .iter()
            .map(|l| {
                (index.line(shown_span(source, index, &l.span).0) + 1)
                    .to_string()
                    .len()
            })
            .max()
            .unwrap_or(0),
    );
    let pad = " ".repeat(gutter);
    out.push_str(&format!("error: {}\n", d.message));
    out.push_str(&format!("{pad}--> {file}:{}:{col}\n", line + 1));
    out.push_str(&format!("{pad} |\n"));
    let mut snippets: Vec<(usize, usize, usize, char, Option<&str>)> =
        vec![(line, start, end, '^', d.primary_label.as_deref())];
    for l in &d.labels {
        let (s, e) = shown_span(source, index, &l.span);
        snippets.push((index.line(s), s, e, '-', Some(l.message.as_str())));
    }
    // In source order, as rustc shows them: a label on an earlier line than the error (the
    // first definition of a duplicate, the previous breakpoint) comes above it. The sort is
    // stable, so on one line the primary marker stays first.
    snippets.sort_by_key(|&(ln, ..)| ln);
    // A line too long to read is shown as a window that starts a little before its first
    // marker: (first shown column, whether columns are cut off on the left, on the right).
    let window = |ln: usize| -> (usize, bool, bool) {
        let t = line_text(source, index, ln);
        let total = width(t);
        if total <= MAX_SHOWN_WIDTH {
            return (0, false, false);
        }
        let ls = line_start(source, index, ln);
        let first = snippets
            .iter()
            .filter(|sn| sn.0 == ln)
            .map(|sn| width(&source[ls..sn.1.max(ls)]))
            .min()
            .unwrap_or(0);
        let from = first
            .saturating_sub(WINDOW_LEAD)
            .min(total - MAX_SHOWN_WIDTH);
        (from, from > 0, from + MAX_SHOWN_WIDTH < total)
    };
    for (i, &(ln, s, e, mark, label)) in snippets.iter().enumerate() {
        let (from, cut_left, cut_right) = window(ln);
        let previous = i.checked_sub(1).map(|p| snippets[p].0);
        if previous == Some(ln) {
            // Same line as the previous snippet: only the marker line.
        } else {
            // Lines apart are separated by `...`; the next line follows directly.
            if previous.is_some_and(|p| ln > p + 1) {
                out.push_str("...\n");
            }
            let t = line_text(source, index, ln);
            let shown: String = shown_line(t)
                .chars()
                .skip(from)
                .take(if cut_left || cut_right {
                    MAX_SHOWN_WIDTH
                } else {
                    usize::MAX
                })
                .collect();
            out.push_str(&format!(
                "{:>gutter$} | {}{shown}{}\n",
                ln + 1,
                if cut_left { "…" } else { "" },
                if cut_right { "…" } else { "" }
            ));
        }
        let ls = line_start(source, index, ln);
        let t = line_text(source, index, ln);
        let before = width(&source[ls..s.max(ls)]);
        let line_end = ls + t.len();
        let until = e.min(line_end).max(s);
        let n = width(&source[s..until]).max(1);
        // Clipped to the shown window (the ellipsis on the left takes one column).
        let (before, n) = if cut_left || cut_right {
            let last = from + MAX_SHOWN_WIDTH;
            let lo = before.clamp(from, last);
            let hi = (before + n).clamp(from, last);
            (lo - from + usize::from(cut_left), (hi - lo).max(1))
        } else {
            (before, n)
        };
        let mut marker = format!(
            "{pad} | {}{}",
            " ".repeat(before),
            mark.to_string().repeat(n)
        );
        if let Some(label) = label {
            marker.push(' ');
            marker.push_str(label);
        }
        out.push_str(marker.trim_end());
        out.push('\n');
    }
    let _ = text;
    if let Some(hint) = &d.hint {
        out.push_str(&format!("{pad} |\n"));
        out.push_str(&format!("{pad} = help: {hint}\n"));
    }
    out.push('\n');
}

/// The closest candidate to `name` by edit distance, if it is close enough to be a typo
/// (at most a third of the longer name's characters, at least one), as a hint.
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    nearest(name, candidates).map(|c| format!("did you mean `{c}`?"))
}

/// The closest candidate to `name` by edit distance, if it is close enough to be a typo and
/// no other candidate is as close: `NM` is one edit from `NB`, `NS` and `PM`, and a guess
/// between them would mislead, so then there is none.
pub fn nearest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let mut best: Option<(usize, &str)> = None;
    let mut tied = false;
    for c in candidates {
        let d = edit_distance(&name.to_lowercase(), &c.to_lowercase());
        let limit = (name.chars().count().max(c.chars().count()) / 3).max(1);
        if d > limit {
            continue;
        }
        match best {
            Some((bd, bc)) if d == bd && c != bc => tied = true,
            Some((bd, _)) if d >= bd => {}
            _ => {
                best = Some((d, c));
                tied = false;
            }
        }
    }
    best.filter(|_| !tied).map(|(_, c)| c)
}

/// [`did_you_mean`], or where no one candidate is near enough, `the {what} are a, b, c` (in
/// the order given): a short list beats silence when a name is one edit from several.
pub fn did_you_mean_or_list<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str> + Clone,
    what: &str,
) -> String {
    did_you_mean(name, candidates.clone()).unwrap_or_else(|| {
        let names: Vec<String> = candidates.into_iter().map(|c| format!("`{c}`")).collect();
        format!("the {what} are {}", names.join(", "))
    })
}

/// Levenshtein distance with adjacent transpositions counted as one edit.
fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut prev2 = vec![0usize; b.len() + 1];
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0usize; b.len() + 1];
    for i in 1..=a.len() {
        cur[0] = i;
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            cur[j] = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                cur[j] = cur[j].min(prev2[j - 2] + 1);
            }
        }
        std::mem::swap(&mut prev2, &mut prev);
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_typos() {
        assert_eq!(edit_distance("yaw_rate", "yaw_rate"), 0);
        assert_eq!(edit_distance("yaw_rat", "yaw_rate"), 1);
        assert_eq!(edit_distance("yaw_rtae", "yaw_rate"), 1);
        assert_eq!(
            did_you_mean("yawrate", ["vx", "yaw_rate"]).as_deref(),
            Some("did you mean `yaw_rate`?")
        );
        assert_eq!(did_you_mean("banana", ["vx", "yaw_rate"]), None);
    }

    #[test]
    fn a_byte_order_mark_is_not_a_column() {
        let plain = "strategy 9x \"y\"\n";
        let marked = format!("\u{feff}{plain}");
        let at = |source: &str| {
            let start = source.find("9x").unwrap();
            Diagnostics::single(Diagnostic::new(start..start + 2, "bad name").with_label("here"))
                .render("f.yaw", source)
        };
        let shown = at(&marked);
        assert_eq!(shown, at(plain));
        assert!(shown.contains("--> f.yaw:1:10\n"), "{shown}");
        assert!(shown.contains("1 | strategy 9x"), "{shown}");
        assert!(shown.contains("  |          ^^ here"), "{shown}");
        assert!(!shown.contains('\u{feff}'), "{shown}");
        // A span that starts inside the mark is shown at the first column.
        let inside =
            Diagnostics::single(Diagnostic::new(1..4, "at the start")).render("f.yaw", &marked);
        assert!(inside.contains("--> f.yaw:1:1\n"), "{inside}");
        assert!(!inside.contains('\u{feff}'), "{inside}");
    }
}
