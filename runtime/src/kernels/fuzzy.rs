//! Mamdani fuzzy inference (paper Tables 1–2): membership functions, scaling, rules, defuzzifiers.
//!
//! The semantics follow fuzzylite so results can be cross-checked against mainstream tools:
//!
//! 1. every physical input is mapped affinely from its `range` onto its `universe` and clamped
//!    to the universe ([`scale_input`]);
//! 2. a rule's firing strength is the AND ([`AndOp`], min or product) of its antecedent
//!    memberships, folded left to right starting from 1;
//! 3. implication ([`Implication`], min or product) shapes the consequent term by the strength;
//!    aggregation is max. Because min and product are monotone in the strength, the aggregated
//!    membership at `x` is `max_t imp(a_t, μ_t(x))` with `a_t` the largest strength of the rules
//!    whose consequent is term `t` — exactly (not approximately) the per-rule maximum;
//! 4. the defuzzifier is [`Defuzzifier::Centroid`] (midpoint rule over `resolution` samples,
//!    `x_i = lo + (i + ½)·dx`, `dx = (hi − lo) / resolution`, as fuzzylite does; the two sums
//!    are taken in the fixed order of [`CENTROID_LANES`]) or
//!    [`Defuzzifier::WeightedAverage`] (`Σ wᵣ cᵣ / Σ wᵣ` over every rule, `cᵣ` the
//!    [`MembershipFn::centre`] of its consequent term);
//! 5. when no rule fires (zero total weight or area) the crisp value is the centre of the output
//!    universe;
//! 6. the crisp value is mapped affinely from the output universe onto the output `range`.
//!
//! A NaN input makes the output NaN (so the caller's non-finite check sees it); infinite inputs
//! are clamped to the universe like any other out-of-range value.

/// A membership function; mirrors `yawc_dsl::ir::Membership` (the core cannot depend on it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MembershipFn {
    /// Rises from `a` to a peak of 1 at `b`, falls to 0 at `c` (`a ≤ b ≤ c`).
    Triangle { a: f64, b: f64, c: f64 },
    /// Rises from `a` to `b`, 1 on `[b, c]`, falls to 0 at `d`.
    Trapezoid { a: f64, b: f64, c: f64, d: f64 },
    /// `exp(−(x − mean)² / (2 sigma²))`.
    Gaussian { mean: f64, sigma: f64 },
    /// 1 for `x ≤ a`, falls linearly to 0 at `b`, 0 beyond.
    ShoulderLeft { a: f64, b: f64 },
    /// 0 for `x ≤ a`, rises linearly to 1 at `b`, 1 beyond.
    ShoulderRight { a: f64, b: f64 },
}

impl MembershipFn {
    /// The degree of membership of `x`, in `[0, 1]` (fuzzylite's formulas).
    #[inline]
    pub fn degree(&self, x: f64) -> f64 {
        match self.piecewise_degree(x) {
            Some(degree) => degree,
            None => match *self {
                MembershipFn::Gaussian { mean, sigma } => {
                    let z = x - mean;
                    libm::exp(-(z * z) / (2.0 * sigma * sigma))
                }
                _ => 0.0,
            },
        }
    }

    /// [`MembershipFn::degree`] of a piecewise-linear term (every shape but the gaussian, whose
    /// `exp` a `const fn` cannot evaluate: `None`). The same formulas, so the same bits, at
    /// compile time or at run time.
    #[inline]
    pub const fn piecewise_degree(&self, x: f64) -> Option<f64> {
        Some(match *self {
            MembershipFn::Triangle { a, b, c } => {
                if x < a || x > c {
                    0.0
                } else if x == b {
                    1.0
                } else if x < b {
                    (x - a) / (b - a)
                } else {
                    (c - x) / (c - b)
                }
            }
            MembershipFn::Trapezoid { a, b, c, d } => {
                if x < a || x > d {
                    0.0
                } else if x < b {
                    (x - a) / (b - a)
                } else if x <= c {
                    1.0
                } else if x < d {
                    (d - x) / (d - c)
                } else {
                    0.0
                }
            }
            MembershipFn::Gaussian { .. } => return None,
            MembershipFn::ShoulderLeft { a, b } => {
                if x <= a {
                    1.0
                } else if x >= b {
                    0.0
                } else {
                    (b - x) / (b - a)
                }
            }
            MembershipFn::ShoulderRight { a, b } => {
                if x <= a {
                    0.0
                } else if x >= b {
                    1.0
                } else {
                    (x - a) / (b - a)
                }
            }
        })
    }

    /// The representative value used by `weighted_average`: a triangle's peak, the middle of a
    /// trapezoid's plateau, a gaussian's mean, a shoulder's corner (where it reaches 1).
    pub fn centre(&self) -> f64 {
        match *self {
            MembershipFn::Triangle { b, .. } => b,
            MembershipFn::Trapezoid { b, c, .. } => 0.5 * (b + c),
            MembershipFn::Gaussian { mean, .. } => mean,
            MembershipFn::ShoulderLeft { a, .. } => a,
            MembershipFn::ShoulderRight { b, .. } => b,
        }
    }
}

/// How antecedent memberships combine into a rule's firing strength.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AndOp {
    Min,
    Product,
}

/// How a rule's firing strength shapes its consequent term.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Implication {
    Min,
    Product,
}

/// How the aggregated output set becomes one crisp value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Defuzzifier {
    /// Midpoint rule over `resolution` samples of the output universe.
    Centroid { resolution: u32 },
    /// `Σ wᵣ cᵣ / Σ wᵣ` over every rule, `cᵣ` the centre of its consequent term.
    WeightedAverage,
}

/// Physical range and normalised universe of one input or output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scaling {
    /// Physical `[lo, hi]`.
    pub range: [f64; 2],
    /// Normalised `[lo, hi]`, `lo < hi`.
    pub universe: [f64; 2],
}

/// A Mamdani system with one output, as plain borrowed data (const-constructible with
/// `'static` slices, or borrowed from the interpreter's owned tables).
///
/// Terms of all inputs are concatenated in `input_terms`; a rule's antecedent holds, for each
/// input in order, an index into `input_terms`. `antecedents` is row-major:
/// `antecedents[r * inputs.len() + k]` is rule `r`'s term for input `k`.
#[derive(Clone, Copy, Debug)]
pub struct FuzzySystem<'a> {
    pub inputs: &'a [Scaling],
    pub input_terms: &'a [MembershipFn],
    pub output: Scaling,
    pub output_terms: &'a [MembershipFn],
    pub antecedents: &'a [u16],
    /// One index into `output_terms` per rule.
    pub consequents: &'a [u16],
    pub and: AndOp,
    pub implication: Implication,
    pub defuzzifier: Defuzzifier,
}

/// Affine map of `x` from `from` onto `to`; the identity (bit for bit) when `from == to`.
///
/// The slope `(to₁ − to₀) / (from₁ − from₀)` is one quotient of the two spans, so that with
/// constant spans (every generated controller's) it folds to a constant at compile time and
/// the map is a subtraction, a multiplication and an addition: no division waits at the end of
/// each fuzzy system's centroid. The interpreter evaluates the same expression.
#[inline]
pub fn affine(x: f64, from: [f64; 2], to: [f64; 2]) -> f64 {
    if from == to {
        x
    } else {
        to[0] + (x - from[0]) * ((to[1] - to[0]) / (from[1] - from[0]))
    }
}

/// `x` clamped to `[lo, hi]`; NaN stays NaN.
#[inline]
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// Step 1: a physical input mapped onto its universe and clamped to it.
#[inline]
pub fn scale_input(x: f64, scaling: &Scaling) -> f64 {
    let u = scaling.universe;
    clamp(affine(x, scaling.range, u), u[0], u[1])
}

/// The larger of two numbers; `b` if either is NaN-free and `a` is not greater.
#[inline]
fn max(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

#[inline]
fn min(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

impl AndOp {
    #[inline]
    pub fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            AndOp::Min => min(a, b),
            AndOp::Product => a * b,
        }
    }
}

impl Implication {
    #[inline]
    pub fn apply(self, strength: f64, membership: f64) -> f64 {
        match self {
            Implication::Min => min(strength, membership),
            Implication::Product => strength * membership,
        }
    }
}

/// Evaluates `system` on physical `inputs` (one per system input, in order).
///
/// `activation` is scratch space of at least `system.output_terms.len()` entries (the
/// per-term aggregated strength); it is overwritten. Missing indices (malformed data) count as
/// zero membership, never a panic. See the module docs for the operation order.
pub fn evaluate(system: &FuzzySystem<'_>, inputs: &[f64], activation: &mut [f64]) -> f64 {
    let n_inputs = system.inputs.len();
    for x in inputs.iter().take(n_inputs) {
        if x.is_nan() {
            return f64::NAN;
        }
    }
    for a in activation.iter_mut() {
        *a = 0.0;
    }
    let universe = system.output.universe;
    let mut weighted_sum = 0.0;
    let mut weight_total = 0.0;
    for (r, &consequent) in system.consequents.iter().enumerate() {
        let mut strength = 1.0;
        for k in 0..n_inputs {
            let degree = match (
                system.antecedents.get(r * n_inputs + k),
                system.inputs.get(k),
                inputs.get(k),
            ) {
                (Some(&term), Some(scaling), Some(&x)) => system
                    .input_terms
                    .get(term as usize)
                    .map_or(0.0, |m| m.degree(scale_input(x, scaling))),
                _ => 0.0,
            };
            strength = system.and.apply(strength, degree);
        }
        if let Some(slot) = activation.get_mut(consequent as usize) {
            *slot = max(*slot, strength);
        }
        if let Some(term) = system.output_terms.get(consequent as usize) {
            weighted_sum += strength * term.centre();
            weight_total += strength;
        }
    }
    let crisp = match system.defuzzifier {
        Defuzzifier::WeightedAverage => {
            if weight_total > 0.0 {
                weighted_sum / weight_total
            } else {
                0.5 * (universe[0] + universe[1])
            }
        }
        Defuzzifier::Centroid { resolution } => centroid(system, activation, universe, resolution),
    };
    affine(crisp, universe, system.output.range)
}

/// Number of partial sums the centroid keeps for each of its two sums (moment and area).
///
/// This fixes the summation order, which is part of the semantics every implementation shares
/// (the interpreter through [`evaluate`], generated controllers through their own specialised
/// loops) so that they agree bit for bit: sample `i` (counted from 0 over the whole universe)
/// is added to partial sum `i % CENTROID_LANES`, the partial sums are added in sample order
/// within each lane, and the lanes are combined by [`combine_lanes`]. Independent partial sums
/// let a processor overlap the additions instead of waiting for each one in turn; a sample
/// whose aggregated membership is exactly zero adds exactly zero to its lane, so an
/// implementation may skip it.
pub const CENTROID_LANES: usize = 4;

/// Sample point `i` of the centroid over `universe` with `samples` samples (step 4):
/// `x_i = lo + (i + ½)·dx`, `dx = (hi − lo) / samples`. A `const fn`, so that generated code
/// can compute the same points at compile time.
pub const fn centroid_point(universe: [f64; 2], samples: u32, i: u32) -> f64 {
    let dx = (universe[1] - universe[0]) / samples as f64;
    universe[0] + (i as f64 + 0.5) * dx
}

/// Every sample point of a centroid with `resolution` samples (0 counts as 1, as in
/// [`evaluate`]) in `B` blocks of [`CENTROID_LANES`]: lane `j` of block `b` is sample
/// `b · CENTROID_LANES + j`, and lanes past the last sample are 0.
pub const fn centroid_points<const B: usize>(
    universe: [f64; 2],
    resolution: u32,
) -> [[f64; CENTROID_LANES]; B] {
    let samples = if resolution == 0 { 1 } else { resolution };
    let mut points = [[0.0; CENTROID_LANES]; B];
    let mut b = 0;
    while b < B {
        let mut j = 0;
        while j < CENTROID_LANES {
            let i = b * CENTROID_LANES + j;
            if i < samples as usize {
                points[b][j] = centroid_point(universe, samples, i as u32);
            }
            j += 1;
        }
        b += 1;
    }
    points
}

/// The centroid's lanes combined in a fixed tree: `(l₀ + l₂) + (l₁ + l₃)`.
///
/// This pairing is the one a processor with two-lane vectors gets for free when it keeps
/// lanes 0–1 and 2–3 in one register each (the samples' memory order): one vector addition
/// and one horizontal addition, with no shuffling of every loaded block.
#[inline]
pub fn combine_lanes(lanes: &[f64; CENTROID_LANES]) -> f64 {
    (lanes[0] + lanes[2]) + (lanes[1] + lanes[3])
}

/// One block of [`CENTROID_LANES`] consecutive centroid samples of a [`CentroidTable`]: the
/// first of the `K` consecutive output terms it covers, how many of them it needs (up to the
/// last one non-zero in the block, at least 1), and those terms' memberships at each sample
/// point (every term non-zero in the block is among them; a covered term that is zero there has
/// zero memberships).
pub type CentroidBlock<const K: usize> = (usize, usize, [[f64; CENTROID_LANES]; K]);

/// Number of [`CENTROID_LANES`]-sample blocks of a centroid with `resolution` samples (0
/// counts as 1, as in [`evaluate`]).
pub const fn centroid_blocks(resolution: u32) -> usize {
    let samples = if resolution == 0 {
        1
    } else {
        resolution as usize
    };
    samples.div_ceil(CENTROID_LANES)
}

/// Whether term `t` is non-zero at any sample of block `b` (a gaussian counts as non-zero).
const fn non_zero_in_block(
    term: &MembershipFn,
    universe: [f64; 2],
    resolution: u32,
    b: usize,
) -> bool {
    let samples = if resolution == 0 { 1 } else { resolution };
    let mut j = 0;
    while j < CENTROID_LANES {
        let i = b * CENTROID_LANES + j;
        if i < samples as usize {
            let degree = match term.piecewise_degree(centroid_point(universe, samples, i as u32)) {
                Some(degree) => degree,
                None => 1.0,
            };
            if degree != 0.0 {
                return true;
            }
        }
        j += 1;
    }
    false
}

/// The widest run of consecutive `terms` a block of the centroid's samples needs, from the
/// first to the last term non-zero in it (at least 1): the `K` of a [`CentroidTable`] over
/// these terms. For a uniform partition of triangles, 3 (a block around a peak sees the two
/// neighbours' feet); never more than the number of terms.
pub const fn centroid_width(terms: &[MembershipFn], universe: [f64; 2], resolution: u32) -> usize {
    let mut width = 1;
    let mut b = 0;
    while b < centroid_blocks(resolution) {
        let (mut first, mut last) = (usize::MAX, 0);
        let mut t = 0;
        while t < terms.len() {
            if non_zero_in_block(&terms[t], universe, resolution, b) {
                if first == usize::MAX {
                    first = t;
                }
                last = t;
            }
            t += 1;
        }
        if first != usize::MAX && last - first + 1 > width {
            width = last - first + 1;
        }
        b += 1;
    }
    width
}

/// A centroid's output partition laid out for generated controllers, computed at compile time
/// (a `const fn`, with the kernel's own sample points and membership formulas) from
/// piecewise-linear output terms: `B` blocks of [`CENTROID_LANES`] samples, per block a run of
/// `K` consecutive terms covering every term non-zero in it, with their memberships, and per
/// term the blocks where it is non-zero. [`CentroidTable::centroid`] then sums only where a
/// fired term can be non-zero, reading each block's strengths as one slice of the activation.
///
/// The layout is C's, aligned to 16 bytes, so that every row of four samples (the points and
/// each block's memberships, all at offsets that are multiples of 16) is known to be 16-byte
/// aligned wherever the table lives: the block loop's SSE2 loads then fold into its `minpd`
/// and `mulpd` as memory operands, which code that knows only an 8-byte alignment (a
/// generated controller reading a table placed in another codegen unit) cannot do.
/// `every_row_of_a_centroid_table_is_16_byte_aligned` (runtime tests) keeps it so.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(16))]
pub struct CentroidTable<const B: usize, const K: usize, const T: usize> {
    /// The output universe.
    pub universe: [f64; 2],
    /// Sample points `x_i = lo + (i + ½)·dx` in blocks ([`centroid_points`]).
    pub points: [[f64; CENTROID_LANES]; B],
    /// The terms and memberships of each block.
    pub blocks: [CentroidBlock<K>; B],
    /// Per term, the blocks `[first, end)` outside which it is zero at every sample (`(B, 0)`
    /// for a term zero everywhere).
    pub support: [(usize, usize); T],
}

impl<const B: usize, const K: usize, const T: usize> CentroidTable<B, K, T> {
    /// The table of `terms` over `universe` with `resolution` samples. `B` must be
    /// [`centroid_blocks`] and `K` [`centroid_width`] of the same arguments, and at most `T` (a
    /// block whose non-zero terms span more than `K` keeps the first `K`). A `const fn` cannot
    /// evaluate a gaussian's `exp`: a gaussian term gets its slots but zero memberships, so
    /// tables are for piecewise-linear terms only (the code generator builds them only for
    /// those).
    pub const fn new(terms: &[MembershipFn; T], universe: [f64; 2], resolution: u32) -> Self {
        let samples = if resolution == 0 { 1 } else { resolution };
        let mut blocks = [(0, 1, [[0.0; CENTROID_LANES]; K]); B];
        let mut support = [(B, 0); T];
        let mut b = 0;
        while b < B {
            let mut first = T;
            let mut t = 0;
            while t < T {
                if non_zero_in_block(&terms[t], universe, resolution, b) {
                    if support[t].0 > b {
                        support[t].0 = b;
                    }
                    support[t].1 = b + 1;
                    if first == T {
                        first = t;
                    }
                }
                t += 1;
            }
            // The run starts at the first non-zero term, moved back so that it ends within
            // the terms (its extra slots hold the memberships of terms zero or not here).
            if first > T - K {
                first = T - K;
            }
            blocks[b].0 = first;
            let mut slot = 0;
            while slot < K {
                let t = first + slot;
                if non_zero_in_block(&terms[t], universe, resolution, b) {
                    blocks[b].1 = slot + 1;
                    let mut j = 0;
                    while j < CENTROID_LANES {
                        let i = b * CENTROID_LANES + j;
                        if i < samples as usize {
                            let x = centroid_point(universe, samples, i as u32);
                            if let Some(degree) = terms[t].piecewise_degree(x) {
                                blocks[b].2[slot][j] = degree;
                            }
                        }
                        j += 1;
                    }
                }
                slot += 1;
            }
            b += 1;
        }
        CentroidTable {
            universe,
            points: centroid_points(universe, resolution),
            blocks,
            support,
        }
    }

    /// The midpoint-rule centroid of the output set aggregated from `activation` (per term, its
    /// largest rule strength) with `implication`, equal bit for bit to [`evaluate`]'s over
    /// every term and every sample; the centre of the universe when nothing fired.
    ///
    /// Only the blocks between the first and the last block where a fired term is non-zero are
    /// summed, lane by lane in the order of [`CENTROID_LANES`]: every other sample's aggregated
    /// membership is exactly zero and adds exactly zero to its lane (a lane starts at +0 and a
    /// rounded sum never turns it into −0), and a term that did not fire (strength 0) shapes to
    /// exactly 0 under min and product implication, so the block loop needs no branch per term.
    /// Strengths and memberships are never negative or NaN (the callers return early on a NaN
    /// input), so the aggregation can start from the first slot instead of from 0: the maximum
    /// of non-negative numbers is the same bits either way. A block shapes the slots past
    /// [`ALWAYS_SHAPED`] only when it needs them (its width): in a uniform partition of
    /// triangles only the blocks around a peak need a third term.
    #[inline(always)]
    pub fn centroid(&self, activation: &[f64; T], implication: Implication) -> f64 {
        let (mut first, mut end) = (B, 0);
        for (strength, &(lo, hi)) in activation.iter().zip(&self.support) {
            if *strength > 0.0 {
                first = if lo < first { lo } else { first };
                end = if hi > end { hi } else { end };
            }
        }
        self.centroid_over(activation, implication, (first, end))
    }

    /// [`CentroidTable::centroid`] summed over the blocks `[first, end)`, which must hold every
    /// block where a fired term is non-zero (a wider range gives the same bits: its other
    /// blocks add exactly zero), such as [`CentroidTable::cell_ranges`] gives.
    #[inline(always)]
    pub fn centroid_over(
        &self,
        activation: &[f64; T],
        implication: Implication,
        (first, end): (usize, usize),
    ) -> f64 {
        let mut moment = [0.0; CENTROID_LANES];
        let mut area = [0.0; CENTROID_LANES];
        if let (Some(blocks), Some(points)) =
            (self.blocks.get(first..end), self.points.get(first..end))
        {
            for ((first, width, degrees), xs) in blocks.iter().zip(points) {
                let Some(strengths) = activation.get(*first..).and_then(<[f64]>::first_chunk::<K>)
                else {
                    continue;
                };
                let mut membership = [0.0; CENTROID_LANES];
                for (slot, (strength, row)) in strengths.iter().zip(degrees).enumerate() {
                    // Past the block's width every membership is zero: nothing to shape.
                    if slot >= ALWAYS_SHAPED && slot >= *width {
                        break;
                    }
                    for (m, degree) in membership.iter_mut().zip(row) {
                        let shaped = implication.apply(*strength, *degree);
                        *m = if slot == 0 { shaped } else { max(*m, shaped) };
                    }
                }
                for (((moment, area), x), m) in
                    moment.iter_mut().zip(&mut area).zip(xs).zip(membership)
                {
                    *moment += x * m;
                    *area += m;
                }
            }
        }
        centroid_of_lanes(&moment, &area, self.universe)
    }

    /// Per cell `(k_row, k_column)` of a two-input rule table, the blocks `[first, end)` that
    /// the consequents of its up to four rules (rows `k_row`, `k_row + 1`, columns `k_column`,
    /// `k_column + 1`) are non-zero in: a range [`CentroidTable::centroid_over`] may sum over
    /// whatever those rules' strengths, computed at compile time.
    pub const fn cell_ranges<const R: usize, const C: usize>(
        &self,
        rules: &[[usize; C]; R],
    ) -> [[(usize, usize); C]; R] {
        let mut ranges = [[(B, 0); C]; R];
        let mut kr = 0;
        while kr < R {
            let mut kc = 0;
            while kc < C {
                let mut r = kr;
                while r < R && r <= kr + 1 {
                    let mut c = kc;
                    while c < C && c <= kc + 1 {
                        let term = rules[r][c];
                        if term < T {
                            let (lo, hi) = self.support[term];
                            if lo < ranges[kr][kc].0 {
                                ranges[kr][kc].0 = lo;
                            }
                            if hi > ranges[kr][kc].1 {
                                ranges[kr][kc].1 = hi;
                            }
                        }
                        c += 1;
                    }
                    r += 1;
                }
                kc += 1;
            }
            kr += 1;
        }
        ranges
    }
}

/// The slots of a [`CentroidBlock`] that [`CentroidTable::centroid`] shapes in every block,
/// without looking at its width (a branch per slot costs more than two slots' arithmetic).
pub const ALWAYS_SHAPED: usize = 2;

/// Midpoint-rule centroid of the aggregated output set over `universe`, summed in the order of
/// [`CENTROID_LANES`].
fn centroid(
    system: &FuzzySystem<'_>,
    activation: &[f64],
    universe: [f64; 2],
    resolution: u32,
) -> f64 {
    let samples = if resolution == 0 { 1 } else { resolution };
    let mut moment = [0.0; CENTROID_LANES];
    let mut area = [0.0; CENTROID_LANES];
    for i in 0..samples {
        let x = centroid_point(universe, samples, i);
        let mut membership = 0.0;
        for (term, &strength) in system.output_terms.iter().zip(activation.iter()) {
            if strength > 0.0 {
                membership = max(
                    membership,
                    system.implication.apply(strength, term.degree(x)),
                );
            }
        }
        let lane = i as usize % CENTROID_LANES;
        moment[lane] += x * membership;
        area[lane] += membership;
    }
    centroid_of_lanes(&moment, &area, universe)
}

/// The centroid from its per-lane moment and area sums: combined by [`combine_lanes`], the
/// moment over the area, or the centre of `universe` when the area is zero (nothing fired).
#[inline]
fn centroid_of_lanes(
    moment: &[f64; CENTROID_LANES],
    area: &[f64; CENTROID_LANES],
    universe: [f64; 2],
) -> f64 {
    let (moment, area) = (combine_lanes(moment), combine_lanes(area));
    if area > 0.0 {
        moment / area
    } else {
        0.5 * (universe[0] + universe[1])
    }
}
