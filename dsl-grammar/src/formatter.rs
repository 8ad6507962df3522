//! The canonical layout of a `.yaw` file: the syntax tree printed again, with the comments of
//! the source put back in place.
//!
//! Layout rules: four spaces per level; one item or entry per line; one blank line between
//! top-level items, and inside blocks at most one where the source had any; keys of `key value`
//! blocks, fuzzy variable declarations and schedule arrows aligned in columns; rule tables as
//! grids with every column as wide as its widest cell; no `;`. Comments are not in the tree:
//! they are lexed from the source and emitted before the first line whose source starts after
//! them (own-line comments) or appended to the line printed last (trailing comments), which
//! makes formatting idempotent.

use crate::ast::*;

const INDENT: &str = "    ";

pub fn format(file: &File, source: &str) -> String {
    let mut p = Printer {
        src: source,
        comments: lex_comments(source),
        next: 0,
        out: Vec::new(),
        last_end: 0,
        force_blank: false,
        commented: None,
    };
    p.file(file);
    p.flush_comments(usize::MAX, 0);
    let mut text = p.out.join("\n");
    while text.ends_with('\n') {
        text.pop();
    }
    text.push('\n');
    text
}

struct Comment {
    pos: usize,
    end: usize,
    text: String,
    own_line: bool,
}

/// Every `#` comment outside strings, with whether it stands on its own line.
fn lex_comments(src: &str) -> Vec<Comment> {
    let b = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut line_start = 0;
    while i < b.len() {
        match b[i] {
            b'\n' => line_start = i + 1,
            b'"' => {
                i += 1;
                while i < b.len() && b[i] != b'"' && b[i] != b'\n' {
                    if b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
            }
            b'#' => {
                let start = i;
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                out.push(Comment {
                    pos: start,
                    end: i,
                    text: src[start..i].trim_end().to_string(),
                    own_line: src[line_start..start].trim().is_empty(),
                });
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    out
}

struct Printer<'s> {
    src: &'s str,
    comments: Vec<Comment>,
    next: usize,
    out: Vec<String>,
    /// Source offset up to which everything has been printed.
    last_end: usize,
    /// The next line starts a new top-level item: put exactly one blank line before it.
    force_blank: bool,
    /// The index in `out` of the last line that holds a comment (a comment line, or a code
    /// line with a trailing comment): a second trailing comment starts a line of its own
    /// rather than joining the first.
    commented: Option<usize>,
}

impl Printer<'_> {
    /// True when the source has an empty line between `a` and `b`.
    fn blank_between(&self, a: usize, b: usize) -> bool {
        if a >= b || b > self.src.len() {
            return false;
        }
        let parts: Vec<&str> = self.src[a..b].split('\n').collect();
        parts.len() > 2
            && parts[1..parts.len() - 1]
                .iter()
                .any(|p| p.trim().is_empty())
    }

    fn push(&mut self, text: String, at: usize) {
        let last = self.out.last().map(|s| s.as_str());
        let opens = last.is_some_and(|l| l.ends_with('{'));
        let blank_last = last.is_some_and(|l| l.is_empty());
        if self.force_blank {
            if last.is_some() && !blank_last {
                self.out.push(String::new());
            }
            self.force_blank = false;
        } else if last.is_some() && !opens && !blank_last && self.blank_between(self.last_end, at) {
            self.out.push(String::new());
        }
        self.out.push(text);
    }

    /// Emit the comments that start before `pos`.
    fn flush_comments(&mut self, pos: usize, indent: usize) {
        while self.next < self.comments.len() && self.comments[self.next].pos < pos {
            let c = &self.comments[self.next];
            let (cpos, cend, own) = (c.pos, c.end, c.own_line);
            let text = c.text.clone();
            self.next += 1;
            let last = self.out.len().checked_sub(1);
            let has_code_line = self.out.last().is_some_and(|l| !l.is_empty());
            match self.out.last_mut() {
                Some(line) if !own && has_code_line && self.commented != last => {
                    line.push_str("  ");
                    line.push_str(&text);
                }
                _ => self.push(format!("{}{}", INDENT.repeat(indent), text), cpos),
            }
            self.commented = self.out.len().checked_sub(1);
            self.last_end = self.last_end.max(cend);
        }
    }

    /// One printed line for the source construct at `span`.
    fn line(&mut self, indent: usize, text: impl Into<String>, span: Span) {
        self.flush_comments(span.start, indent);
        let text = format!("{}{}", INDENT.repeat(indent), text.into());
        self.push(text.trim_end().to_string(), span.start);
        self.last_end = self.last_end.max(span.end);
    }

    /// The opening line of a block: its end is the block's start, so inner comments wait.
    fn open(&mut self, indent: usize, text: impl Into<String>, span: Span) {
        self.line(indent, text, Span::new(span.start, span.start));
    }

    /// The closing `}` of a block whose contents are at `indent + 1`.
    fn close(&mut self, indent: usize, close: Span) {
        self.flush_comments(close.start, indent + 1);
        self.out.push(format!("{}}}", INDENT.repeat(indent)));
        self.last_end = self.last_end.max(close.end);
    }

    fn file(&mut self, f: &File) {
        let h = &f.header;
        self.line(
            0,
            format!("strategy {} \"{}\"", h.name.name, h.description.raw),
            h.span,
        );
        for item in &f.items {
            self.force_blank = true;
            self.item(item);
        }
    }

    fn item(&mut self, item: &Item) {
        match item {
            Item::Vehicle(b) => {
                self.open(0, "vehicle {", b.span);
                self.entries(1, &b.entries);
                self.close(0, b.close);
            }
            Item::Reference(r) => {
                self.open(0, "reference {", r.span);
                for l in &r.limits {
                    self.line(
                        1,
                        format!("limit {} {}", l.target.name, expr(&l.expr)),
                        l.span,
                    );
                }
                self.close(0, r.close);
            }
            Item::Estimate(e) => self.line(
                0,
                format!("estimate {} = {}", e.target.name, expr(&e.expr)),
                e.span,
            ),
            Item::Let(l) => self.line(
                0,
                format!("let {} = {}", l.name.name, expr(&l.expr)),
                l.span,
            ),
            Item::Schedule(s) => self.schedule(s),
            Item::Fuzzy(f) => self.fuzzy(f),
            Item::Controller(c) => {
                self.open(
                    0,
                    format!("{} {} {{", c.kind.keyword(), c.stage.name),
                    c.span,
                );
                self.entries(1, &c.body.entries);
                self.close(0, c.body.close);
            }
            Item::Allocate(a) => self.allocate(a),
        }
    }

    /// `key value` entries with the values aligned; nested blocks on their own lines.
    fn entries(&mut self, indent: usize, entries: &[Entry]) {
        let width = entries
            .iter()
            .filter(|e| matches!(e.value, EntryValue::Expr(_)))
            .map(|e| e.key.name.len())
            .max()
            .unwrap_or(0);
        for e in entries {
            match &e.value {
                EntryValue::Expr(x) => self.line(
                    indent,
                    format!("{:<width$} {}", e.key.name, expr(x)),
                    e.span,
                ),
                EntryValue::Block(b) => {
                    self.open(indent, format!("{} {{", e.key.name), e.span);
                    self.entries(indent + 1, &b.entries);
                    self.close(indent, b.close);
                }
            }
        }
    }

    fn schedule(&mut self, s: &Schedule) {
        let desc = s
            .description
            .as_ref()
            .map(|d| format!(" \"{}\"", d.raw))
            .unwrap_or_default();
        self.open(
            0,
            format!("schedule {}({}){desc} {{", s.name.name, s.param.name),
            s.span,
        );
        let ats: Vec<String> = s.entries.iter().map(|e| expr(&e.at)).collect();
        let width = ats.iter().map(|a| a.chars().count()).max().unwrap_or(0);
        for (e, at) in s.entries.iter().zip(ats) {
            let pad = width - at.chars().count();
            self.line(
                1,
                format!("{at}{} => {},", " ".repeat(pad), value(&e.value)),
                e.span,
            );
        }
        self.close(0, s.close);
    }

    fn fuzzy(&mut self, f: &Fuzzy) {
        let desc = f
            .description
            .as_ref()
            .map(|d| format!(" \"{}\"", d.raw))
            .unwrap_or_default();
        self.open(0, format!("fuzzy {}{desc} {{", f.name.name), f.span);
        // Column widths of the variable declarations.
        let vars: Vec<(&Variable, bool)> = f
            .items
            .iter()
            .filter_map(|i| match i {
                FuzzyItem::Input(v) => Some((v, true)),
                FuzzyItem::Output(v) => Some((v, false)),
                _ => None,
            })
            .collect();
        let heads: Vec<String> = vars.iter().map(|(v, is_in)| var_head(v, *is_in)).collect();
        let head_w = heads.iter().map(|h| h.chars().count()).max().unwrap_or(0);
        let over_w = vars
            .iter()
            .map(|(v, _)| range(&v.range).chars().count())
            .max()
            .unwrap_or(0);
        for item in &f.items {
            match item {
                FuzzyItem::Input(v) | FuzzyItem::Output(v) => {
                    let h = var_head(v, matches!(item, FuzzyItem::Input(_)));
                    let mut text = format!("{}{} over ", h, " ".repeat(head_w - h.chars().count()));
                    let rg = range(&v.range);
                    match &v.universe {
                        Some(u) => {
                            let pad = over_w - rg.chars().count();
                            text.push_str(&format!(
                                "{rg}{} universe {}",
                                " ".repeat(pad),
                                range(u)
                            ));
                        }
                        None => text.push_str(&rg),
                    }
                    self.line(1, text, v.span);
                }
                FuzzyItem::Terms(t) => self.terms(t),
                FuzzyItem::Setting(s) => {
                    self.line(1, format!("{} {}", s.kind.keyword(), s.value.name), s.span)
                }
                FuzzyItem::Defuzzifier(d) => {
                    let res = d
                        .resolution
                        .as_ref()
                        .map(|r| format!(" resolution {}", expr(r)))
                        .unwrap_or_default();
                    self.line(1, format!("defuzzifier {}{res}", d.method.name), d.span);
                }
                FuzzyItem::Table(t) => self.table(t),
                FuzzyItem::If(r) => {
                    let conds: Vec<String> = r.conditions.iter().map(clause).collect();
                    self.line(
                        1,
                        format!("if {} then {}", conds.join(" and "), clause(&r.conclusion)),
                        r.span,
                    );
                }
            }
        }
        self.close(0, f.close);
    }

    fn terms(&mut self, t: &Terms) {
        let target = t
            .target
            .as_ref()
            .map(|x| format!(" {}:", x.name))
            .unwrap_or_default();
        match &t.kind {
            TermsKind::Uniform(names) => {
                let mut text = format!("terms{target} uniform");
                for n in names {
                    text.push(' ');
                    text.push_str(&n.name);
                }
                self.line(1, text, t.span);
            }
            TermsKind::Explicit { terms, close } => {
                self.open(1, format!("terms{target} {{"), t.span);
                let w = terms.iter().map(|d| d.name.name.len()).max().unwrap_or(0);
                for d in terms {
                    let args: Vec<String> = d.args.iter().map(expr).collect();
                    self.line(
                        2,
                        format!("{:<w$} {}({})", d.name.name, d.shape.name, args.join(", ")),
                        d.span,
                    );
                }
                self.close(1, *close);
            }
        }
    }

    fn table(&mut self, t: &RuleTable) {
        let axes: Vec<&str> = t.axes.iter().map(|a| a.name.as_str()).collect();
        self.open(
            1,
            format!("rules {}[{}] {{", t.output.name, axes.join(", ")),
            t.span,
        );
        let ncols = t
            .rows
            .iter()
            .map(|r| r.cells.len())
            .chain(std::iter::once(t.header.len()))
            .max()
            .unwrap_or(0);
        let mut widths = vec![0usize; ncols];
        for (i, h) in t.header.iter().enumerate() {
            widths[i] = widths[i].max(h.name.chars().count());
        }
        for r in &t.rows {
            for (i, c) in r.cells.iter().enumerate() {
                widths[i] = widths[i].max(cell(c).chars().count());
            }
        }
        let label_w = t
            .rows
            .iter()
            .map(|r| r.label.name.chars().count() + 1)
            .max()
            .unwrap_or(0);
        let grid = |first: String, cells: Vec<String>| -> String {
            let mut s = format!("{first:<label_w$}");
            for (i, c) in cells.iter().enumerate() {
                s.push_str("  ");
                s.push_str(&format!("{c:<w$}", w = widths[i]));
            }
            s.trim_end().to_string()
        };
        if !t.header.is_empty() {
            let span = t.header[0].span.to(t.header[t.header.len() - 1].span);
            let text = grid(
                String::new(),
                t.header.iter().map(|h| h.name.clone()).collect(),
            );
            self.line(2, text, span);
        }
        for r in &t.rows {
            let text = grid(
                format!("{}:", r.label.name),
                r.cells.iter().map(cell).collect(),
            );
            self.line(2, text, r.span);
        }
        self.close(1, t.close);
    }

    fn allocate(&mut self, a: &Allocate) {
        match &a.kind {
            AllocateKind::Equal => self.line(0, "allocate equal", a.span),
            AllocateKind::Optimal { items, close } => {
                self.open(0, "allocate optimal {", a.span);
                // `key rest` pairs, the rests aligned like a `key value` block's values.
                let lines: Vec<(&str, String)> = items
                    .iter()
                    .map(|i| match &i.kind {
                        AllocItemKind::WeightsEqual => ("weights", "equal".to_string()),
                        AllocItemKind::WeightsWorkload { floor: None } => {
                            ("weights", "workload".to_string())
                        }
                        AllocItemKind::WeightsWorkload { floor: Some(f) } => {
                            ("weights", format!("workload floor {}", expr(f)))
                        }
                        AllocItemKind::FrictionInCost(on) => (
                            "friction_in_cost",
                            if *on { "on" } else { "off" }.to_string(),
                        ),
                        AllocItemKind::DemandWeight(v) => ("demand_weight", value(v)),
                        AllocItemKind::Xi(x) => ("xi", expr(x)),
                        AllocItemKind::Bounds(list) if list.is_empty() => ("bounds", "none".into()),
                        AllocItemKind::Bounds(list) => {
                            let names: Vec<&str> = list
                                .iter()
                                .map(|(k, _)| match k {
                                    BoundKind::Motor => "motor",
                                    BoundKind::Friction => "friction",
                                })
                                .collect();
                            ("bounds", names.join(" "))
                        }
                        AllocItemKind::ActiveSet { max_iterations } => match max_iterations {
                            Some(n) => ("solver", format!("active_set max_iterations {}", expr(n))),
                            None => ("solver", "active_set".into()),
                        },
                        AllocItemKind::Clarabel { power_limit } => match power_limit {
                            Some(p) => ("solver", format!("clarabel power_limit {}", expr(p))),
                            None => ("solver", "clarabel".into()),
                        },
                    })
                    .collect();
                let width = lines.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
                for (i, (key, rest)) in items.iter().zip(lines) {
                    self.line(1, format!("{key:<width$} {rest}"), i.span);
                }
                self.close(0, *close);
            }
        }
    }
}

fn var_head(v: &Variable, is_input: bool) -> String {
    match (&v.expr, is_input) {
        (Some(e), _) => format!("input {} = {}", v.name.name, expr(e)),
        (None, true) => format!("input {}", v.name.name),
        (None, false) => format!("output {}", v.name.name),
    }
}

fn cell(c: &Option<Ident>) -> String {
    match c {
        Some(i) => i.name.clone(),
        None => "_".into(),
    }
}

fn clause(c: &Clause) -> String {
    format!("{} is {}", c.variable.name, c.term.name)
}

fn range(r: &RangeLit) -> String {
    let unit = r
        .unit
        .as_ref()
        .map(|u| format!(" {}", u.text))
        .unwrap_or_default();
    format!("[{}, {}]{unit}", expr(&r.lo), expr(&r.hi))
}

fn value(v: &Value) -> String {
    match v {
        Value::Scalar(e) => expr(e),
        Value::Vector(xs, _) => {
            let parts: Vec<String> = xs.iter().map(expr).collect();
            format!("[{}]", parts.join(", "))
        }
    }
}

/// An expression as written, with single spaces around `+ - * /` and none around `^`.
pub fn expr(e: &Expr) -> String {
    match &e.kind {
        ExprKind::Number { text, unit, .. } => match unit {
            Some(u) => format!("{text} {}", u.text),
            None => text.clone(),
        },
        ExprKind::Name(n) => n.name.clone(),
        ExprKind::Wheel { signal, wheel } => format!("{}.{}", signal.name, wheel.name),
        ExprKind::Call { func, args } => {
            let a: Vec<String> = args.iter().map(expr).collect();
            format!("{}({})", func.name, a.join(", "))
        }
        ExprKind::Index { base, index, .. } => format!("{}[{index}]", expr(base)),
        ExprKind::Neg(x) => format!("-{}", expr(x)),
        ExprKind::Paren(x) => format!("({})", expr(x)),
        ExprKind::Binary(BinOp::Pow, a, b) => {
            // `2 m^2` would read as the unit m^2: keep a dimensioned base apart from `^`.
            let spaced = matches!(&a.kind, ExprKind::Number { unit: Some(_), .. });
            if spaced {
                format!("{} ^ {}", expr(a), expr(b))
            } else {
                format!("{}^{}", expr(a), expr(b))
            }
        }
        ExprKind::Binary(op, a, b) => format!("{} {} {}", expr(a), op.symbol(), expr(b)),
    }
}
