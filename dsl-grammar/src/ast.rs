//! The syntax tree of a `.yaw` file, exactly as written (with byte spans), before any checking.
//!
//! The tree keeps what the formatter needs to print the text again: literal spellings of
//! numbers, units as written, parentheses, optional words. Spans never take part in equality
//! (see [`Span`]), so `parse(fmt(x)) == parse(x)` compares what two texts *say*.

use std::ops::Range;

/// A byte range in the source. Two spans always compare equal: equality of syntax trees is
/// structural, which is what the formatter round-trip property needs.
#[derive(Clone, Copy, Debug, Default)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Span {
        Span { start, end }
    }

    pub fn range(self) -> Range<usize> {
        self.start..self.end
    }

    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span::new(self.start.min(other.start), self.end.max(other.end))
    }
}

impl PartialEq for Span {
    fn eq(&self, _: &Span) -> bool {
        true
    }
}

/// A name with its location.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// A quoted string: `text` is the unescaped content.
#[derive(Clone, Debug, PartialEq)]
pub struct Str {
    pub text: String,
    /// The content as written between the quotes (escapes kept).
    pub raw: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct File {
    pub header: Header,
    pub items: Vec<Item>,
    pub span: Span,
}

/// `strategy NAME "description"`.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    pub name: Ident,
    pub description: Str,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    /// `vehicle { ... }`.
    Vehicle(Block),
    Reference(Reference),
    /// `estimate mu = EXPR`.
    Estimate(Estimate),
    Let(Let),
    Schedule(Schedule),
    Fuzzy(Fuzzy),
    /// `pid NAME { ... }` or `fuzzy_pid NAME { ... }`.
    Controller(Controller),
    Allocate(Allocate),
}

impl Item {
    pub fn span(&self) -> Span {
        match self {
            Item::Vehicle(b) => b.span,
            Item::Reference(r) => r.span,
            Item::Estimate(e) => e.span,
            Item::Let(l) => l.span,
            Item::Schedule(s) => s.span,
            Item::Fuzzy(f) => f.span,
            Item::Controller(c) => c.span,
            Item::Allocate(a) => a.span,
        }
    }
}

/// `{ key value; key { ... } }`.
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    pub entries: Vec<Entry>,
    /// From the keyword (or `{`) to the closing `}`.
    pub span: Span,
    /// The span of the closing `}`.
    pub close: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    pub key: Ident,
    pub value: EntryValue,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum EntryValue {
    Expr(Expr),
    Block(Block),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    pub limits: Vec<Limit>,
    pub span: Span,
    pub close: Span,
}

/// `limit yaw_rate EXPR`.
#[derive(Clone, Debug, PartialEq)]
pub struct Limit {
    pub target: Ident,
    pub expr: Expr,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    pub target: Ident,
    pub expr: Expr,
    pub span: Span,
}

/// `let NAME = EXPR`.
#[derive(Clone, Debug, PartialEq)]
pub struct Let {
    pub name: Ident,
    pub expr: Expr,
    pub span: Span,
}

/// `schedule NAME(PARAM) "description" { x => value, ... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    pub name: Ident,
    pub param: Ident,
    pub description: Option<Str>,
    pub entries: Vec<ScheduleEntry>,
    pub span: Span,
    pub close: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ScheduleEntry {
    pub at: Expr,
    pub value: Value,
    pub span: Span,
}

/// A scalar expression or a vector `[a, b, ...]`.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Scalar(Expr),
    Vector(Vec<Expr>, Span),
}

impl Value {
    pub fn span(&self) -> Span {
        match self {
            Value::Scalar(e) => e.span,
            Value::Vector(_, s) => *s,
        }
    }
}

/// `[lo, hi] unit`.
#[derive(Clone, Debug, PartialEq)]
pub struct RangeLit {
    pub lo: Expr,
    pub hi: Expr,
    pub unit: Option<Unit>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Fuzzy {
    pub name: Ident,
    pub description: Option<Str>,
    pub items: Vec<FuzzyItem>,
    pub span: Span,
    pub close: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum FuzzyItem {
    Input(Variable),
    Output(Variable),
    /// `terms ...` (the default term set of every variable without its own) or
    /// `terms NAME: ...` (one variable's).
    Terms(Terms),
    /// `and min`, `implication product`, `aggregation max`.
    Setting(Setting),
    /// `defuzzifier centroid resolution 100`.
    Defuzzifier(DefuzzifierDecl),
    Table(RuleTable),
    If(IfRule),
}

impl FuzzyItem {
    pub fn span(&self) -> Span {
        match self {
            FuzzyItem::Input(v) | FuzzyItem::Output(v) => v.span,
            FuzzyItem::Terms(t) => t.span,
            FuzzyItem::Setting(s) => s.span,
            FuzzyItem::Defuzzifier(d) => d.span,
            FuzzyItem::Table(t) => t.span,
            FuzzyItem::If(r) => r.span,
        }
    }
}

/// `input NAME [= EXPR] over RANGE [universe RANGE]`, or an `output` (no EXPR).
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: Ident,
    pub expr: Option<Expr>,
    pub range: RangeLit,
    pub universe: Option<RangeLit>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Terms {
    /// `Some(e)` for `terms e: ...`; `None` for the block's default.
    pub target: Option<Ident>,
    pub kind: TermsKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TermsKind {
    /// `uniform [NAMES...]`; no names means the seven `NB NM NS Z PS PM PB`.
    Uniform(Vec<Ident>),
    /// `{ NAME shape(args) ... }`.
    Explicit { terms: Vec<TermDef>, close: Span },
}

/// `NB shoulder_left(-3, -2)`.
#[derive(Clone, Debug, PartialEq)]
pub struct TermDef {
    pub name: Ident,
    pub shape: Ident,
    pub args: Vec<Expr>,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SettingKind {
    And,
    Implication,
    Aggregation,
}

impl SettingKind {
    pub fn keyword(self) -> &'static str {
        match self {
            SettingKind::And => "and",
            SettingKind::Implication => "implication",
            SettingKind::Aggregation => "aggregation",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    pub kind: SettingKind,
    pub value: Ident,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct DefuzzifierDecl {
    pub method: Ident,
    pub resolution: Option<Expr>,
    pub span: Span,
}

/// `rules OUT[ROW, COLUMN] { header; ROW_TERM: cells... }`.
#[derive(Clone, Debug, PartialEq)]
pub struct RuleTable {
    pub output: Ident,
    /// The inputs named in brackets: the first labels rows, the second columns.
    pub axes: Vec<Ident>,
    pub header: Vec<Ident>,
    pub rows: Vec<TableRow>,
    pub span: Span,
    pub close: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct TableRow {
    pub label: Ident,
    /// `None` is `_`: deliberately no rule in this cell.
    pub cells: Vec<Option<Ident>>,
    /// Spans of the cells (also of blanks), parallel to `cells`.
    pub cell_spans: Vec<Span>,
    pub span: Span,
}

/// `if e is NB and ec is PS then dkp is PM`.
#[derive(Clone, Debug, PartialEq)]
pub struct IfRule {
    pub conditions: Vec<Clause>,
    pub conclusion: Clause,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Clause {
    pub variable: Ident,
    pub term: Ident,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerKind {
    Pid,
    FuzzyPid,
}

impl ControllerKind {
    pub fn keyword(self) -> &'static str {
        match self {
            ControllerKind::Pid => "pid",
            ControllerKind::FuzzyPid => "fuzzy_pid",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Controller {
    pub kind: ControllerKind,
    /// Which stage it drives: `speed` or `yaw_moment`.
    pub stage: Ident,
    pub body: Block,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Allocate {
    pub kind: AllocateKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum AllocateKind {
    Equal,
    Optimal { items: Vec<AllocItem>, close: Span },
}

#[derive(Clone, Debug, PartialEq)]
pub struct AllocItem {
    pub kind: AllocItemKind,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum AllocItemKind {
    /// `weights equal`.
    WeightsEqual,
    /// `weights workload [floor EXPR]`.
    WeightsWorkload { floor: Option<Expr> },
    /// `friction_in_cost on|off`.
    FrictionInCost(bool),
    /// `demand_weight VALUE`.
    DemandWeight(Value),
    /// `xi EXPR`.
    Xi(Expr),
    /// `bounds none` (empty) or `bounds motor friction`.
    Bounds(Vec<(BoundKind, Span)>),
    /// `solver active_set [max_iterations EXPR]`.
    ActiveSet { max_iterations: Option<Expr> },
    /// `solver clarabel [power_limit EXPR]`.
    Clarabel { power_limit: Option<Expr> },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundKind {
    Motor,
    Friction,
}

/// A unit as written after a number or a range, e.g. `kN/rad`.
#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    pub text: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

impl BinOp {
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Pow => "^",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A literal with its spelling and optional unit: `110 kN/rad`.
    Number {
        value: f64,
        text: String,
        unit: Option<Unit>,
    },
    /// A signal, constant, `let` name or (in some settings) the name of a fuzzy block.
    Name(Ident),
    /// `fz.fl`.
    Wheel {
        signal: Ident,
        wheel: Ident,
    },
    /// `f(a, b)`: a built-in function, `sum`, or a schedule.
    Call {
        func: Ident,
        args: Vec<Expr>,
    },
    /// `Wv(mu)[1]`: one component of a vector schedule.
    Index {
        base: Box<Expr>,
        index: usize,
        index_span: Span,
    },
    Neg(Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    Paren(Box<Expr>),
}
