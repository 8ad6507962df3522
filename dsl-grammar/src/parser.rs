//! Text → [`ast::File`]: a bracket-depth pre-scan, the pest grammar, and the tree builder.
//!
//! pest types never leave this module. Two guards keep hostile input from overflowing the
//! stack: the pre-scan rejects bracket nesting deeper than [`MAX_NESTING`] before pest runs (the
//! grammar recurses only through brackets), and the builder rejects expressions whose tree would
//! be deeper than [`MAX_EXPR_DEPTH`] (long operator chains are repetitions in the grammar but
//! nested nodes in the tree, which every later pass walks recursively).

use pest::iterators::Pair;
use pest::Parser as _;

use crate::ast::*;
use crate::diagnostics::{Diagnostic, Diagnostics};

#[derive(pest_derive::Parser)]
#[grammar = "yawc.pest"]
struct YawParser;

/// Deepest nesting of `(`, `[` and `{` accepted.
pub const MAX_NESTING: usize = 32;
/// Deepest expression tree accepted (operators in one chain count one level each).
pub const MAX_EXPR_DEPTH: usize = 100;
/// Most operands in one flat chain of operators (far beyond any depth it could pass with).
const MAX_CHAIN: usize = 100_000;

/// Parse a whole file; the first syntax error stops parsing.
pub fn parse(source: &str) -> Result<File, Diagnostics> {
    prescan(source).map_err(Diagnostics::single)?;
    let compact = Compact::new(source);
    let mut pairs = YawParser::parse(Rule::file, &compact.text)
        .map_err(|e| syntax_error(source, &compact, e))?;
    let file = pairs.next().expect("the file rule always yields one pair");
    let mut b = Builder {
        errors: Vec::new(),
        map: &compact,
    };
    let ast = b.file(file);
    if b.errors.is_empty() {
        Ok(ast)
    } else {
        Err(Diagnostics::new(b.errors))
    }
}

/// The text pest parses: the source without comments, every run of whitespace and comments
/// collapsed to one character (a newline if the run had one, so "on the same line" keeps its
/// meaning), strings kept verbatim. Pest then spends its time on tokens, not on the alignment
/// and comments of a well-formatted file; spans are mapped back with [`Compact::source_offset`].
struct Compact {
    text: String,
    /// `(compact offset, source offset)` at the start of each piece, increasing; the pieces
    /// between are copied verbatim, so offsets inside them map linearly.
    pieces: Vec<(usize, usize)>,
    source_len: usize,
}

impl Compact {
    fn new(source: &str) -> Compact {
        let b = source.as_bytes();
        let mut text = String::with_capacity(source.len());
        // A leading byte-order mark (some editors on Windows write one) is not part of the
        // text: pest starts after it, and spans still count it.
        let start = if source.starts_with('\u{feff}') {
            '\u{feff}'.len_utf8()
        } else {
            0
        };
        let mut pieces = vec![(0, start)];
        let mut i = start;
        let mut verbatim_from = start;
        while i < b.len() {
            match b[i] {
                b' ' | b'\t' | b'\r' | b'\n' | b'#' => {
                    text.push_str(&source[verbatim_from..i]);
                    let run_start = i;
                    let mut newline = false;
                    while i < b.len() {
                        match b[i] {
                            b' ' | b'\t' | b'\r' => i += 1,
                            b'\n' => {
                                newline = true;
                                i += 1;
                            }
                            b'#' => {
                                while i < b.len() && b[i] != b'\n' {
                                    i += 1;
                                }
                            }
                            _ => break,
                        }
                    }
                    pieces.push((text.len(), run_start));
                    text.push(if newline { '\n' } else { ' ' });
                    pieces.push((text.len(), i));
                    verbatim_from = i;
                }
                b'"' => {
                    i += 1;
                    while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                        if b[i] == b'\\' && i + 1 < b.len() && b[i + 1] != b'\n' {
                            i += 1;
                        }
                        i += 1;
                    }
                    if i < b.len() && b[i] == b'"' {
                        i += 1;
                    }
                }
                _ => i += 1,
            }
        }
        text.push_str(&source[verbatim_from..]);
        Compact {
            text,
            pieces,
            source_len: source.len(),
        }
    }

    /// The source offset of a compact offset (a start: the first byte of what is there).
    fn source_offset(&self, at: usize) -> usize {
        let k = self.pieces.partition_point(|p| p.0 <= at) - 1;
        let (c, s) = self.pieces[k];
        (s + (at - c)).min(self.source_len)
    }

    /// The source offset of a compact end offset (one past the last byte of a token).
    fn source_end(&self, end: usize) -> usize {
        if end == 0 {
            return 0;
        }
        self.source_offset(end - 1) + 1
    }
}

/// Reject bracket nesting deeper than [`MAX_NESTING`], skipping strings and comments.
fn prescan(source: &str) -> Result<(), Diagnostic> {
    let bytes = source.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    let mut opened: Vec<usize> = Vec::new();
    while i < bytes.len() {
        match bytes[i] {
            b'#' => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' && bytes[i] != b'\n' {
                    if bytes[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
            }
            b'(' | b'[' | b'{' => {
                depth += 1;
                if opened.len() < MAX_NESTING + 1 {
                    opened.push(i);
                }
                if depth > MAX_NESTING {
                    return Err(Diagnostic::new(i..i + 1, "brackets nested too deeply")
                        .with_label(format!("more than {MAX_NESTING} levels deep here"))
                        .with_secondary(opened[0]..opened[0] + 1, "outermost bracket")
                        .with_hint(format!(
                            "nest `(`, `[` and `{{` at most {MAX_NESTING} deep; name parts of the expression with `let`"
                        )));
                }
            }
            b')' | b']' | b'}' => {
                depth = depth.saturating_sub(1);
                opened.truncate(depth.min(MAX_NESTING + 1));
            }
            _ => {}
        }
        i += 1;
    }
    Ok(())
}

fn syntax_error(source: &str, map: &Compact, e: pest::error::Error<Rule>) -> Diagnostics {
    use pest::error::{ErrorVariant, InputLocation};
    let pos = match e.location {
        InputLocation::Pos(p) => p,
        InputLocation::Span((s, _)) => s,
    };
    let pos = map.source_offset(pos).min(source.len());
    let found = token_at(source, pos);
    let end = pos + found.len().max(if pos < source.len() { 1 } else { 0 });
    let end = end.min(source.len());
    let mut end = end;
    while !source.is_char_boundary(end) {
        end += 1;
    }
    let expected = match &e.variant {
        ErrorVariant::ParsingError { positives, .. } => {
            let mut names: Vec<&'static str> =
                positives.iter().filter_map(|r| describe(*r)).collect();
            names.sort_unstable();
            names.dedup();
            names
        }
        ErrorVariant::CustomError { .. } => Vec::new(),
    };
    let found_text = if found.is_empty() {
        "end of file".to_string()
    } else if found.chars().any(|c| c.is_control()) {
        format!("`{}`", found.escape_default())
    } else {
        format!("`{found}`")
    };
    let message = if expected.is_empty() {
        format!("syntax error: unexpected {found_text}")
    } else {
        format!(
            "syntax error: expected {}, found {found_text}",
            join_or(&expected)
        )
    };
    if expected.contains(&"a quoted string") && unterminated_string(source, pos) {
        return Diagnostics::single(
            Diagnostic::new(pos..pos + 1, "unterminated string")
                .with_label("this string is not closed on its line")
                .with_hint("strings end on the same line: add the closing `\"`"),
        );
    }
    let hint = syntax_hint(source, pos, &found, &expected);
    Diagnostics::single(
        Diagnostic::new(pos..end, message)
            .with_label("not expected here")
            .maybe_hint(hint),
    )
}

/// Whether a `"` at `pos` opens a string that its line does not close (a `\"` inside does
/// not close it).
fn unterminated_string(source: &str, pos: usize) -> bool {
    let Some(rest) = source[pos..].strip_prefix('"') else {
        return false;
    };
    let mut chars = rest.chars();
    while let Some(c) = chars.next() {
        match c {
            '"' => return false,
            '\n' => return true,
            // An escape takes the next character with it (the guard consumes it).
            '\\' if chars.next().is_none_or(|c| c == '\n') => return true,
            _ => {}
        }
    }
    true
}

/// The words that open a top-level item.
const TOP_LEVEL: &[&str] = &[
    "vehicle",
    "reference",
    "estimate",
    "schedule",
    "fuzzy_pid",
    "fuzzy",
    "pid",
    "allocate",
    "let",
];

/// The language's other keywords.
const KEYWORDS: &[&str] = &[
    "strategy",
    "input",
    "output",
    "terms",
    "and",
    "implication",
    "aggregation",
    "defuzzifier",
    "rules",
    "if",
    "then",
    "is",
    "over",
    "universe",
];

fn is_reserved_word(word: &str) -> bool {
    TOP_LEVEL.contains(&word) || KEYWORDS.contains(&word)
}

fn syntax_hint(source: &str, pos: usize, found: &str, expected: &[&str]) -> Option<String> {
    let before_is_blank = source[..pos]
        .trim_start_matches('\u{feff}')
        .lines()
        .all(|line| line.trim().is_empty() || line.trim_start().starts_with('#'));
    if before_is_blank && found != "strategy" {
        return Some("a strategy file starts with `strategy NAME \"description\"`".into());
    }
    if is_reserved_word(found) && expected.contains(&"a name") {
        return Some(format!(
            "`{found}` is a keyword and can't be used as a name"
        ));
    }
    if found
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic())
        && expected.contains(&"a unit")
    {
        return Some(
            "units are kg, m, km, cm, mm, s, ms, h, rad, mrad, deg, rpm, Hz, N, kN, W, kW, J, kJ, combined without spaces like `N*m` or `kN/rad`".into(),
        );
    }
    if found.is_empty() && open_brackets(source) > 0 {
        return Some("the file ends inside a block or bracket: is a `}` or `)` missing?".into());
    }
    // `if e is not N`: `not` was taken for the term, and `N` is left over (on the same line,
    // outside a comment).
    let line_before = &source[source[..pos].rfind('\n').map_or(0, |n| n + 1)..pos];
    if !line_before.contains('#') && line_before.trim_end().ends_with(" is not") {
        return Some(
            "there is no `not`: give the input a term for the complement and name that (the \
             complement of `shoulder_left(a, b)` is `shoulder_right(a, b)`; of \
             `triangle(a, b, c)`, two rules, on `shoulder_left(a, b)` and `shoulder_right(b, c)`)"
                .into(),
        );
    }
    if found == "," {
        if let Some(hint) = decimal_comma_hint(source, pos) {
            return Some(hint);
        }
    }
    if found == "(" && expected.contains(&"an operator") {
        if let Some(hint) = spaced_call_hint(source, pos) {
            return Some(hint);
        }
    }
    if let Some(hint) = greek_name_hint(source, pos) {
        return Some(hint);
    }
    if let Some(hint) = multiplication_sign_hint(source, pos, found) {
        return Some(hint);
    }
    if found.starts_with(';') && in_schedule(source, pos) {
        return Some("schedule entries are separated by `,`, not `;`".into());
    }
    if let Some(hint) = unclosed_hint(source, pos, found) {
        return Some(hint);
    }
    // A misspelt keyword or setting: the nearest of the words expected here.
    let words = expected
        .iter()
        .filter_map(|e| e.strip_prefix('`')?.strip_suffix('`'))
        .filter(|w| w.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
    if found
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic())
    {
        if let Some(hint) = crate::diagnostics::did_you_mean(found, words) {
            return Some(hint);
        }
    }
    if expected.contains(&"an operator") && found.starts_with(|c: char| c.is_ascii_digit()) {
        return Some(two_values_hint(source, pos, found));
    }
    None
}

/// The vehicle parameters that take a block, with the block's keys.
const BLOCK_KEYS: &[(&str, &str)] = &[
    ("cornering_stiffness", "front ...; rear ..."),
    ("motor", "peak_torque ...; peak_power ...; max_speed ..."),
];

/// A number where an operator or the end of a statement belongs: what the two values in a row
/// are depends on where they are.
fn two_values_hint(source: &str, pos: usize, found: &str) -> String {
    if in_schedule(source, pos) {
        return "two values in a row: separate schedule entries with `,`".into();
    }
    // The words that start the statement (`cornering_stiffness front`, `xi`, `limit yaw_rate`).
    let statement_start = source[..pos].rfind(['\n', ';', '{']).map_or(0, |n| n + 1);
    let words: Vec<&str> = source[statement_start..pos]
        .split_whitespace()
        .take_while(|w| {
            w.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
                && w.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        })
        .collect();
    if let Some((key, keys)) = words
        .first()
        .and_then(|first| BLOCK_KEYS.iter().find(|(k, _)| k == first))
    {
        return format!("`{key}` takes a block: `{key} {{ {keys} }}`");
    }
    // `xi 0.01 1/N^2`: a unit that starts with a number.
    let after = &source[pos + found.len()..];
    let unit_hint = after
        .strip_prefix('/')
        .filter(|_| found == "1")
        .map(|unit| {
            let unit: String = unit
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || "_*/^-()".contains(*c))
                .collect();
            let negated = match unit.split_once('^') {
                None if unit.chars().all(|c| c.is_ascii_alphabetic()) => Some(format!("{unit}^-1")),
                Some((name, power))
                    if name.chars().all(|c| c.is_ascii_alphabetic())
                        && !power.is_empty()
                        && power.chars().all(|c| c.is_ascii_digit()) =>
                {
                    Some(format!("{name}^-{power}"))
                }
                _ => None,
            };
            match negated {
                Some(n) => format!("; a unit starts with a unit's name: `1/{unit}` is `{n}`"),
                None => "; a unit starts with a unit's name, e.g. `s^-1` for 1/s".to_string(),
            }
        });
    let unit_hint = unit_hint.unwrap_or_default();
    if words.is_empty() || words.len() == 1 && is_reserved_word(words[0]) {
        format!(
            "two values in a row: is an operator missing between them, or a newline or `;` before the second?{unit_hint}"
        )
    } else {
        format!(
            "two values in a row: `{}` takes one value{unit_hint}",
            words.join(" ")
        )
    }
}

/// Greek letters of the formulas (the paper's, and the IR's documentation) and the names the
/// language spells them with; `γ` is the yaw rate there.
const GREEK: &[(char, &str)] = &[
    ('μ', "mu"),
    ('µ', "mu"), // the micro sign, which keyboards give for μ
    ('β', "beta"),
    ('γ', "yaw_rate"),
    ('δ', "delta"),
    ('ω', "omega"),
    ('α', "alpha"),
    ('π', "pi"),
];

/// A name written with a Greek letter (`μ`, `β̇`, `γ_des`, `ω.fl`): the hint gives the
/// language's spelling when that is a signal or a constant.
fn greek_name_hint(source: &str, pos: usize) -> Option<String> {
    let word: Vec<char> = source[pos..]
        .chars()
        .take_while(|&c| c.is_alphanumeric() || c == '_' || c == '.' || c == '\u{307}')
        .take(40)
        .collect();
    if !word.iter().any(|c| GREEK.iter().any(|g| g.0 == *c)) {
        return None;
    }
    // Spelt as is, and with a `_` after a letter that runs into the next (`δf` → `delta_f`).
    let spell = |joined: bool| -> String {
        let mut out = String::new();
        for (i, &c) in word.iter().enumerate() {
            if c == '\u{307}' {
                out.push_str("_dot");
            } else if let Some(&(_, name)) = GREEK.iter().find(|g| g.0 == c) {
                out.push_str(name);
                if joined && word.get(i + 1).is_some_and(char::is_ascii_alphanumeric) {
                    out.push('_');
                }
            } else {
                out.push(c);
            }
        }
        out
    };
    let known = |name: &str| {
        let per_wheel = name.split_once('.').is_some_and(|(signal, wheel)| {
            ["fz", "mu", "omega", "alpha"].contains(&signal)
                && crate::ir::Wheel::ALL.iter().any(|w| w.name() == wheel)
        });
        per_wheel
            || ["g", "pi"].contains(&name)
            || crate::ir::Signal::ALL.iter().any(|s| s.name() == name)
    };
    [spell(false), spell(true)]
        .into_iter()
        .find(|name| known(name))
        .map(|name| format!("write `{name}`"))
}

/// The multiplication signs of typeset formulas and units (`N·m`, `2 × 3`).
const MULTIPLICATION_SIGNS: &[char] = &['·', '⋅', '∙', '×'];

/// A typeset multiplication sign: units and products are written with `*`. The hint respells
/// the whole token around it (`N·m·s/rad` → `N*m*s/rad`).
fn multiplication_sign_hint(source: &str, pos: usize, found: &str) -> Option<String> {
    if !found.starts_with(MULTIPLICATION_SIGNS) {
        return None;
    }
    let part = |c: char| {
        c.is_ascii_alphanumeric() || "_^*/().-".contains(c) || MULTIPLICATION_SIGNS.contains(&c)
    };
    let start = source[..pos]
        .char_indices()
        .rev()
        .take_while(|&(_, c)| part(c))
        .last()
        .map_or(pos, |(i, _)| i);
    let end = source[pos..]
        .char_indices()
        .find(|&(_, c)| !part(c))
        .map_or(source.len(), |(i, _)| pos + i);
    let token = &source[start..end];
    let respelt: String = token
        .chars()
        .map(|c| {
            if MULTIPLICATION_SIGNS.contains(&c) {
                '*'
            } else {
                c
            }
        })
        .collect();
    // A unit only if it reads as one (`N*m*s/rad`, not `m/s)*2` or `vx*(1`); the product
    // is shown only with its brackets balanced.
    let balanced = respelt.matches('(').count() == respelt.matches(')').count();
    Some(
        if token.starts_with(|c: char| c.is_ascii_alphabetic())
            && crate::units::parse_unit(&respelt).is_some()
        {
            format!("write units with `*`: `{respelt}`")
        } else if respelt == "*" || !balanced {
            "multiply with `*`".to_string()
        } else {
            format!("multiply with `*`: `{respelt}`")
        },
    )
}

/// A `(` after a space after a function's or a schedule's name (`B1 (mu)`): the call was
/// written with a space, which makes the name a value and the bracket a second one.
fn spaced_call_hint(source: &str, pos: usize) -> Option<String> {
    let before = &source[..pos];
    let name_end = before.trim_end_matches([' ', '\t']).len();
    if name_end == pos {
        return None;
    }
    let name_start = before[..name_end]
        .rfind(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .map_or(0, |n| n + 1);
    let name = &before[name_start..name_end];
    let is_schedule = || {
        source.split('\n').any(|line| {
            line.trim_start()
                .strip_prefix("schedule")
                .filter(|rest| rest.starts_with([' ', '\t']))
                .is_some_and(|rest| {
                    let rest = rest.trim_start();
                    rest.strip_prefix(name).is_some_and(|after| {
                        !after.starts_with(|c: char| c.is_ascii_alphanumeric() || c == '_')
                    })
                })
        })
    };
    let builtin = name == "sum" || crate::checker::FUNCS.iter().any(|(f, _)| *f == name);
    if name.is_empty() || !(builtin || is_schedule()) {
        return None;
    }
    // The arguments as written, up to the matching `)` on the line.
    let line_end = source[pos..].find('\n').map_or(source.len(), |n| pos + n);
    let mut depth = 0usize;
    let close = source[pos..line_end].char_indices().find_map(|(i, c)| {
        match c {
            '(' => depth += 1,
            ')' => {
                depth -= 1;
                if depth == 0 {
                    return Some(pos + i);
                }
            }
            _ => {}
        }
        None
    });
    let call = match close {
        Some(close) => format!("{name}{}", &source[pos..=close]),
        None => format!("{name}(...)"),
    };
    Some(format!("a call takes no space before `(`: write `{call}`"))
}

/// A `,` between two digits (`0,54`) is a decimal comma: where a syntax error is at such a
/// comma, or at a `,` after one on its line (`over [0,1, 1,0]` fails after `[0,1`), the hint
/// writes the line's numbers with a point.
fn decimal_comma_hint(source: &str, pos: usize) -> Option<String> {
    let line_start = source[..pos].rfind('\n').map_or(0, |n| n + 1);
    let line_end = source[pos..].find('\n').map_or(source.len(), |n| pos + n);
    let b = source.as_bytes();
    // The line's code: up to a comment, skipping strings.
    let mut commas = Vec::new();
    let mut i = line_start;
    let mut in_string = false;
    while i < line_end {
        match b[i] {
            b'\\' if in_string => i += 1,
            b'"' => in_string = !in_string,
            b'#' if !in_string => break,
            b',' if !in_string
                && i > line_start
                && b[i - 1].is_ascii_digit()
                && b.get(i + 1).is_some_and(u8::is_ascii_digit) =>
            {
                commas.push(i);
            }
            _ => {}
        }
        i += 1;
    }
    // The error is at such a comma (`0,54`), or right after the number that took one as its
    // separator (`[0,1, 1,0]` fails at the comma after `0,1`); a comma further back is more
    // likely a separator than a slip (`[1,1],,`, `clamp(x,0,1 rad/s),`).
    let fraction_end = |c: usize| {
        c + 1
            + source[c + 1..line_end]
                .bytes()
                .take_while(u8::is_ascii_digit)
                .count()
    };
    if !commas.iter().any(|&c| c == pos || fraction_end(c) == pos) {
        return None;
    }
    let written: Vec<String> = commas
        .iter()
        .map(|&c| {
            let whole = source[line_start..c]
                .bytes()
                .rev()
                .take_while(u8::is_ascii_digit)
                .count();
            let digits = source[c + 1..line_end]
                .bytes()
                .take_while(u8::is_ascii_digit)
                .count();
            let mut end = c + 1 + digits;
            // An exponent belongs to the number: `1,5e4` is `1.5e4`.
            let rest = &source.as_bytes()[end..line_end];
            if let [b'e' | b'E', more @ ..] = rest {
                let sign = usize::from(matches!(more.first(), Some(b'+' | b'-')));
                let exponent = more[sign..]
                    .iter()
                    .take_while(|c| c.is_ascii_digit())
                    .count();
                if exponent > 0 {
                    end += 1 + sign + exponent;
                }
            }
            let thousands = digits == 3 && end == c + 4;
            let number = format!("{}.{}", &source[c - whole..c], &source[c + 1..end]);
            if thousands {
                format!(
                    "`{number}` (or `{}{}`, without a thousands separator)",
                    &source[c - whole..c],
                    &source[c + 1..end]
                )
            } else {
                format!("`{number}`")
            }
        })
        .collect();
    let written: Vec<&str> = written.iter().map(String::as_str).collect();
    Some(format!(
        "decimal comma{}? write {}",
        if written.len() > 1 { "s" } else { "" },
        join_and(&written)
    ))
}

/// Whether `pos` is inside the `{ ... }` of a schedule: the innermost open bracket is a `{`
/// on a line that starts with `schedule`.
fn in_schedule(source: &str, pos: usize) -> bool {
    let Some(&(at, b'{')) = open_before(source, pos).last() else {
        return false;
    };
    let line_start = source[..at].rfind('\n').map_or(0, |n| n + 1);
    source[line_start..].trim_start().starts_with("schedule")
}

/// Where a bracket left open above the error is the likelier cause: a `(` or `[` not closed
/// before a keyword or a later line, or a `{` still open where a line starts a top-level item.
fn unclosed_hint(source: &str, pos: usize, found: &str) -> Option<String> {
    let open = open_before(source, pos);
    let &(at, bracket) = open.last()?;
    let line_of = |offset: usize| source[..offset].matches('\n').count() + 1;
    // Counted as the renderer counts: in characters, after a byte-order mark.
    let column_of = |offset: usize| {
        let line_start = source[..offset].rfind('\n').map_or(0, |n| n + 1);
        let line = &source[line_start..offset];
        let line = if line_start == 0 {
            line.trim_start_matches('\u{feff}')
        } else {
            line
        };
        line.chars().count() + 1
    };
    let first_word_at = |offset: usize| -> &str {
        let line_start = source[..offset].rfind('\n').map_or(0, |n| n + 1);
        source[line_start..]
            .trim_start()
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .next()
            .unwrap_or("")
    };
    let first_word = first_word_at(pos);
    // A top-level item's block opened inside another block: the one above was not closed.
    if let Some(&(inner, _)) = open
        .iter()
        .skip(1)
        .find(|(o, b)| *b == b'{' && TOP_LEVEL.contains(&first_word_at(*o)))
    {
        let outer = open[0].0;
        return Some(format!(
            "`{}` on line {} starts a top-level item, but the `{{` opened at line {}, column {} is still open there: is a `}}` missing above line {}?",
            first_word_at(inner),
            line_of(inner),
            line_of(outer),
            column_of(outer),
            line_of(inner)
        ));
    }
    let opened = format!(
        "the `{}` opened at line {}, column {}",
        bracket as char,
        line_of(at),
        column_of(at)
    );
    match bracket {
        b'(' | b'[' if is_reserved_word(found) || line_of(pos) > line_of(at) => {
            Some(format!("{opened} is not closed"))
        }
        b'{' if TOP_LEVEL.contains(&first_word) && line_of(at) < line_of(pos) => {
            let block = open
                .iter()
                .rev()
                .find(|(_, b)| *b == b'{')
                .map_or(at, |(o, _)| *o);
            Some(format!(
                "`{first_word}` starts a top-level item, but the `{{` opened at line {}, column {} is still open: is a `}}` missing above?",
                line_of(block),
                column_of(block)
            ))
        }
        _ => None,
    }
}

/// The brackets still open at `pos`, outermost first, with their offsets (strings and
/// comments skipped).
fn open_before(source: &str, pos: usize) -> Vec<(usize, u8)> {
    let b = &source.as_bytes()[..pos.min(source.len())];
    let mut open = Vec::new();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                    if b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
            }
            c @ (b'(' | b'[' | b'{') => open.push((i, c)),
            b')' | b']' | b'}' => {
                open.pop();
            }
            _ => {}
        }
        i += 1;
    }
    open
}

/// How many `(`, `[`, `{` are still open at the end of the text (strings and comments skipped).
fn open_brackets(source: &str) -> usize {
    open_before(source, source.len()).len()
}

fn join_and(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => (*one).to_string(),
        [init @ .., last] => format!("{} and {}", init.join(", "), last),
    }
}

fn join_or(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => (*one).to_string(),
        [init @ .., last] => format!("{} or {}", init.join(", "), last),
    }
}

/// The token at `pos`, for "found ..." in syntax errors.
fn token_at(source: &str, pos: usize) -> String {
    let rest = &source[pos..];
    let mut chars = rest.chars();
    match chars.next() {
        None => String::new(),
        Some(c) if c.is_alphanumeric() || c == '_' || c == '.' => rest
            .chars()
            // A combining dot above belongs to its letter (`β̇`).
            .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == '.' || *c == '\u{307}')
            .take(40)
            .collect(),
        Some(c) => c.to_string(),
    }
}

/// Human names of the grammar rules pest says it expected; `None` for internal ones.
fn describe(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::EOI => "end of file",
        Rule::ident => "a name",
        Rule::string => "a quoted string",
        Rule::number | Rule::quantity => "a number",
        Rule::integer => "an integer",
        Rule::unit
        | Rule::unit_factor
        | Rule::unit_name
        | Rule::unit_group
        | Rule::bad_unit
        | Rule::bad_unit_factor
        | Rule::range_unit
        | Rule::bad_range_unit => "a unit",
        Rule::expr | Rule::path | Rule::paren => "an expression",
        Rule::call_args => "`(`",
        Rule::wheel_ref => "`.`",
        Rule::neg => "`-`",
        Rule::infix => "an operator",
        Rule::value | Rule::vector => "a value",
        Rule::range => "a range `[lo, hi]`",
        Rule::block => "`{`",
        Rule::entry => "an entry `name value`",
        Rule::vehicle => "`vehicle`",
        Rule::reference => "`reference`",
        Rule::limit | Rule::kw_limit => "`limit`",
        Rule::estimate => "`estimate`",
        Rule::let_def => "`let`",
        Rule::schedule => "`schedule`",
        Rule::schedule_entries | Rule::schedule_entry => "a schedule entry `x => value`",
        Rule::fuzzy => "`fuzzy`",
        Rule::input_decl | Rule::kw_input => "`input`",
        Rule::output_decl | Rule::kw_output => "`output`",
        Rule::universe | Rule::kw_universe => "`universe`",
        Rule::terms_decl | Rule::kw_terms => "`terms`",
        Rule::uniform | Rule::kw_uniform => "`uniform`",
        Rule::term_block => "`{`",
        Rule::term_def => "a term `NAME shape(...)`",
        Rule::and_decl | Rule::kw_and => "`and`",
        Rule::implication_decl | Rule::kw_implication => "`implication`",
        Rule::aggregation_decl | Rule::kw_aggregation => "`aggregation`",
        Rule::defuzzifier_decl | Rule::kw_defuzzifier => "`defuzzifier`",
        Rule::kw_resolution => "`resolution`",
        Rule::rules_table | Rule::kw_rules => "`rules`",
        Rule::table_header => "a header row of terms",
        Rule::table_row => "a table row `TERM: cells`",
        Rule::blank => "`_`",
        Rule::if_rule | Rule::kw_if => "`if`",
        Rule::kw_then => "`then`",
        Rule::clause => "`NAME is TERM`",
        Rule::kw_is => "`is`",
        Rule::controller => "`pid` or `fuzzy_pid`",
        Rule::kw_pid => "`pid`",
        Rule::kw_fuzzy_pid => "`fuzzy_pid`",
        Rule::allocate | Rule::kw_allocate => "`allocate`",
        Rule::kw_equal => "`equal`",
        Rule::kw_optimal => "`optimal`",
        Rule::weights_decl | Rule::kw_weights => "`weights`",
        Rule::kw_workload => "`workload`",
        Rule::kw_floor => "`floor`",
        Rule::friction_decl | Rule::kw_friction_in_cost => "`friction_in_cost`",
        Rule::kw_on => "`on`",
        Rule::kw_off => "`off`",
        Rule::demand_decl | Rule::kw_demand_weight => "`demand_weight`",
        Rule::xi_decl | Rule::kw_xi => "`xi`",
        Rule::bounds_decl | Rule::kw_bounds => "`bounds`",
        Rule::kw_none => "`none`",
        Rule::kw_motor => "`motor`",
        Rule::kw_friction => "`friction`",
        Rule::solver_decl | Rule::kw_solver => "`solver`",
        Rule::active_set | Rule::kw_active_set => "`active_set`",
        Rule::kw_max_iterations => "`max_iterations`",
        Rule::clarabel | Rule::kw_clarabel => "`clarabel`",
        Rule::kw_power_limit => "`power_limit`",
        Rule::header | Rule::kw_strategy => "`strategy`",
        Rule::kw_vehicle => "`vehicle`",
        Rule::kw_reference => "`reference`",
        Rule::kw_estimate => "`estimate`",
        Rule::kw_let => "`let`",
        Rule::kw_schedule => "`schedule`",
        Rule::kw_fuzzy => "`fuzzy`",
        Rule::kw_over => "`over`",
        _ => return None,
    })
}

fn is_keyword(rule: Rule) -> bool {
    matches!(
        rule,
        Rule::kw_strategy
            | Rule::kw_vehicle
            | Rule::kw_reference
            | Rule::kw_limit
            | Rule::kw_estimate
            | Rule::kw_let
            | Rule::kw_schedule
            | Rule::kw_fuzzy
            | Rule::kw_input
            | Rule::kw_output
            | Rule::kw_over
            | Rule::kw_universe
            | Rule::kw_terms
            | Rule::kw_uniform
            | Rule::kw_triangles
            | Rule::kw_and
            | Rule::kw_implication
            | Rule::kw_aggregation
            | Rule::kw_defuzzifier
            | Rule::kw_resolution
            | Rule::kw_rules
            | Rule::kw_if
            | Rule::kw_then
            | Rule::kw_is
            | Rule::kw_fuzzy_pid
            | Rule::kw_pid
            | Rule::kw_allocate
            | Rule::kw_equal
            | Rule::kw_optimal
            | Rule::kw_weights
            | Rule::kw_workload
            | Rule::kw_floor
            | Rule::kw_friction_in_cost
            | Rule::kw_on
            | Rule::kw_off
            | Rule::kw_demand_weight
            | Rule::kw_xi
            | Rule::kw_bounds
            | Rule::kw_none
            | Rule::kw_motor
            | Rule::kw_friction
            | Rule::kw_solver
            | Rule::kw_active_set
            | Rule::kw_max_iterations
            | Rule::kw_clarabel
            | Rule::kw_power_limit
    )
}

/// The children of a pair without the keyword tokens.
fn kids(p: Pair<'_, Rule>) -> Vec<Pair<'_, Rule>> {
    p.into_inner()
        .filter(|c| !is_keyword(c.as_rule()))
        .collect()
}

/// One operand of a flat operator chain with the minus signs written before it.
type Operand = (Vec<Span>, Expr);

struct Builder<'m> {
    errors: Vec<Diagnostic>,
    /// Maps offsets of the compacted text pest parses back to the source.
    map: &'m Compact,
}

impl Builder<'_> {
    fn file(&mut self, p: Pair<Rule>) -> File {
        let span = self.span_of(&p);
        let mut inner = p.into_inner();
        let header = self.header(inner.next().expect("header"));
        let mut items = Vec::new();
        for item in inner {
            if item.as_rule() == Rule::EOI {
                continue;
            }
            items.push(self.item(item));
        }
        File {
            header,
            items,
            span,
        }
    }

    fn header(&mut self, p: Pair<Rule>) -> Header {
        let span = self.span_of(&p);
        let k = kids(p);
        Header {
            name: self.ident(&k[0]),
            description: self.string(&k[1]),
            span,
        }
    }

    fn item(&mut self, p: Pair<Rule>) -> Item {
        match p.as_rule() {
            Rule::vehicle => {
                let span = self.span_of(&p);
                let k = kids(p);
                let mut b = self.block(k.into_iter().next().expect("block"));
                b.span = span;
                Item::Vehicle(b)
            }
            Rule::reference => {
                let span = self.span_of(&p);
                let close = self.close_of(&p);
                let limits = kids(p)
                    .into_iter()
                    .map(|l| {
                        let span = self.span_of(&l);
                        let k = kids(l);
                        Limit {
                            target: self.ident(&k[0]),
                            expr: self.expr(k[1].clone()),
                            span,
                        }
                    })
                    .collect();
                Item::Reference(Reference {
                    limits,
                    span,
                    close,
                })
            }
            Rule::estimate => {
                let span = self.span_of(&p);
                let k = kids(p);
                Item::Estimate(Estimate {
                    target: self.ident(&k[0]),
                    expr: self.expr(k[1].clone()),
                    span,
                })
            }
            Rule::let_def => {
                let span = self.span_of(&p);
                let k = kids(p);
                Item::Let(Let {
                    name: self.ident(&k[0]),
                    expr: self.expr(k[1].clone()),
                    span,
                })
            }
            Rule::schedule => Item::Schedule(self.schedule(p)),
            Rule::fuzzy => Item::Fuzzy(self.fuzzy(p)),
            Rule::controller => {
                let span = self.span_of(&p);
                let mut inner = p.into_inner();
                let kw = inner.next().expect("keyword");
                let kind = if kw.as_rule() == Rule::kw_fuzzy_pid {
                    ControllerKind::FuzzyPid
                } else {
                    ControllerKind::Pid
                };
                let stage = self.ident(&inner.next().expect("stage"));
                let body = self.block(inner.next().expect("block"));
                Item::Controller(Controller {
                    kind,
                    stage,
                    body,
                    span,
                })
            }
            Rule::allocate => Item::Allocate(self.allocate(p)),
            r => unreachable!("item rule {r:?}"),
        }
    }

    fn block(&mut self, p: Pair<Rule>) -> Block {
        let span = self.span_of(&p);
        let close = self.close_of(&p);
        let entries = p
            .into_inner()
            .map(|e| {
                let span = self.span_of(&e);
                let mut inner = e.into_inner();
                let key = self.ident(&inner.next().expect("key"));
                let v = inner.next().expect("value");
                let value = if v.as_rule() == Rule::block {
                    EntryValue::Block(self.block(v))
                } else {
                    EntryValue::Expr(self.expr(v))
                };
                Entry { key, value, span }
            })
            .collect();
        Block {
            entries,
            span,
            close,
        }
    }

    fn schedule(&mut self, p: Pair<Rule>) -> Schedule {
        let span = self.span_of(&p);
        let close = self.close_of(&p);
        let mut name = None;
        let mut param = None;
        let mut description = None;
        let mut entries = Vec::new();
        for c in kids(p) {
            match c.as_rule() {
                Rule::ident if name.is_none() => name = Some(self.ident(&c)),
                Rule::ident => param = Some(self.ident(&c)),
                Rule::string => description = Some(self.string(&c)),
                Rule::schedule_entries => {
                    for e in c.into_inner() {
                        let span = self.span_of(&e);
                        let mut inner = e.into_inner();
                        let at = self.expr(inner.next().expect("at"));
                        let value = self.value(inner.next().expect("value"));
                        entries.push(ScheduleEntry { at, value, span });
                    }
                }
                r => unreachable!("schedule child {r:?}"),
            }
        }
        Schedule {
            name: name.expect("name"),
            param: param.expect("param"),
            description,
            entries,
            span,
            close,
        }
    }

    fn value(&mut self, p: Pair<Rule>) -> Value {
        let inner = p.into_inner().next().expect("value child");
        match inner.as_rule() {
            Rule::vector => {
                let span = self.span_of(&inner);
                Value::Vector(inner.into_inner().map(|e| self.expr(e)).collect(), span)
            }
            _ => Value::Scalar(self.expr(inner)),
        }
    }

    fn range(&mut self, p: Pair<Rule>) -> RangeLit {
        let span = self.span_of(&p);
        let mut inner = p.into_inner();
        let lo = self.expr(inner.next().expect("lo"));
        let hi = self.expr(inner.next().expect("hi"));
        let unit = inner
            .next()
            .and_then(|end| end.into_inner().next())
            .and_then(|u| u.into_inner().next())
            .map(|u| self.unit(&u));
        RangeLit { lo, hi, unit, span }
    }

    fn fuzzy(&mut self, p: Pair<Rule>) -> Fuzzy {
        let span = self.span_of(&p);
        let close = self.close_of(&p);
        let mut name = None;
        let mut description = None;
        let mut items = Vec::new();
        for c in kids(p) {
            match c.as_rule() {
                Rule::ident => name = Some(self.ident(&c)),
                Rule::string => description = Some(self.string(&c)),
                Rule::input_decl => items.push(FuzzyItem::Input(self.variable(c))),
                Rule::output_decl => items.push(FuzzyItem::Output(self.variable(c))),
                Rule::terms_decl => items.push(FuzzyItem::Terms(self.terms(c))),
                Rule::and_decl | Rule::implication_decl | Rule::aggregation_decl => {
                    let kind = match c.as_rule() {
                        Rule::and_decl => SettingKind::And,
                        Rule::implication_decl => SettingKind::Implication,
                        _ => SettingKind::Aggregation,
                    };
                    let span = self.span_of(&c);
                    let k = kids(c);
                    items.push(FuzzyItem::Setting(Setting {
                        kind,
                        value: self.ident(&k[0]),
                        span,
                    }));
                }
                Rule::defuzzifier_decl => {
                    let span = self.span_of(&c);
                    let k = kids(c);
                    let method = self.ident(&k[0]);
                    let resolution = k.get(1).map(|e| self.expr(e.clone()));
                    items.push(FuzzyItem::Defuzzifier(DefuzzifierDecl {
                        method,
                        resolution,
                        span,
                    }));
                }
                Rule::rules_table => items.push(FuzzyItem::Table(self.table(c))),
                Rule::if_rule => {
                    let span = self.span_of(&c);
                    let mut clauses: Vec<Clause> = kids(c).iter().map(|x| self.clause(x)).collect();
                    let conclusion = clauses.pop().expect("conclusion");
                    items.push(FuzzyItem::If(IfRule {
                        conditions: clauses,
                        conclusion,
                        span,
                    }));
                }
                r => unreachable!("fuzzy child {r:?}"),
            }
        }
        Fuzzy {
            name: name.expect("name"),
            description,
            items,
            span,
            close,
        }
    }

    fn variable(&mut self, p: Pair<Rule>) -> Variable {
        let span = self.span_of(&p);
        let mut name = None;
        let mut expr = None;
        let mut range = None;
        let mut universe = None;
        for c in kids(p) {
            match c.as_rule() {
                Rule::ident => name = Some(self.ident(&c)),
                Rule::expr => expr = Some(self.expr(c)),
                Rule::range => range = Some(self.range(c)),
                Rule::universe => {
                    let r = c.into_inner().find(|x| x.as_rule() == Rule::range);
                    universe = Some(self.range(r.expect("universe range")));
                }
                r => unreachable!("variable child {r:?}"),
            }
        }
        Variable {
            name: name.expect("name"),
            expr,
            range: range.expect("range"),
            universe,
            span,
        }
    }

    fn terms(&mut self, p: Pair<Rule>) -> Terms {
        let span = self.span_of(&p);
        let mut k = kids(p).into_iter().peekable();
        let target = match k.peek() {
            Some(t) if t.as_rule() == Rule::ident => Some(self.ident(&k.next().expect("target"))),
            _ => None,
        };
        let c = k.next().expect("terms kind");
        let kind = match c.as_rule() {
            Rule::uniform => TermsKind::Uniform(kids(c).iter().map(|x| self.ident(x)).collect()),
            Rule::term_block => {
                let close = self.close_of(&c);
                let terms = c
                    .into_inner()
                    .map(|t| {
                        let span = self.span_of(&t);
                        let mut inner = t.into_inner();
                        let name = self.ident(&inner.next().expect("term name"));
                        let shape = self.ident(&inner.next().expect("shape"));
                        let args = inner.map(|a| self.expr(a)).collect();
                        TermDef {
                            name,
                            shape,
                            args,
                            span,
                        }
                    })
                    .collect();
                TermsKind::Explicit { terms, close }
            }
            r => unreachable!("terms child {r:?}"),
        };
        Terms { target, kind, span }
    }

    fn table(&mut self, p: Pair<Rule>) -> RuleTable {
        let span = self.span_of(&p);
        let close = self.close_of(&p);
        let mut output = None;
        let mut axes = Vec::new();
        let mut header = Vec::new();
        let mut rows = Vec::new();
        for c in kids(p) {
            match c.as_rule() {
                Rule::ident if output.is_none() => output = Some(self.ident(&c)),
                Rule::ident => axes.push(self.ident(&c)),
                Rule::table_header => header = c.into_inner().map(|h| self.ident(&h)).collect(),
                Rule::table_row => {
                    let span = self.span_of(&c);
                    let mut inner = c.into_inner();
                    let label = self.ident(&inner.next().expect("label"));
                    let mut cells = Vec::new();
                    let mut cell_spans = Vec::new();
                    for cell in inner {
                        cell_spans.push(self.span_of(&cell));
                        cells.push(if cell.as_rule() == Rule::blank {
                            None
                        } else {
                            Some(self.ident(&cell))
                        });
                    }
                    rows.push(TableRow {
                        label,
                        cells,
                        cell_spans,
                        span,
                    });
                }
                r => unreachable!("table child {r:?}"),
            }
        }
        RuleTable {
            output: output.expect("output"),
            axes,
            header,
            rows,
            span,
            close,
        }
    }

    fn allocate(&mut self, p: Pair<Rule>) -> Allocate {
        let span = self.span_of(&p);
        let close = self.close_of(&p);
        let mut inner = p.into_inner().skip(1).peekable();
        let first = inner.next().expect("allocate kind");
        if first.as_rule() == Rule::kw_equal {
            return Allocate {
                kind: AllocateKind::Equal,
                span,
            };
        }
        let mut items = Vec::new();
        for c in inner {
            let ispan = self.span_of(&c);
            let kind = match c.as_rule() {
                Rule::weights_decl => {
                    let inner: Vec<_> = c.into_inner().skip(1).collect();
                    if inner[0].as_rule() == Rule::kw_equal {
                        AllocItemKind::WeightsEqual
                    } else {
                        let floor = inner
                            .iter()
                            .find(|x| x.as_rule() == Rule::expr)
                            .map(|e| self.expr(e.clone()));
                        AllocItemKind::WeightsWorkload { floor }
                    }
                }
                Rule::friction_decl => {
                    let on = c.into_inner().nth(1).map(|x| x.as_rule()) == Some(Rule::kw_on);
                    AllocItemKind::FrictionInCost(on)
                }
                Rule::demand_decl => {
                    let v = kids(c).into_iter().next().expect("value");
                    AllocItemKind::DemandWeight(self.value(v))
                }
                Rule::xi_decl => {
                    let e = kids(c).into_iter().next().expect("expr");
                    AllocItemKind::Xi(self.expr(e))
                }
                Rule::bounds_decl => {
                    let bounds = c
                        .into_inner()
                        .skip(1)
                        .filter_map(|b| match b.as_rule() {
                            Rule::kw_motor => Some((BoundKind::Motor, self.span_of(&b))),
                            Rule::kw_friction => Some((BoundKind::Friction, self.span_of(&b))),
                            _ => None,
                        })
                        .collect();
                    AllocItemKind::Bounds(bounds)
                }
                Rule::solver_decl => {
                    let s = kids(c).into_iter().next().expect("solver");
                    let is_active_set = s.as_rule() == Rule::active_set;
                    let e = kids(s).into_iter().next().map(|e| self.expr(e));
                    if is_active_set {
                        AllocItemKind::ActiveSet { max_iterations: e }
                    } else {
                        AllocItemKind::Clarabel { power_limit: e }
                    }
                }
                r => unreachable!("allocation child {r:?}"),
            };
            items.push(AllocItem { kind, span: ispan });
        }
        Allocate {
            kind: AllocateKind::Optimal { items, close },
            span,
        }
    }

    // -----------------------------------------------------------------------------------------
    // Expressions

    fn expr(&mut self, p: Pair<Rule>) -> Expr {
        let span = self.span_of(&p);
        let e = match self.chain(p) {
            Some(e) if depth(&e) <= MAX_EXPR_DEPTH => return e,
            Some(e) => e.span,
            None => span,
        };
        self.errors.push(
            Diagnostic::new(e.range(), "expression too deeply nested")
                .with_label(format!("more than {MAX_EXPR_DEPTH} levels of operators"))
                .with_hint("split the expression into `let` definitions"),
        );
        Expr {
            kind: ExprKind::Number {
                value: 0.0,
                text: "0".into(),
                unit: None,
            },
            span: e,
        }
    }

    /// The flat chain of an `expr` pair as a tree; `None` when it is absurdly long.
    fn chain(&mut self, p: Pair<Rule>) -> Option<Expr> {
        // Operands with the minus signs before them, and the operators between them.
        let mut operands: Vec<Operand> = Vec::new();
        let mut ops: Vec<BinOp> = Vec::new();
        let mut negs: Vec<Span> = Vec::new();
        for c in p.into_inner() {
            match c.as_rule() {
                Rule::neg => {
                    if negs.len() <= MAX_EXPR_DEPTH {
                        negs.push(self.span_of(&c));
                    }
                }
                Rule::infix => ops.push(match c.as_str() {
                    "+" => BinOp::Add,
                    "-" => BinOp::Sub,
                    "*" => BinOp::Mul,
                    "/" => BinOp::Div,
                    _ => BinOp::Pow,
                }),
                Rule::index => {
                    // `-W(mu)[0]` is `-(W(mu)[0])`: the signs stay with the indexed operand.
                    let (signs, base) = operands.pop().expect("an index follows an operand");
                    let indexed = self.index(base, c);
                    operands.push((signs, indexed));
                }
                _ => {
                    let operand = self.primary(c);
                    operands.push((std::mem::take(&mut negs), operand));
                    if operands.len() > MAX_CHAIN {
                        return None;
                    }
                }
            }
        }
        // `^` chains first (right-associative; an exponent's minus signs apply to the rest of
        // the chain), then unary minus, then `* /` and `+ -` folded to the left.
        let mut units: Vec<Expr> = Vec::new();
        let mut unit_ops: Vec<BinOp> = Vec::new();
        let rest = operands
            .into_iter()
            .zip(ops.iter().copied().map(Some).chain([None]));
        let mut pending: Vec<(Operand, Option<BinOp>)> = Vec::new();
        for (operand, op) in rest {
            pending.push((operand, op));
            if op == Some(BinOp::Pow) {
                if pending.len() > MAX_EXPR_DEPTH + 1 {
                    return None;
                }
                continue;
            }
            let mut run = std::mem::take(&mut pending).into_iter().rev();
            let ((mut acc_negs, mut acc), last_op) = run.next().expect("a run has an operand");
            for ((n, lhs), _) in run {
                acc = binary(BinOp::Pow, lhs, wrap_negs(acc_negs, acc));
                acc_negs = n;
            }
            units.push(wrap_negs(acc_negs, acc));
            if let Some(op) = last_op {
                unit_ops.push(op);
            }
        }
        let mut units = units.into_iter();
        let mut term = units.next()?;
        let mut sum: Option<(Expr, BinOp)> = None;
        for (op, unit) in unit_ops.into_iter().zip(units) {
            match op {
                BinOp::Mul | BinOp::Div => term = binary(op, term, unit),
                _ => {
                    let left = match sum.take() {
                        None => term,
                        Some((s, sop)) => binary(sop, s, term),
                    };
                    sum = Some((left, op));
                    term = unit;
                }
            }
            if depth_capped(&term) || sum.as_ref().is_some_and(|(s, _)| depth_capped(s)) {
                break;
            }
        }
        Some(match sum {
            None => term,
            Some((s, sop)) => binary(sop, s, term),
        })
    }

    fn index(&mut self, base: Expr, idx: Pair<Rule>) -> Expr {
        let ispan = self.span_of(&idx);
        let int = idx.into_inner().next().expect("integer");
        let index = match int.as_str().parse::<usize>() {
            Ok(i) => i,
            Err(_) => {
                self.errors.push(
                    Diagnostic::new(self.span_of(&int).range(), "index too large")
                        .with_label("not a component index"),
                );
                0
            }
        };
        let span = base.span.to(ispan);
        Expr {
            kind: ExprKind::Index {
                base: Box::new(base),
                index,
                index_span: ispan,
            },
            span,
        }
    }

    fn primary(&mut self, p: Pair<Rule>) -> Expr {
        let span = self.span_of(&p);
        let kind = match p.as_rule() {
            Rule::quantity => {
                let mut inner = p.into_inner();
                let num = inner.next().expect("number");
                let text = num.as_str().to_string();
                let value = text.parse::<f64>().unwrap_or(f64::NAN);
                if !value.is_finite() {
                    self.errors.push(
                        Diagnostic::new(self.span_of(&num).range(), "number out of range")
                            .with_label("not a finite 64-bit float"),
                    );
                }
                let unit = inner.next().map(|u| self.unit(&u));
                ExprKind::Number { value, text, unit }
            }
            Rule::path => {
                let mut inner = p.into_inner();
                let name = self.ident(&inner.next().expect("name"));
                match inner.next() {
                    None => ExprKind::Name(name),
                    Some(suffix) if suffix.as_rule() == Rule::call_args => {
                        let args = suffix.into_inner().map(|a| self.expr(a)).collect();
                        ExprKind::Call { func: name, args }
                    }
                    Some(suffix) => {
                        let wheel = self.ident(&suffix.into_inner().next().expect("wheel"));
                        ExprKind::Wheel {
                            signal: name,
                            wheel,
                        }
                    }
                }
            }
            Rule::paren => {
                let e = self.expr(p.into_inner().next().expect("expr"));
                ExprKind::Paren(Box::new(e))
            }
            r => unreachable!("primary {r:?}"),
        };
        Expr { kind, span }
    }
}

fn binary(op: BinOp, lhs: Expr, rhs: Expr) -> Expr {
    let span = lhs.span.to(rhs.span);
    Expr {
        kind: ExprKind::Binary(op, Box::new(lhs), Box::new(rhs)),
        span,
    }
}

fn wrap_negs(mut negs: Vec<Span>, mut e: Expr) -> Expr {
    // Past the depth limit the count no longer matters: `expr` reports the tree as too deep.
    negs.truncate(MAX_EXPR_DEPTH + 1);
    for s in negs.into_iter().rev() {
        let span = s.to(e.span);
        e = Expr {
            kind: ExprKind::Neg(Box::new(e)),
            span,
        };
    }
    e
}

/// Depth of an expression tree, computed without recursion deeper than the tree's left spine.
fn depth(e: &Expr) -> usize {
    // Iterative with an explicit stack, so a pathological tree cannot overflow here either.
    let mut max = 0;
    let mut stack = vec![(e, 1usize)];
    while let Some((e, d)) = stack.pop() {
        max = max.max(d);
        match &e.kind {
            ExprKind::Number { .. } | ExprKind::Name(_) | ExprKind::Wheel { .. } => {}
            ExprKind::Call { args, .. } => stack.extend(args.iter().map(|a| (a, d + 1))),
            ExprKind::Index { base, .. } => stack.push((base, d + 1)),
            ExprKind::Neg(x) | ExprKind::Paren(x) => stack.push((x, d + 1)),
            ExprKind::Binary(_, a, b) => {
                stack.push((a, d + 1));
                stack.push((b, d + 1));
            }
        }
    }
    max
}

/// Stop folding a chain once the left spine is already too deep; `expr` then reports it.
fn depth_capped(e: &Expr) -> bool {
    let mut d = 0;
    let mut cur = e;
    while let ExprKind::Binary(_, lhs, _) = &cur.kind {
        d += 1;
        if d > MAX_EXPR_DEPTH {
            return true;
        }
        cur = lhs;
    }
    false
}

impl Builder<'_> {
    /// The span of a pair in the source, without the whitespace pest skipped after its last
    /// token (`a ~ b?` skips whitespace before trying `b`, even when `b` is absent). The
    /// compacted text has no comments and single whitespace characters, so one is all there is.
    fn span_of(&self, p: &Pair<Rule>) -> Span {
        let s = p.as_span();
        let trailing = s.as_str().ends_with([' ', '\n']);
        let end = s.end() - usize::from(trailing && s.end() > s.start());
        let start = self.map.source_offset(s.start());
        let end = if end == s.start() {
            start
        } else {
            self.map.source_end(end)
        };
        Span::new(start, end.max(start))
    }

    /// Closing-brace span of a pair whose text ends in `}`.
    fn close_of(&self, p: &Pair<Rule>) -> Span {
        let s = p.as_span();
        let start = self.map.source_offset(s.end() - 1);
        Span::new(start, start + 1)
    }

    fn ident(&self, p: &Pair<Rule>) -> Ident {
        Ident {
            name: p.as_str().to_string(),
            span: self.span_of(p),
        }
    }

    fn unit(&self, p: &Pair<Rule>) -> Unit {
        Unit {
            text: p.as_str().to_string(),
            span: self.span_of(p),
        }
    }

    fn clause(&self, p: &Pair<Rule>) -> Clause {
        let k: Vec<_> = p
            .clone()
            .into_inner()
            .filter(|c| !is_keyword(c.as_rule()))
            .collect();
        Clause {
            variable: self.ident(&k[0]),
            term: self.ident(&k[1]),
            span: self.span_of(p),
        }
    }

    fn string(&mut self, p: &Pair<Rule>) -> Str {
        let inner = p.clone().into_inner().next();
        let raw = inner
            .as_ref()
            .map(|i| i.as_str().to_string())
            .unwrap_or_default();
        let start = inner.as_ref().map_or(0, |i| i.as_span().start());
        let mut text = String::new();
        let mut chars = raw.char_indices();
        while let Some((_, c)) = chars.next() {
            if c == '\\' {
                match chars.next() {
                    Some((_, 'n')) => text.push('\n'),
                    Some((_, 't')) => text.push('\t'),
                    Some((_, q @ ('"' | '\\'))) => text.push(q),
                    Some((at, other)) => {
                        let from = self.map.source_offset(start + at - 1);
                        self.errors.push(
                            Diagnostic::new(
                                from..from + 1 + other.len_utf8(),
                                format!("unknown escape `\\{other}` in a string"),
                            )
                            .with_label("not an escape")
                            .with_hint("strings know `\\\"`, `\\\\`, `\\n` and `\\t`; write `\\\\` for a backslash"),
                        );
                        text.push(other);
                    }
                    None => {}
                }
            } else {
                text.push(c);
            }
        }
        Str {
            text,
            raw,
            span: self.span_of(p),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hints_do_not_count_a_byte_order_mark() {
        let hint = |src: &str| parse(src).unwrap_err().as_slice()[0].hint.clone();
        let plain = "strategy u \"x\" vehicle { mass 1 kg\nschedule S(mu) { 0.2 => 1 }\n";
        let marked = format!("\u{feff}{plain}");
        assert_eq!(hint(&marked), hint(plain));
        assert!(hint(plain).unwrap().contains("line 1, column 24"));
        let headless = "\u{feff}vehicle {}\n";
        assert_eq!(
            hint(headless).as_deref(),
            Some("a strategy file starts with `strategy NAME \"description\"`")
        );
    }

    #[test]
    fn deep_brackets_are_a_diagnostic_not_a_crash() {
        let src = format!(
            "strategy x \"\" let a = {}1{}",
            "(".repeat(20_000),
            ")".repeat(20_000)
        );
        let err = parse(&src).unwrap_err();
        assert!(err.as_slice()[0].message.contains("nested too deeply"));
    }

    #[test]
    fn long_operator_chains_are_a_diagnostic_not_a_crash() {
        let src = format!("strategy x \"\" let a = 1{}", " + 1".repeat(100_000));
        let err = parse(&src).unwrap_err();
        assert!(err.as_slice()[0].message.contains("too deeply nested"));
        let src = format!("strategy x \"\" let a = {}1", "-".repeat(100_000));
        assert!(parse(&src).is_err());
        let src = format!("strategy x \"\" let a = 2{}", "^2".repeat(100_000));
        assert!(parse(&src).is_err());
    }

    /// The tree of `let a = SRC`, fully parenthesised.
    fn tree(src: &str) -> String {
        fn show(e: &Expr) -> String {
            match &e.kind {
                ExprKind::Number { text, .. } => text.clone(),
                ExprKind::Name(n) => n.name.clone(),
                ExprKind::Wheel { signal, wheel } => format!("{}.{}", signal.name, wheel.name),
                ExprKind::Call { func, args } => format!(
                    "{}({})",
                    func.name,
                    args.iter().map(show).collect::<Vec<_>>().join(", ")
                ),
                ExprKind::Index { base, index, .. } => format!("{}[{index}]", show(base)),
                ExprKind::Neg(x) => format!("(-{})", show(x)),
                ExprKind::Paren(x) => format!("[{}]", show(x)),
                ExprKind::Binary(op, a, b) => format!("({} {} {})", show(a), op.symbol(), show(b)),
            }
        }
        let f = parse(&format!("strategy x \"\"\nlet a = {src}\n")).unwrap();
        let Item::Let(l) = &f.items[0] else {
            panic!("a let")
        };
        show(&l.expr)
    }

    #[test]
    fn operators_have_the_usual_precedence() {
        assert_eq!(tree("1 - 2 - 3"), "((1 - 2) - 3)");
        assert_eq!(tree("a + b * c - d / e"), "((a + (b * c)) - (d / e))");
        assert_eq!(tree("a * b ^ c ^ d"), "(a * (b ^ (c ^ d)))");
        assert_eq!(tree("-a ^ 2 * -b"), "((-(a ^ 2)) * (-b))");
        assert_eq!(tree("a ^ -b ^ c"), "(a ^ (-(b ^ c)))");
        assert_eq!(tree("-W(mu)[1] + fz.fl"), "((-W(mu)[1]) + fz.fl)");
        assert_eq!(tree("(a + b) * min(c, -d)"), "([(a + b)] * min(c, (-d)))");
        assert_eq!(tree("2 m^2 * x"), "(2 * x)");
    }

    #[test]
    fn a_leading_byte_order_mark_is_skipped_and_spans_still_count_it() {
        let plain = "strategy x \"\" let a = 1 + b";
        let marked = format!("\u{feff}{plain}");
        assert_eq!(
            crate::format(&marked).unwrap(),
            format!("\u{feff}{}", crate::format(plain).unwrap())
        );
        let f = parse(&marked).unwrap();
        let Item::Let(l) = &f.items[0] else { panic!() };
        assert_eq!(&marked[l.name.span.start..l.name.span.end], "a");
        let broken = "strategy x \"\" let a = 1 + )";
        let at = |source: &str| parse(source).unwrap_err().as_slice()[0].span.clone();
        let shifted = at(broken);
        let bom = '\u{feff}'.len_utf8();
        assert_eq!(
            at(&format!("\u{feff}{broken}")),
            shifted.start + bom..shifted.end + bom
        );
    }

    #[test]
    fn power_is_right_associative_and_binds_tighter_than_minus() {
        let f = parse("strategy x \"\" let a = -2^-3^4").unwrap();
        let Item::Let(l) = &f.items[0] else { panic!() };
        let ExprKind::Neg(inner) = &l.expr.kind else {
            panic!("{:?}", l.expr)
        };
        let ExprKind::Binary(BinOp::Pow, _, rhs) = &inner.kind else {
            panic!()
        };
        assert!(matches!(rhs.kind, ExprKind::Neg(_)));
    }
}
