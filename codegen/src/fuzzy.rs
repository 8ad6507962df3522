//! Emission of fuzzy systems (paper Tables 1–2): one module per system with its terms, scaling
//! and rule table as `const`, and an `infer` function specialised to the system's shape.
//!
//! # The specialised evaluation and why it is bit-identical to the kernel
//!
//! The runtime's general kernel (`yawc_runtime::kernels::fuzzy::evaluate`, which the interpreter
//! calls) computes every term's membership, every rule's strength, every output term's
//! activation, and a centroid over all `resolution` samples. When a system has the common shape —
//! one or two inputs whose terms form a *chain* (see [`chain`]) and a rule table that fills the
//! grid exactly once — the generated `infer` does only the work that can be non-zero:
//!
//! 1. each input is scaled by the kernel's `scale_input` (same constants);
//! 2. the crate-root `chain_position` compares the scaled input with the inner term peaks and
//!    finds the cell of the two adjacent terms that can be non-zero there (every other term is
//!    *exactly* 0 there, by the chain conditions and the kernel's membership formulas), and the
//!    input's cell function evaluates only those two, by the kernel's `MembershipFn::degree`,
//!    in one match arm per cell that names its two constant terms (so the compiler folds each
//!    term's shape and corners into its formula: a unit-width side divides by nothing); an
//!    input with the same universe and terms as an earlier one (in its own system or an
//!    earlier system) uses that input's cell function, terms and peaks, and one with the same
//!    range as well uses its scaling too;
//! 3. only the (at most four) rules of those terms get a strength, by the kernel's `AndOp`;
//! 4. the fired rules' strengths are aggregated per output term (max, as the kernel does);
//! 5. the centroid reads a crate-root `CentroidTable` of the output partition, which the
//!    runtime's `const fn CentroidTable::new` computes at compile time *with the kernel's own
//!    membership formulas (`MembershipFn::piecewise_degree`, the non-gaussian part of `degree`)
//!    at the kernel's own sample points* `x_i = lo + (i + ½)·dx` (Rust's constant evaluation
//!    rounds `+ − × ÷` as the processor does): blocks of `CENTROID_LANES` consecutive samples
//!    aligned with the kernel's lanes (sample `i` is lane `i % CENTROID_LANES` in both), per
//!    block the run of consecutive terms from the first to the last that is non-zero
//!    somewhere in it (three for a uniform partition; the block's strengths are then one
//!    slice of the activation, with no per-term index), and per term the blocks where it is
//!    non-zero. A two-input system's module also has a table `BLOCKS` (computed at compile time
//!    by `CentroidTable::cell_ranges` from the rule table), per input cell the blocks from the
//!    first to the last where a consequent of the cell's four rules is non-zero, and
//!    `CentroidTable::centroid_over` sums only over the blocks of the cell at hand (a
//!    one-input system's `CentroidTable::centroid` finds them from the fired terms). A rule of
//!    the cell may not have fired; its blocks then add exact zeros. The lanes are combined
//!    with the kernel's `combine_lanes`. Within a block the lanes are independent, so the
//!    loop has no serial chain of additions beyond the one per lane that the kernel has too.
//!    (A `const fn` cannot evaluate a gaussian's `exp`, so a centroid system with a gaussian
//!    output term takes the general path below.)
//!
//! A specialised module has three entry points: `cells` (steps 1–2, `None` when an input is
//! NaN), `infer_cells` (steps 3–5 on those cells, NaN on `None`) and `infer` (the two in turn).
//! The controller's step calls `cells` once for the systems whose inputs have the same
//! scalings and cell functions and are read from the same expressions — the three Δk systems
//! of Table 2 on `e` and `ec` — and `infer_cells` for each of them: the values are the ones
//! each `infer` would compute again (pure functions of the same inputs), so the saving costs no
//! bit.
//!
//! Each skipped quantity is exactly zero in the general evaluation, and adding or taking the
//! maximum with an exact zero does not change a `f64` partial sum (one that starts at +0 can
//! never become −0, since a rounded sum of non-zero values that cancels is +0). A term that
//! did not fire (strength 0) shapes to exactly 0 under min and product implication, so the
//! block loop needs no branch per term. Because min and product are monotone, the per-rule
//! maximum equals the kernel's per-term activation maximum bit for bit. The differential tests in
//! `tests/codegen_differential.rs` compare every system on dense grids and random inputs.
//!
//! Systems of any other shape get the general kernel with the system baked in as a `const`.

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};
use yawc_dsl::ir::{AndOp, Defuzzifier, FuzzySystem, Implication, Membership};
use yawc_runtime::kernels::fuzzy::{centroid_blocks, centroid_width, MembershipFn};

use crate::constants::{float, float_array};
use crate::namer::{Case, Namer};
use crate::Error;

/// The kernel's membership function for an IR term.
pub fn kernel_membership(m: &Membership) -> MembershipFn {
    match *m {
        Membership::Triangle { a, b, c } => MembershipFn::Triangle { a, b, c },
        Membership::Trapezoid { a, b, c, d } => MembershipFn::Trapezoid { a, b, c, d },
        Membership::Gaussian { mean, sigma } => MembershipFn::Gaussian { mean, sigma },
        Membership::ShoulderLeft { a, b } => MembershipFn::ShoulderLeft { a, b },
        Membership::ShoulderRight { a, b } => MembershipFn::ShoulderRight { a, b },
    }
}

/// A `MembershipFn` constant expression.
fn membership_const(m: &Membership) -> TokenStream {
    match *m {
        Membership::Triangle { a, b, c } => {
            let (a, b, c) = (float(a), float(b), float(c));
            quote!(MembershipFn::Triangle { a: #a, b: #b, c: #c })
        }
        Membership::Trapezoid { a, b, c, d } => {
            let (a, b, c, d) = (float(a), float(b), float(c), float(d));
            quote!(MembershipFn::Trapezoid { a: #a, b: #b, c: #c, d: #d })
        }
        Membership::Gaussian { mean, sigma } => {
            let (mean, sigma) = (float(mean), float(sigma));
            quote!(MembershipFn::Gaussian { mean: #mean, sigma: #sigma })
        }
        Membership::ShoulderLeft { a, b } => {
            let (a, b) = (float(a), float(b));
            quote!(MembershipFn::ShoulderLeft { a: #a, b: #b })
        }
        Membership::ShoulderRight { a, b } => {
            let (a, b) = (float(a), float(b));
            quote!(MembershipFn::ShoulderRight { a: #a, b: #b })
        }
    }
}

/// A membership function in words, for doc comments.
fn describe(m: &Membership) -> String {
    match *m {
        Membership::Triangle { a, b, c } => format!("triangle {a}, {b}, {c}"),
        Membership::Trapezoid { a, b, c, d } => format!("trapezoid {a}, {b}, {c}, {d}"),
        Membership::Gaussian { mean, sigma } => format!("gaussian mean {mean}, sigma {sigma}"),
        Membership::ShoulderLeft { a, b } => format!("left shoulder {a}, {b}"),
        Membership::ShoulderRight { a, b } => format!("right shoulder {a}, {b}"),
    }
}

/// The cell boundaries of a chain partition, or `None` when the terms are not a chain.
///
/// Terms `0..n` (n ≥ 2) form a chain when each has a peak `p_j` (triangle `b`, left shoulder
/// `a`, right shoulder `b`), the peaks strictly increase, every triangle is non-degenerate
/// (`a < b < c`) and every shoulder has `a < b`, a left shoulder comes only first and a right
/// shoulder only last, and each term is zero beyond its neighbours' peaks: its left foot is at
/// least `p_{j−1}` and its right foot at most `p_{j+1}`. Then on `[p_k, p_{k+1})` (the first
/// cell extended to −∞, the last to +∞) only terms `k` and `k + 1` can be non-zero: a term
/// further right has its left foot at or beyond `p_{k+1}`, where the kernel gives 0 for
/// `x < a`; a term further left has its right foot at or before `p_k`, where the kernel gives
/// 0 for `x ≥ c`. The returned boundaries are `p_1 … p_{n−2}`.
pub fn chain(terms: &[Membership]) -> Option<Vec<f64>> {
    let n = terms.len();
    if n < 2 {
        return None;
    }
    let mut peaks = Vec::with_capacity(n);
    let mut feet = Vec::with_capacity(n);
    for (j, term) in terms.iter().enumerate() {
        let (left, peak, right) = match *term {
            Membership::Triangle { a, b, c } if a < b && b < c => (a, b, c),
            Membership::ShoulderLeft { a, b } if j == 0 && a < b => (f64::NEG_INFINITY, a, b),
            Membership::ShoulderRight { a, b } if j == n - 1 && a < b => (a, b, f64::INFINITY),
            _ => return None,
        };
        if !(left.is_finite() || j == 0) || !(right.is_finite() || j == n - 1) {
            return None;
        }
        peaks.push(peak);
        feet.push((left, right));
    }
    for j in 0..n {
        if j + 1 < n && (peaks[j] >= peaks[j + 1] || feet[j].1 > peaks[j + 1]) {
            return None;
        }
        if j > 0 && feet[j].0 < peaks[j - 1] {
            return None;
        }
    }
    Some(peaks[1..n - 1].to_vec())
}

/// How the IR rules sit in the input-term grid, when they fill it exactly once in row-major
/// order (the order the text writes a table in).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grid {
    /// One input: rule `r` has term `r`.
    Line,
    /// Two inputs; `rows` is the input whose term selects the table row.
    Table { rows: usize },
}

/// The grid layout of `system`'s rules, or `None` if they do not fill a grid in order.
pub fn grid(system: &FuzzySystem) -> Option<Grid> {
    let sizes: Vec<usize> = system.inputs.iter().map(|i| i.terms.len()).collect();
    let outputs = system.output.terms.len();
    if system.rules.iter().any(|r| r.consequent >= outputs) {
        return None;
    }
    match sizes.as_slice() {
        [n] => {
            let fits = system.rules.len() == *n
                && system
                    .rules
                    .iter()
                    .enumerate()
                    .all(|(r, rule)| rule.antecedent == [r]);
            fits.then_some(Grid::Line)
        }
        [n0, n1] => {
            if system.rules.len() != n0 * n1 {
                return None;
            }
            let rows_first = system
                .rules
                .iter()
                .enumerate()
                .all(|(r, rule)| rule.antecedent == [r / n1, r % n1]);
            let rows_second = system
                .rules
                .iter()
                .enumerate()
                .all(|(r, rule)| rule.antecedent == [r % n0, r / n0]);
            if rows_first {
                Some(Grid::Table { rows: 0 })
            } else if rows_second {
                Some(Grid::Table { rows: 1 })
            } else {
                None
            }
        }
        _ => None,
    }
}

/// What the crate root must provide for the emitted systems.
#[derive(Debug, Default)]
pub struct Needs {
    /// The shared `activate` and `centroid` functions.
    pub centroid: bool,
    /// The shared `chain_position` function (every specialised system).
    pub chain: bool,
    /// Centroid tables, shared by every system with the same output universe,
    /// resolution and terms (the three Δk systems of Table 2 have one between them).
    pub samples: Vec<SharedSamples>,
    /// Inputs already emitted, for later inputs with the same range and partition or the
    /// same partition alone (the three Δk systems of Table 2 read `e` and `ec` through one pair
    /// of scalings, and every input of `adaptive` through one cell function).
    inputs: Vec<SharedInput>,
}

/// An input already emitted (by an earlier system or earlier in the same one): where its
/// scaling and its cell function are.
#[derive(Debug)]
struct SharedInput {
    /// The range, as raw bits: with the partition, what decides the scaling.
    range: [u64; 2],
    /// The universe and terms, as raw bits: what decides the cell function, terms and peaks.
    partition: Vec<u64>,
    scaling: Owned,
    cell: Owned,
}

/// An item of one system's module that later inputs may reuse: the module, the input it was
/// emitted for, and the item's name.
#[derive(Clone, Debug)]
struct Owned {
    module: Ident,
    input: String,
    ident: Ident,
}

/// One crate-root table of centroid samples.
#[derive(Debug)]
pub struct SharedSamples {
    /// The output universe, resolution and terms, as raw bits.
    key: Vec<u64>,
    ident: Ident,
    /// The `const` item itself.
    pub tokens: TokenStream,
}

/// The bits that decide a centroid sample table.
fn samples_key(universe: [f64; 2], resolution: u32, terms: &[Membership]) -> Vec<u64> {
    let mut key = vec![
        universe[0].to_bits(),
        universe[1].to_bits(),
        u64::from(resolution),
    ];
    for term in terms {
        let (tag, values): (u64, Vec<f64>) = match *term {
            Membership::Triangle { a, b, c } => (0, vec![a, b, c]),
            Membership::Trapezoid { a, b, c, d } => (1, vec![a, b, c, d]),
            Membership::Gaussian { mean, sigma } => (2, vec![mean, sigma]),
            Membership::ShoulderLeft { a, b } => (3, vec![a, b]),
            Membership::ShoulderRight { a, b } => (4, vec![a, b]),
        };
        key.push(tag);
        key.extend(values.iter().map(|v| v.to_bits()));
    }
    key
}

/// The emitted module of one fuzzy system, and the function to call it.
pub struct Emitted {
    pub module: Ident,
    pub tokens: TokenStream,
    /// For a specialised system, how `step` can share its input cells (`None`: call `infer`).
    pub cells: Option<Cells>,
}

/// A specialised system's `cells` function, as `step` uses it: two calls on the same input
/// expressions whose keys are equal compute the same cells, so `step` binds them once.
pub struct Cells {
    /// The scaling and the cell function of each input, by the module that owns them.
    pub key: String,
    /// The `step` local that holds them (named by the crate-root namer, so it is unique).
    pub local: Ident,
}

fn and_const(op: AndOp) -> TokenStream {
    match op {
        AndOp::Min => quote!(AndOp::Min),
        AndOp::Product => quote!(AndOp::Product),
    }
}

fn implication_const(op: Implication) -> TokenStream {
    match op {
        Implication::Min => quote!(Implication::Min),
        Implication::Product => quote!(Implication::Product),
    }
}

fn description_doc(system: &FuzzySystem) -> TokenStream {
    let mut lines = Vec::new();
    if !system.description.is_empty() {
        lines.push(system.description.clone());
        lines.push(String::new());
    }
    let and = match system.and {
        AndOp::Min => "min",
        AndOp::Product => "product",
    };
    let implication = match system.implication {
        Implication::Min => "min",
        Implication::Product => "product",
    };
    let defuzzifier = match system.defuzzifier {
        Defuzzifier::Centroid { resolution } => format!("centroid over {resolution} samples"),
        Defuzzifier::WeightedAverage => "weighted average".to_owned(),
    };
    lines.push(format!(
        "Fuzzy system `{}`: Mamdani, AND {and}, implication {implication}, aggregation max, {defuzzifier}.",
        system.name
    ));
    let docs = lines.iter().map(|l| {
        let l = if l.is_empty() {
            String::new()
        } else {
            format!(" {l}")
        };
        quote!(#[doc = #l])
    });
    quote!(#(#docs)*)
}

/// One fuzzy system as a module named by `namer` at the crate root.
pub fn fuzzy_module(
    system: &FuzzySystem,
    root: &mut Namer,
    needs: &mut Needs,
) -> Result<Emitted, Error> {
    let module = root.ident(&system.name, Case::Snake);
    let doc = description_doc(system);
    let mut names = Namer::new();
    for reserved in [
        "infer",
        "cells",
        "infer_cells",
        "input_cells",
        "SYSTEM",
        "AND",
        "IMPLICATION",
        "CENTROID",
        "CentroidTable",
        "RULES",
        "OUTPUT",
        "MembershipFn",
        "Scaling",
        "AndOp",
        "Implication",
        "FuzzySystem",
        "Defuzzifier",
    ] {
        names.reserve(reserved);
    }
    let args: Vec<Ident> = system
        .inputs
        .iter()
        .map(|i| names.ident(&i.name, Case::Snake))
        .collect();
    let chains: Option<Vec<Vec<f64>>> = system
        .inputs
        .iter()
        .map(|i| chain(&i.terms.iter().map(|t| t.membership).collect::<Vec<_>>()))
        .collect();
    // The centroid tables are computed by a `const fn`, which cannot evaluate a gaussian.
    let tabulable = match system.defuzzifier {
        Defuzzifier::Centroid { .. } => system
            .output
            .terms
            .iter()
            .all(|t| !matches!(t.membership, Membership::Gaussian { .. })),
        Defuzzifier::WeightedAverage => true,
    };
    let (body, cells) = match (grid(system), chains) {
        (Some(layout), Some(chains)) if tabulable => {
            needs.chain = true;
            if matches!(system.defuzzifier, Defuzzifier::Centroid { .. }) {
                needs.centroid = true;
            }
            let (body, key) = specialised(
                system, &module, layout, &chains, &args, &mut names, root, needs,
            )?;
            let local = root.ident(&format!("{}_cells", system.name), Case::Snake);
            (body, Some(Cells { key, local }))
        }
        _ => (general(system, &args, &mut names)?, None),
    };
    let tokens = quote! {
        #doc
        pub mod #module {
            #[allow(unused_imports)]
            use yawc_runtime::kernels::fuzzy::{affine, scale_input, AndOp, CentroidTable, Implication, MembershipFn, Scaling};
            #body
        }
    };
    Ok(Emitted {
        module,
        tokens,
        cells,
    })
}

fn scaling_const(range: [f64; 2], universe: [f64; 2]) -> TokenStream {
    let range = float_array(&range);
    let universe = float_array(&universe);
    quote!(Scaling { range: #range, universe: #universe })
}

/// Per input: its items (any of `Scaling`, terms, inner peaks and cell function it emits), and
/// the two names a system calls, each either in the system's own module or reused from an
/// earlier system's.
struct InputItems {
    items: TokenStream,
    scaling: Owned,
    cell: Owned,
}

impl InputItems {
    /// `(k, [μ_k, μ_(k+1)])` of the physical input `arg`, from inside `module`.
    fn cell(&self, arg: &Ident, module: &Ident) -> TokenStream {
        let path = |owned: &Owned| {
            let ident = &owned.ident;
            if owned.module == *module {
                quote!(#ident)
            } else {
                let owner = &owned.module;
                quote!(super::#owner::#ident)
            }
        };
        let (scaling, cell) = (path(&self.scaling), path(&self.cell));
        quote!(#cell(scale_input(#arg, &#scaling)))
    }
}

/// Input `k`'s `Scaling` constant, and its name.
fn scaling_items(system: &FuzzySystem, k: usize, names: &mut Namer) -> (TokenStream, Ident) {
    let input = &system.inputs[k];
    let scaling = names.ident(&input.name, Case::Screaming);
    let scaling_value = scaling_const(input.range, input.universe);
    let scaling_doc = format!(
        " Input `{}`: physical range [{}, {}] mapped onto the universe [{}, {}] and clamped.",
        input.name, input.range[0], input.range[1], input.universe[0], input.universe[1]
    );
    let items = quote! {
        #[doc = #scaling_doc]
        pub const #scaling: Scaling = #scaling_value;
    };
    (items, scaling)
}

/// Input `k`'s partition: its terms, inner peaks and cell function, and the cell function's
/// name.
fn partition_items(
    system: &FuzzySystem,
    k: usize,
    boundaries: &[f64],
    names: &mut Namer,
) -> (TokenStream, Ident) {
    let input = &system.inputs[k];
    let terms = names.ident(&format!("{}_terms", input.name), Case::Screaming);
    let peaks = names.ident(&format!("{}_peaks", input.name), Case::Screaming);
    let cell = names.ident(&format!("{}_cell", input.name), Case::Snake);
    let values = input.terms.iter().map(|t| membership_const(&t.membership));
    let n_terms = Literal::usize_unsuffixed(input.terms.len());
    let term_names = input
        .terms
        .iter()
        .map(|t| t.name.as_str())
        .collect::<Vec<_>>()
        .join(" ");
    let terms_doc = format!(
        " The terms of input `{}`, in order: {term_names}. They form a chain split at their \
         inner peaks (see `chain_position`).",
        input.name
    );
    let peaks_doc = format!(
        " The inner term peaks of input `{}`: cell `k` is `[p_k, p_(k+1))`, the first extended \
         to −∞ and the last to +∞.",
        input.name
    );
    let n_peaks = Literal::usize_unsuffixed(boundaries.len());
    let cell_fn = cell_function(&input.name, &cell, &terms, &peaks, boundaries.len());
    let boundaries = boundaries.iter().map(|&b| float(b));
    let items = quote! {
        #[doc = #terms_doc]
        pub const #terms: [MembershipFn; #n_terms] = [#(#values),*];
        #[doc = #peaks_doc]
        pub const #peaks: [f64; #n_peaks] = [#(#boundaries),*];
        #cell_fn
    };
    (items, cell)
}

/// The cell function of a chain input with `n_peaks` inner peaks (so `n_peaks + 2` terms):
/// `(k, [μ_k(x), μ_(k+1)(x)])` for the cell `k` that `chain_position` finds, one match arm per
/// cell naming its two terms. Each arm evaluates two constant terms with the kernel's
/// `MembershipFn::degree`, so the compiler folds each term's shape and corners into its
/// formula (a division by a unit width disappears) and the bits stay the kernel's.
fn cell_function(
    input: &str,
    cell: &Ident,
    terms: &Ident,
    peaks: &Ident,
    n_peaks: usize,
) -> TokenStream {
    let term_locals: Vec<Ident> = (0..n_peaks + 2).map(|j| format_ident!("t{}", j)).collect();
    let arms = (0..=n_peaks).map(|k| {
        let (index, first, second) = (
            Literal::usize_unsuffixed(k),
            &term_locals[k],
            &term_locals[k + 1],
        );
        quote!(#index => (#index, [#first.degree(x), #second.degree(x)]),)
    });
    let doc = format!(
        " The cell of input `{input}` at the scaled `x` and the memberships of its two terms: \
         `(k, [μ_k(x), μ_(k+1)(x)])`, every other term being exactly zero there. Every later \
         input with the same universe and terms uses it too."
    );
    // Inlined into `cells`: returned through memory, the cell's three words were stored one by
    // one and reloaded two at a time, which the processor cannot forward from the stores.
    quote! {
        #[doc = #doc]
        #[inline(always)]
        pub fn #cell(x: f64) -> (usize, [f64; 2]) {
            let [#(#term_locals),*] = #terms;
            match super::chain_position(x, &#peaks) {
                #(#arms)*
                k => (k, [0.0, 0.0]),
            }
        }
    }
}

/// The items of input `k` in `module`, reusing what earlier inputs emitted: an input with the
/// same range, universe and terms gives its scaling and cell function (no new items), and one
/// with the same universe and terms alone gives its cell function (only the scaling is new).
fn shared_input_items(
    system: &FuzzySystem,
    module: &Ident,
    k: usize,
    boundaries: &[f64],
    names: &mut Namer,
    needs: &mut Needs,
) -> InputItems {
    let input = &system.inputs[k];
    let terms: Vec<Membership> = input.terms.iter().map(|t| t.membership).collect();
    let partition = samples_key(input.universe, 0, &terms);
    let range = input.range.map(f64::to_bits);
    if let Some(shared) = needs
        .inputs
        .iter()
        .find(|i| i.range == range && i.partition == partition)
    {
        return InputItems {
            items: TokenStream::new(),
            scaling: shared.scaling.clone(),
            cell: shared.cell.clone(),
        };
    }
    let owned = |ident: Ident| Owned {
        module: module.clone(),
        input: input.name.clone(),
        ident,
    };
    let (mut items, scaling) = scaling_items(system, k, names);
    let cell = match needs.inputs.iter().find(|i| i.partition == partition) {
        Some(shared) => shared.cell.clone(),
        None => {
            let (partition_items, cell) = partition_items(system, k, boundaries, names);
            items.extend(partition_items);
            owned(cell)
        }
    };
    let items = InputItems {
        items,
        scaling: owned(scaling),
        cell,
    };
    needs.inputs.push(SharedInput {
        range,
        partition,
        scaling: items.scaling.clone(),
        cell: items.cell.clone(),
    });
    items
}

/// Output constants for the centroid: each term's index, and the crate-root `CentroidTable` of
/// the output partition (shared by every system with the same universe, resolution and terms),
/// which the runtime's `const fn` computes at compile time with the kernel's own sample points
/// and membership formulas.
fn centroid_items(
    system: &FuzzySystem,
    resolution: u32,
    names: &mut Namer,
    root: &mut Namer,
    needs: &mut Needs,
) -> (TokenStream, Vec<Ident>) {
    let output = &system.output;
    let mut items = TokenStream::new();
    let mut idents = Vec::new();
    // Only the index is code: the centroid reads the memberships from the table.
    for (index, term) in output.terms.iter().enumerate() {
        let ident = names.ident(&term.name, Case::Screaming);
        let index_lit = Literal::usize_unsuffixed(index);
        let doc = format!(
            " Output term `{}` of `{}` (its index): {}.",
            term.name,
            output.name,
            describe(&term.membership)
        );
        items.extend(quote! {
            #[doc = #doc]
            const #ident: usize = #index_lit;
        });
        idents.push(ident);
    }
    let kernels: Vec<MembershipFn> = output
        .terms
        .iter()
        .map(|t| kernel_membership(&t.membership))
        .collect();
    let table_type = {
        let blocks = Literal::usize_unsuffixed(centroid_blocks(resolution));
        let width =
            Literal::usize_unsuffixed(centroid_width(&kernels, output.universe, resolution));
        let n_terms = Literal::usize_unsuffixed(kernels.len());
        quote!(CentroidTable<#blocks, #width, #n_terms>)
    };
    let terms: Vec<Membership> = output.terms.iter().map(|t| t.membership).collect();
    let key = samples_key(output.universe, resolution, &terms);
    let shared = match needs.samples.iter().find(|s| s.key == key) {
        Some(existing) => existing.ident.clone(),
        None => {
            let ident = root.ident(
                &format!("{}_{}_centroid", system.name, output.name),
                Case::Screaming,
            );
            let names = output
                .terms
                .iter()
                .enumerate()
                .map(|(t, term)| format!("{t} {}", term.name))
                .collect::<Vec<_>>()
                .join(", ");
            let doc = format!(
                " Centroid table of the output universe [{}, {}] with terms {names} \
                 ({resolution} samples, midpoint rule), computed at compile time. Shared by \
                 every system with this output partition. Tens of thousands of samples take \
                 the compiler's constant evaluation long enough for its lint against endless \
                 loops to stop the build, so that lint is allowed here: the evaluation is \
                 bounded by the resolution.",
                output.universe[0], output.universe[1]
            );
            let values = terms.iter().map(membership_const);
            let universe = float_array(&output.universe);
            let resolution = Literal::u32_unsuffixed(resolution);
            needs.samples.push(SharedSamples {
                key,
                ident: ident.clone(),
                tokens: quote! {
                    #[doc = #doc]
                    #[allow(long_running_const_eval)]
                    const #ident: #table_type = CentroidTable::new(&[#(#values),*], #universe, #resolution);
                },
            });
            ident
        }
    };
    items.extend(quote! {
        /// The centroid's table (shared with every system of the same output partition).
        const CENTROID: &#table_type = &super::#shared;
    });
    (items, idents)
}

/// Output constants for the weighted average: each term's centre.
fn centre_items(system: &FuzzySystem, names: &mut Namer) -> (TokenStream, Vec<Ident>) {
    let mut items = TokenStream::new();
    let mut idents = Vec::new();
    for term in &system.output.terms {
        let ident = names.ident(&term.name, Case::Screaming);
        let centre = float(kernel_membership(&term.membership).centre());
        let doc = format!(
            " Centre of output term `{}` of `{}` (the weighted average's c_r).",
            term.name, system.output.name
        );
        items.extend(quote! {
            #[doc = #doc]
            const #ident: f64 = #centre;
        });
        idents.push(ident);
    }
    (items, idents)
}

/// The specialised module body (see the module docs), and the key of its input cells ([`Cells`]).
#[allow(clippy::too_many_arguments)]
fn specialised(
    system: &FuzzySystem,
    module: &Ident,
    layout: Grid,
    chains: &[Vec<f64>],
    args: &[Ident],
    names: &mut Namer,
    root: &mut Namer,
    needs: &mut Needs,
) -> Result<(TokenStream, String), Error> {
    let inputs: Vec<InputItems> = (0..system.inputs.len())
        .map(|k| shared_input_items(system, module, k, &chains[k], names, needs))
        .collect();
    let output = &system.output;
    let output_scaling = scaling_const(output.range, output.universe);
    let output_doc = format!(
        " Output `{}`: universe [{}, {}] mapped onto the physical range [{}, {}].",
        output.name, output.universe[0], output.universe[1], output.range[0], output.range[1]
    );
    let and = and_const(system.and);
    let implication = implication_const(system.implication);
    let mut items = TokenStream::new();
    for input in &inputs {
        items.extend(input.items.clone());
    }
    items.extend(quote! {
        #[doc = #output_doc]
        pub const OUTPUT: Scaling = #output_scaling;
    });
    if let Grid::Table { .. } = layout {
        items.extend(quote! {
            /// Rule strength: AND of the antecedent memberships.
            const AND: AndOp = #and;
        });
    }
    let centroid = match system.defuzzifier {
        Defuzzifier::Centroid { resolution } => Some(resolution),
        Defuzzifier::WeightedAverage => None,
    };
    let (cell_type, term_idents) = match centroid {
        Some(resolution) => {
            let (tokens, idents) = centroid_items(system, resolution, names, root, needs);
            items.extend(tokens);
            items.extend(quote! {
                /// Implication: how a rule's strength shapes its consequent term.
                const IMPLICATION: Implication = #implication;
            });
            (quote!(usize), idents)
        }
        None => {
            let (tokens, idents) = centre_items(system, names);
            items.extend(tokens);
            (quote!(f64), idents)
        }
    };
    let cell_item = |t: &Ident| quote!(#t);
    // The table in the text's layout: `RULES[row term][column term]`.
    let consequent = |rule: usize| &term_idents[system.rules[rule].consequent];
    let (table_type, table_value, table_doc) = match layout {
        Grid::Line => {
            let n = Literal::usize_unsuffixed(system.rules.len());
            let cells = (0..system.rules.len()).map(|r| cell_item(consequent(r)));
            (
                quote!([#cell_type; #n]),
                quote!([#(#cells),*]),
                format!(
                    " The rule table: the consequent for each term of `{}`.",
                    system.inputs[0].name
                ),
            )
        }
        Grid::Table { rows } => {
            let columns = 1 - rows;
            let (n_rows, n_cols) = (
                system.inputs[rows].terms.len(),
                system.inputs[columns].terms.len(),
            );
            let rows_tokens = (0..n_rows).map(|i| {
                let cells = (0..n_cols).map(|j| cell_item(consequent(i * n_cols + j)));
                quote!([#(#cells),*])
            });
            let (nr, nc) = (
                Literal::usize_unsuffixed(n_rows),
                Literal::usize_unsuffixed(n_cols),
            );
            let doc = format!(
                " The rule table as written (Tables 1–2 layout): rows are the terms of `{}`, columns the terms of `{}`, cells the consequent term of `{}`.",
                system.inputs[rows].name, system.inputs[columns].name, output.name
            );
            (
                quote!([[#cell_type; #nc]; #nr]),
                quote!([#(#rows_tokens),*]),
                doc,
            )
        }
    };
    items.extend(quote! {
        #[doc = #table_doc]
        const RULES: #table_type = #table_value;
    });

    // `cells`, and the body of `infer_cells`.
    let nan_checks = args.iter().map(|a| quote!(#a.is_nan()));
    let cell_exprs = inputs
        .iter()
        .enumerate()
        .map(|(k, input)| input.cell(&args[k], module));
    let n_inputs = Literal::usize_unsuffixed(args.len());
    let cells_type = quote!(Option<[(usize, [f64; 2]); #n_inputs]>);
    let cells_doc = format!(
        " The cell of each input of `{}` and the memberships of its two terms, as `infer` \
         computes them; `None` if any input is NaN. Systems whose inputs have the same scalings \
         and cell functions get the same cells from the same inputs: the controller's step \
         computes them once for those it calls on the same expressions.",
        system.name
    );
    let cells_fn = quote! {
        #[doc = #cells_doc]
        pub fn cells(#(#args: f64),*) -> #cells_type {
            if #(#nan_checks)||* {
                return None;
            }
            Some([#(#cell_exprs),*])
        }
    };
    let cell_locals: Vec<(Ident, Ident)> = (0..args.len())
        .map(|k| (format_ident!("k{}", k), format_ident!("mu{}", k)))
        .collect();
    let patterns = cell_locals.iter().map(|(k, mu)| quote!((#k, #mu)));
    let mut body = quote! {
        let Some([#(#patterns),*]) = input_cells else {
            return f64::NAN;
        };
    };
    // The fired rules, in rule order (row-major in the table), with their strengths: emitted
    // one by one where the system has no `fire` helper (a one-input table, or weighted average).
    let fired = || {
        let mut fired = Vec::new();
        match layout {
            Grid::Line => {
                let (k0, m0) = &cell_locals[0];
                for a in 0..2usize {
                    let a_lit = Literal::usize_unsuffixed(a);
                    let index = if a == 0 { quote!(#k0) } else { quote!(#k0 + 1) };
                    fired.push((quote!(#m0[#a_lit]), quote!(RULES.get(#index))));
                }
            }
            Grid::Table { rows } => {
                let columns = 1 - rows;
                let (kr, _) = &cell_locals[rows];
                let (kc, _) = &cell_locals[columns];
                let (m0, m1) = (&cell_locals[0].1, &cell_locals[1].1);
                for r in 0..2usize {
                    for c in 0..2usize {
                        let row = if r == 0 { quote!(#kr) } else { quote!(#kr + 1) };
                        let column = if c == 0 { quote!(#kc) } else { quote!(#kc + 1) };
                        // Strength folds the inputs in input order: AND(μ_input0, μ_input1).
                        let (t0, t1) = if rows == 0 { (r, c) } else { (c, r) };
                        let (t0, t1) =
                            (Literal::usize_unsuffixed(t0), Literal::usize_unsuffixed(t1));
                        fired.push((
                            quote!(AND.apply(#m0[#t0], #m1[#t1])),
                            quote!(RULES.get(#row).and_then(|row| row.get(#column))),
                        ));
                    }
                }
            }
        }
        fired
    };
    let universe_range = quote!(OUTPUT.universe, OUTPUT.range);
    match (centroid, layout) {
        (Some(_), Grid::Table { rows }) => {
            // A rule's strength folds the inputs in input order: AND(μ_input0, μ_input1).
            let columns = 1 - rows;
            let ((kr, mr), (kc, mc)) = (&cell_locals[rows], &cell_locals[columns]);
            let and = if rows == 0 {
                quote!(|row, column| AND.apply(row, column))
            } else {
                quote!(|row, column| AND.apply(column, row))
            };
            let n_terms = Literal::usize_unsuffixed(output.terms.len());
            let (n_rows, n_cols) = (
                Literal::usize_unsuffixed(system.inputs[rows].terms.len()),
                Literal::usize_unsuffixed(system.inputs[columns].terms.len()),
            );
            items.extend(quote! {
                /// The centroid blocks `[first, end)` each input cell (row, column) can make
                /// non-zero: those of its up to four rules' consequents, computed at compile time.
                const BLOCKS: [[(usize, usize); #n_cols]; #n_rows] = CENTROID.cell_ranges(&RULES);
            });
            // A cell past the table (never given by the cell functions) sums every block.
            body.extend(quote! {
                let activation: [f64; #n_terms] = super::fire(&RULES, (#kr, #mr), (#kc, #mc), #and);
                let blocks = BLOCKS
                    .get(#kr)
                    .and_then(|row| row.get(#kc))
                    .copied()
                    .unwrap_or((0, CENTROID.blocks.len()));
                let crisp = CENTROID.centroid_over(&activation, IMPLICATION, blocks);
                affine(crisp, #universe_range)
            });
        }
        (Some(_), Grid::Line) => {
            let n_terms = Literal::usize_unsuffixed(output.terms.len());
            let mut activations = TokenStream::new();
            for (strength, lookup) in &fired() {
                activations.extend(quote! {
                    if let Some(&term) = #lookup {
                        super::activate(&mut activation, term, #strength);
                    }
                });
            }
            body.extend(quote! {
                let mut activation = [0.0; #n_terms];
                #activations
                let crisp = CENTROID.centroid(&activation, IMPLICATION);
                affine(crisp, #universe_range)
            });
        }
        (None, _) => {
            let mut sums = TokenStream::new();
            for (strength, lookup) in &fired() {
                sums.extend(quote! {
                    let strength = #strength;
                    if let Some(&centre) = #lookup {
                        weighted_sum += strength * centre;
                        weight_total += strength;
                    }
                });
            }
            body.extend(quote! {
                let mut weighted_sum = 0.0;
                let mut weight_total = 0.0;
                #sums
                let crisp = if weight_total > 0.0 {
                    weighted_sum / weight_total
                } else {
                    0.5 * (OUTPUT.universe[0] + OUTPUT.universe[1])
                };
                affine(crisp, #universe_range)
            });
        }
    }
    let mut infer_doc = format!(
        " Evaluates `{}` on physical inputs; NaN if any input is NaN (the caller's fallback \
         catches it). Only the terms and rules that can be non-zero are evaluated.",
        system.name
    );
    for (input, items) in system.inputs.iter().zip(&inputs) {
        let (scaling, cell) = (&items.scaling, &items.cell);
        let own = |owned: &Owned| owned.module == *module && owned.input == input.name;
        if !own(scaling) {
            infer_doc.push_str(&format!(
                " Input `{}` has the range, universe and terms of input `{}` of `{}` and uses \
                 its scaling",
                input.name, scaling.input, scaling.module
            ));
            if cell.module != scaling.module || cell.input != scaling.input {
                infer_doc.push_str(&format!(
                    ", and the cell function of input `{}` of `{}`",
                    cell.input, cell.module
                ));
            }
            infer_doc.push('.');
        } else if !own(cell) {
            infer_doc.push_str(&format!(
                " Input `{}` has the universe and terms of input `{}` of `{}` and uses its cell \
                 function (terms and peaks).",
                input.name, cell.input, cell.module
            ));
        }
    }
    let infer_cells_doc = format!(
        " Evaluates `{}` on the input cells `cells` gives (NaN when it gives none).",
        system.name
    );
    let key = inputs
        .iter()
        .map(|input| {
            let (scaling, cell) = (&input.scaling, &input.cell);
            format!(
                "{}::{} {}::{}",
                scaling.module, scaling.ident, cell.module, cell.ident
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    let tokens = quote! {
        #items
        #cells_fn
        #[doc = #infer_cells_doc]
        pub fn infer_cells(input_cells: #cells_type) -> f64 {
            #body
        }
        #[doc = #infer_doc]
        pub fn infer(#(#args: f64),*) -> f64 {
            infer_cells(cells(#(#args),*))
        }
    };
    Ok((tokens, key))
}

/// The general module body: the system as a kernel `FuzzySystem` constant.
fn general(system: &FuzzySystem, args: &[Ident], names: &mut Namer) -> Result<TokenStream, Error> {
    let too_big = |what: &str| Error::Emit {
        strategy: system.name.clone(),
        message: format!(
            "fuzzy system `{}` has more {what} than the kernel's u16 indices hold",
            system.name
        ),
    };
    let scalings = system
        .inputs
        .iter()
        .map(|i| scaling_const(i.range, i.universe));
    let mut offsets = Vec::new();
    let mut input_terms = Vec::new();
    for input in &system.inputs {
        offsets.push(input_terms.len());
        input_terms.extend(input.terms.iter().map(|t| membership_const(&t.membership)));
    }
    let output_terms: Vec<TokenStream> = system
        .output
        .terms
        .iter()
        .map(|t| membership_const(&t.membership))
        .collect();
    let mut antecedents = Vec::new();
    let mut consequents = Vec::new();
    for rule in &system.rules {
        for (k, &term) in rule.antecedent.iter().enumerate() {
            let index = u16::try_from(offsets.get(k).copied().unwrap_or(0) + term)
                .map_err(|_| too_big("terms"))?;
            antecedents.push(Literal::u16_unsuffixed(index));
        }
        let consequent = u16::try_from(rule.consequent).map_err(|_| too_big("output terms"))?;
        consequents.push(Literal::u16_unsuffixed(consequent));
    }
    let n_inputs = Literal::usize_unsuffixed(system.inputs.len());
    let n_terms = Literal::usize_unsuffixed(input_terms.len());
    let n_out = Literal::usize_unsuffixed(output_terms.len());
    let n_ante = Literal::usize_unsuffixed(antecedents.len());
    let n_rules = Literal::usize_unsuffixed(consequents.len());
    let output = scaling_const(system.output.range, system.output.universe);
    let and = and_const(system.and);
    let implication = implication_const(system.implication);
    let defuzzifier = match system.defuzzifier {
        Defuzzifier::Centroid { resolution } => {
            let resolution = Literal::u32_unsuffixed(resolution);
            quote!(yawc_runtime::kernels::fuzzy::Defuzzifier::Centroid { resolution: #resolution })
        }
        Defuzzifier::WeightedAverage => {
            quote!(yawc_runtime::kernels::fuzzy::Defuzzifier::WeightedAverage)
        }
    };
    names.reserve("INPUTS");
    Ok(quote! {
        const INPUTS: [Scaling; #n_inputs] = [#(#scalings),*];
        const INPUT_TERMS: [MembershipFn; #n_terms] = [#(#input_terms),*];
        const OUTPUT_TERMS: [MembershipFn; #n_out] = [#(#output_terms),*];
        /// Rule antecedents, row-major: one index into `INPUT_TERMS` per input.
        const ANTECEDENTS: [u16; #n_ante] = [#(#antecedents),*];
        /// Rule consequents: one index into `OUTPUT_TERMS` per rule.
        const CONSEQUENTS: [u16; #n_rules] = [#(#consequents),*];
        /// The whole system for the runtime's general inference kernel.
        pub const SYSTEM: yawc_runtime::kernels::fuzzy::FuzzySystem<'static> =
            yawc_runtime::kernels::fuzzy::FuzzySystem {
                inputs: &INPUTS,
                input_terms: &INPUT_TERMS,
                output: #output,
                output_terms: &OUTPUT_TERMS,
                antecedents: &ANTECEDENTS,
                consequents: &CONSEQUENTS,
                and: #and,
                implication: #implication,
                defuzzifier: #defuzzifier,
            };
        /// Evaluates the system with the general kernel; NaN if any input is NaN.
        pub fn infer(#(#args: f64),*) -> f64 {
            let mut activation = [0.0; #n_out];
            yawc_runtime::kernels::fuzzy::evaluate(&SYSTEM, &[#(#args),*], &mut activation)
        }
    })
}

/// The crate-root cell search shared by every specialised system's inputs (see [`chain`]).
pub fn chain_support() -> TokenStream {
    quote! {
        /// The index `k` of the first of the two adjacent terms of a chain partition that can be
        /// non-zero at the scaled input `x`: cell `k` is `[p_k, p_(k+1))` of the inner peaks
        /// (the first extended to −∞, the last to +∞), and every other term is exactly zero
        /// there. Each input's cell function evaluates the two terms of its cell.
        fn chain_position<const M: usize>(x: f64, peaks: &[f64; M]) -> usize {
            peaks.iter().position(|p| x < *p).unwrap_or(M)
        }
    }
}

/// The crate-root items shared by every specialised centroid system.
pub fn centroid_support() -> TokenStream {
    quote! {
        use yawc_runtime::kernels::fuzzy::{CentroidTable, MembershipFn};

        /// Aggregation into a term's activation: the largest strength of its fired rules.
        fn activate<const T: usize>(activation: &mut [f64; T], term: usize, strength: f64) {
            if let Some(slot) = activation.get_mut(term) {
                *slot = if *slot > strength { *slot } else { strength };
            }
        }

        /// The activation of every output term from the (at most four) fired rules of a
        /// two-input rule table: the rule in cell `(k_row + r, k_column + c)` fires with
        /// `and(μ_row[r], μ_column[c])`, aggregated by max per consequent term. Inlined into
        /// each system, where the rule table and the AND are constants.
        #[inline]
        fn fire<const R: usize, const C: usize, const T: usize>(
            rules: &[[usize; C]; R],
            (k_row, mu_row): (usize, [f64; 2]),
            (k_column, mu_column): (usize, [f64; 2]),
            and: impl Fn(f64, f64) -> f64,
        ) -> [f64; T] {
            let mut activation = [0.0; T];
            for (r, row) in mu_row.iter().enumerate() {
                for (c, column) in mu_column.iter().enumerate() {
                    if let Some(&term) = rules.get(k_row + r).and_then(|cells| cells.get(k_column + c)) {
                        activate(&mut activation, term, and(*row, *column));
                    }
                }
            }
            activation
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::uniform_terms;

    fn memberships(terms: &[yawc_dsl::ir::Term]) -> Vec<Membership> {
        terms.iter().map(|t| t.membership).collect()
    }

    #[test]
    fn a_uniform_partition_is_a_chain_split_at_its_inner_peaks() {
        let boundaries = chain(&memberships(&uniform_terms(-3.0, 3.0))).expect("a chain");
        assert_eq!(boundaries, vec![-2.0, -1.0, 0.0, 1.0, 2.0]);
    }

    #[test]
    fn overlapping_or_degenerate_terms_are_not_a_chain() {
        let gaussian = [
            Membership::ShoulderLeft { a: -1.0, b: 0.0 },
            Membership::Gaussian {
                mean: 0.0,
                sigma: 0.3,
            },
            Membership::ShoulderRight { a: 0.0, b: 1.0 },
        ];
        assert_eq!(chain(&gaussian), None);
        // A triangle reaching past its neighbour's peak overlaps three terms at once.
        let wide = [
            Membership::ShoulderLeft { a: -1.0, b: 0.0 },
            Membership::Triangle {
                a: -1.0,
                b: 0.0,
                c: 2.0,
            },
            Membership::ShoulderRight { a: 0.0, b: 1.0 },
        ];
        assert_eq!(chain(&wide), None);
        // A vertical edge (a = b) is 1 at its foot, where the chain argument needs 0.
        let vertical = [
            Membership::Triangle {
                a: -1.0,
                b: -1.0,
                c: 0.0,
            },
            Membership::Triangle {
                a: -1.0,
                b: 0.0,
                c: 1.0,
            },
        ];
        assert_eq!(chain(&vertical), None);
        // A right shoulder anywhere but last is unbounded to the right.
        let misplaced = [
            Membership::ShoulderRight { a: -1.0, b: 0.0 },
            Membership::Triangle {
                a: -1.0,
                b: 0.0,
                c: 1.0,
            },
        ];
        assert_eq!(chain(&misplaced), None);
        assert_eq!(
            chain(&[Membership::Triangle {
                a: 0.0,
                b: 1.0,
                c: 2.0
            }]),
            None
        );
    }

    #[test]
    fn on_each_cell_only_its_two_terms_are_non_zero() {
        let terms = memberships(&uniform_terms(-0.1, 0.1));
        let boundaries = chain(&terms).expect("a chain");
        let kernels: Vec<MembershipFn> = terms.iter().map(kernel_membership).collect();
        for i in -1100..=1100 {
            let x = f64::from(i) * 1e-4;
            let cell = boundaries.iter().take_while(|&&b| x >= b).count();
            for (j, k) in kernels.iter().enumerate() {
                if j != cell && j != cell + 1 {
                    assert_eq!(k.degree(x), 0.0, "term {j} at {x} (cell {cell})");
                }
            }
        }
    }

    #[test]
    fn rule_grids_are_recognised_in_either_orientation() {
        let strategy = crate::testing::paper_like();
        // The correction table is written rows = μ (input 1), the Δk tables rows = e (input 0).
        assert_eq!(grid(&strategy.fuzzy[0]), Some(Grid::Table { rows: 1 }));
        assert_eq!(grid(&strategy.fuzzy[1]), Some(Grid::Table { rows: 0 }));
        let mut holes = strategy.fuzzy[1].clone();
        holes.rules.pop();
        assert_eq!(grid(&holes), None);
        let mut shuffled = strategy.fuzzy[1].clone();
        shuffled.rules.swap(0, 1);
        assert_eq!(grid(&shuffled), None);
    }
}
