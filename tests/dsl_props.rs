//! Property tests: no bytes make the front end panic, and mutated strategies stay well-behaved
//! (they check or get diagnostics; when they parse, formatting round-trips).

mod dsl_support;

use proptest::prelude::*;

fn adaptive() -> String {
    std::fs::read_to_string(dsl_support::root().join("strategies/adaptive.yaw"))
        .expect("adaptive.yaw")
}

/// Parse, check and format whatever the bytes are; the result does not matter, panics do.
fn exercise(bytes: &[u8]) {
    if let Ok(src) = yawc_dsl::source_from_bytes(bytes) {
        let checked = yawc_dsl::compile(src);
        if let Err(d) = &checked {
            assert!(!d.is_empty());
            let _ = d.render("fuzz.yaw", src);
        }
        if let Ok(formatted) = yawc_dsl::format(src) {
            let a = yawc_dsl::parse(src).expect("format succeeded, so parse does");
            let b = yawc_dsl::parse(&formatted).expect("formatted text parses");
            assert_eq!(
                a, b,
                "formatting changed the tree of:\n{src}\n---\n{formatted}"
            );
            assert_eq!(yawc_dsl::format(&formatted).unwrap(), formatted);
        }
    }
}

/// Tokens that make mutations interesting: brackets, operators, keywords, units, terms.
const TOKENS: &[&str] = &[
    "(",
    ")",
    "[",
    "]",
    "{",
    "}",
    ",",
    ":",
    ";",
    "=>",
    "=",
    "+",
    "-",
    "*",
    "/",
    "^",
    ".",
    "#",
    "\"",
    "\n",
    " ",
    "_",
    "0",
    "1.5e3",
    "-2",
    "kg",
    "kN/rad",
    "rad/s",
    "m",
    "deg",
    "over",
    "universe",
    "terms",
    "uniform",
    "input",
    "output",
    "rules",
    "if",
    "then",
    "is",
    "and",
    "let",
    "mu",
    "vx",
    "yaw_rate",
    "NB",
    "Z",
    "PB",
    "fz.fl",
    "sum(fz)",
    "B1(mu)",
    "Wv(mu)[1]",
    "min",
    "atan",
    "fuzzy",
    "schedule",
    "vehicle",
    "pid",
    "allocate",
    "é",
    "\u{0}",
];

#[derive(Debug, Clone)]
enum Mutation {
    Delete { at: usize, len: usize },
    Insert { at: usize, token: usize },
    Duplicate { at: usize, len: usize },
    Swap { a: usize, b: usize, len: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1..40usize).prop_map(|(at, len)| Mutation::Delete { at, len }),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(at, token)| Mutation::Insert { at, token }),
        (any::<usize>(), 1..200usize).prop_map(|(at, len)| Mutation::Duplicate { at, len }),
        (any::<usize>(), any::<usize>(), 1..30usize).prop_map(|(a, b, len)| Mutation::Swap {
            a,
            b,
            len
        }),
    ]
}

fn apply(text: &mut Vec<u8>, m: &Mutation) {
    let n = text.len().max(1);
    match *m {
        Mutation::Delete { at, len } => {
            let at = at % n;
            let end = (at + len).min(text.len());
            text.drain(at.min(text.len())..end);
        }
        Mutation::Insert { at, token } => {
            let at = at % (text.len() + 1);
            let t = TOKENS[token].as_bytes();
            text.splice(at..at, t.iter().copied());
        }
        Mutation::Duplicate { at, len } => {
            let at = at % n;
            let end = (at + len).min(text.len());
            let piece: Vec<u8> = text[at.min(text.len())..end].to_vec();
            text.splice(end..end, piece);
        }
        Mutation::Swap { a, b, len } => {
            if text.len() > 2 * len {
                let a = a % (text.len() - len);
                let b = b % (text.len() - len);
                if a + len <= b || b + len <= a {
                    for i in 0..len {
                        text.swap(a + i, b + i);
                    }
                }
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(std::env::var("YAWC_FUZZ_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(1024)))]

    // Mostly invalid UTF-8: this covers the rejection of the bytes before parsing.
    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2048)) {
        exercise(&bytes);
    }

    // Valid UTF-8 of any characters (controls, combining marks, astral planes) alone and
    // spliced into adaptive.yaw, so the parser and the diagnostics' spans see arbitrary text
    // deep in a strategy rather than bytes rejected up front.
    #[test]
    fn random_text_never_panics(text in "(?s).{0,256}", at in any::<prop::sample::Index>()) {
        exercise(text.as_bytes());
        let mut spliced = adaptive();
        let boundaries: Vec<usize> = spliced.char_indices().map(|(i, _)| i).collect();
        spliced.insert_str(boundaries[at.index(boundaries.len())], &text);
        exercise(spliced.as_bytes());
    }

    #[test]
    fn random_token_soup_never_panics(tokens in proptest::collection::vec(0..TOKENS.len(), 0..200)) {
        let mut text = String::from("strategy fuzz \"\"\n");
        for t in tokens {
            text.push_str(TOKENS[t]);
            text.push(' ');
        }
        exercise(text.as_bytes());
    }

    #[test]
    fn mutated_strategies_never_panic(mutations in proptest::collection::vec(mutation(), 1..6)) {
        let mut text = adaptive().into_bytes();
        for m in &mutations {
            apply(&mut text, m);
        }
        exercise(&text);
    }
}
