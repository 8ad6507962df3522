//! Physical dimensions and units: unit text → SI factor and dimension, dimension arithmetic.
//!
//! Dimensions are exponents of mass, length and time; angles are dimensionless (rad = 1,
//! deg = π/180), so `rad/s` and `1/s` are the same dimension. A number *with* a unit has exactly
//! that unit's dimension and is checked. A bare number ([`Dim::Bare`]) is taken as already in
//! SI: standing alone, or added to a quantity, it fits wherever it is used (`mass 1411`,
//! `vx - 2`); as a factor of a product or quotient with a dimensioned quantity it is a pure
//! number, so `0.85 * mu * g * vx` is checked as m²/s³ and refused where a yaw rate belongs. A
//! constant that carries a unit in a formula says so: eq 5's `atan(0.02 s^2/m * mu * g)`.

use std::fmt;

/// Exponents of (kg, m, s); or a bare number's "SI, whatever fits"; or "any" where the
/// dimension is not known: after an error already reported (so that one mistake gives one
/// diagnostic), or a call of a schedule whose values are bare, which stands for whatever its
/// place needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    Known([i8; 3]),
    /// Built from bare numbers alone: fits any dimension, and is a pure number as a factor.
    Bare,
    /// Unknown: fits everything and stays unknown through any operation.
    Any,
}

impl Dim {
    pub const NONE: Dim = Dim::Known([0, 0, 0]);
    pub const KG: Dim = Dim::Known([1, 0, 0]);
    pub const M: Dim = Dim::Known([0, 1, 0]);
    pub const S: Dim = Dim::Known([0, 0, 1]);
    pub const PER_S: Dim = Dim::Known([0, 0, -1]);
    pub const PER_S2: Dim = Dim::Known([0, 0, -2]);
    pub const M_PER_S: Dim = Dim::Known([0, 1, -1]);
    pub const M_PER_S2: Dim = Dim::Known([0, 1, -2]);
    pub const N: Dim = Dim::Known([1, 1, -2]);
    pub const NM: Dim = Dim::Known([1, 2, -2]);
    pub const W: Dim = Dim::Known([1, 2, -3]);
    pub const KG_M2: Dim = Dim::Known([1, 2, 0]);

    pub fn times(self, other: Dim) -> Dim {
        match (self, other) {
            (Dim::Known(a), Dim::Known(b)) => Dim::Known([a[0] + b[0], a[1] + b[1], a[2] + b[2]]),
            (Dim::Any, _) | (_, Dim::Any) => Dim::Any,
            // A bare factor is a pure number.
            (Dim::Bare, d) | (d, Dim::Bare) => d,
        }
    }

    pub fn per(self, other: Dim) -> Dim {
        self.times(other.powi(-1))
    }

    pub fn powi(self, n: i32) -> Dim {
        match self {
            Dim::Known(a) => {
                let e = |x: i8| (x as i32 * n).clamp(-100, 100) as i8;
                Dim::Known([e(a[0]), e(a[1]), e(a[2])])
            }
            other => other,
        }
    }

    /// Square root: halves the exponents when they are all even, otherwise unknown.
    pub fn sqrt(self) -> Dim {
        match self {
            Dim::Known(a) if a.iter().all(|x| x % 2 == 0) => {
                Dim::Known([a[0] / 2, a[1] / 2, a[2] / 2])
            }
            Dim::Bare => Dim::Bare,
            _ => Dim::Any,
        }
    }

    /// Whether this is a dimension of its own (not a bare number's, not unknown).
    pub fn is_known(self) -> bool {
        matches!(self, Dim::Known(_))
    }

    /// True when the two can stand for the same quantity (either bare or unknown, or equal).
    pub fn fits(self, other: Dim) -> bool {
        match (self, other) {
            (Dim::Known(a), Dim::Known(b)) => a == b,
            _ => true,
        }
    }

    pub fn is_dimensionless(self) -> bool {
        self.fits(Dim::NONE)
    }

    /// The more informative of two fitting dimensions.
    pub fn join(self, other: Dim) -> Dim {
        match (self, other) {
            (Dim::Known(_), _) => self,
            (Dim::Bare, _) => other,
            (Dim::Any, Dim::Known(_)) => other,
            (Dim::Any, _) => Dim::Any,
        }
    }
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = match *self {
            Dim::Known(e) => e,
            Dim::Bare => return f.write_str("SI (a bare number)"),
            Dim::Any => return f.write_str("any"),
        };
        let named = match e {
            [0, 0, 0] => Some("1 (a pure number)"),
            [1, 0, 0] => Some("kg"),
            [0, 1, 0] => Some("m"),
            [0, 0, 1] => Some("s"),
            [0, 0, -1] => Some("1/s (e.g. rad/s)"),
            [0, 0, -2] => Some("1/s^2 (e.g. rad/s^2)"),
            [0, 1, -1] => Some("m/s"),
            [0, 1, -2] => Some("m/s^2"),
            [1, 1, -2] => Some("N"),
            [1, 2, -2] => Some("N*m"),
            // Powers and inertias are also what a gain on a wrong error comes out in: both
            // spellings.
            [1, 2, -3] => Some("W (N*m/s)"),
            [1, 2, 0] => Some("kg*m^2 (N*m*s^2)"),
            [1, 1, 0] => Some("kg*m (N*s^2)"),
            [1, 0, -1] => Some("N*s/m"),
            [1, 0, -2] => Some("N/m"),
            [1, 1, -1] => Some("N*s"),
            [1, 2, -1] => Some("N*m*s"),
            _ => None,
        };
        if let Some(n) = named {
            return f.write_str(n);
        }
        f.write_str(&compose(e, Some("1")))
    }
}

/// A dimension written as the language's unit text (`s^2/m`, `kg*m^2`, `m^-1`), or `None` for
/// a pure number.
pub fn unit_text(exponents: [i8; 3]) -> Option<String> {
    (exponents != [0, 0, 0]).then(|| compose(exponents, None))
}

/// `kg*m^2/s`: the positive powers joined by `*`, then each negative one after a `/`. With no
/// positive power the text starts with `numerator` (`1/s`), or without one with the first
/// negative power itself (`s^-1`, which a unit may be written as).
fn compose(exponents: [i8; 3], numerator: Option<&str>) -> String {
    let factor = |name: &str, x: i8| {
        if x == 1 {
            name.to_string()
        } else {
            format!("{name}^{x}")
        }
    };
    let powers = || ["kg", "m", "s"].into_iter().zip(exponents);
    let up: Vec<String> = powers()
        .filter(|(_, x)| *x > 0)
        .map(|(n, x)| factor(n, x))
        .collect();
    let mut down = powers().filter(|(_, x)| *x < 0);
    let mut text = match (up.is_empty(), numerator) {
        (false, _) => up.join("*"),
        (true, Some(one)) => one.to_string(),
        (true, None) => match down.next() {
            Some((n, x)) => factor(n, x),
            None => String::new(),
        },
    };
    for (n, x) in down {
        text.push('/');
        text.push_str(&factor(n, -x));
    }
    text
}

/// Every unit name the language knows (the grammar's `unit_name`).
pub const UNIT_NAMES: [&str; 19] = [
    "kg", "m", "km", "cm", "mm", "s", "ms", "h", "rad", "mrad", "deg", "rpm", "Hz", "N", "kN", "W",
    "kW", "J", "kJ",
];

/// One unit name: SI factor and dimension.
fn base_unit(name: &str) -> Option<(f64, [i8; 3])> {
    use std::f64::consts::PI;
    Some(match name {
        "kg" => (1.0, [1, 0, 0]),
        "m" => (1.0, [0, 1, 0]),
        "km" => (1000.0, [0, 1, 0]),
        "cm" => (0.01, [0, 1, 0]),
        "mm" => (0.001, [0, 1, 0]),
        "s" => (1.0, [0, 0, 1]),
        "ms" => (0.001, [0, 0, 1]),
        "h" => (3600.0, [0, 0, 1]),
        "rad" => (1.0, [0, 0, 0]),
        "mrad" => (0.001, [0, 0, 0]),
        "deg" => (PI / 180.0, [0, 0, 0]),
        "rpm" => (2.0 * PI / 60.0, [0, 0, -1]),
        "Hz" => (1.0, [0, 0, -1]),
        "N" => (1.0, [1, 1, -2]),
        "kN" => (1000.0, [1, 1, -2]),
        "W" => (1.0, [1, 2, -3]),
        "kW" => (1000.0, [1, 2, -3]),
        "J" => (1.0, [1, 2, -2]),
        "kJ" => (1000.0, [1, 2, -2]),
        _ => return None,
    })
}

/// Parse unit text such as `kN/rad` or `kg*m^2` into (SI factor, dimension). `None` if the text
/// is not a unit (the grammar only admits known names, so this is a safety net).
pub fn parse_unit(text: &str) -> Option<(f64, Dim)> {
    match unit_product(text, 0)? {
        (value, "") => Some(value),
        _ => None,
    }
}

/// Deepest bracket group in a unit (the parser's pre-scan bounds nesting anyway).
const MAX_UNIT_DEPTH: usize = 8;

/// `factor (("*" | "/") factor)*`, left to right: each factor's SI factor is raised to its
/// exponent, negated after `/`, and multiplied in (`a/b*c` is `a · b⁻¹ · c`).
fn unit_product(text: &str, depth: usize) -> Option<((f64, Dim), &str)> {
    let mut factor = 1.0f64;
    let mut dim = Dim::NONE;
    let mut rest = text;
    let mut divide = false;
    loop {
        let ((f, d, exp), after) = unit_factor(rest, depth)?;
        let exp = if divide { -exp } else { exp };
        factor *= f.powi(exp);
        dim = dim.times(d.powi(exp));
        divide = match after.as_bytes().first() {
            Some(b'*') => false,
            Some(b'/') => true,
            _ => return Some(((factor, dim), after)),
        };
        rest = &after[1..];
    }
}

/// A unit name or a bracket group, with its exponent (`m^2`, `(m/s)^2`); exponents beyond
/// ±20 are clamped.
fn unit_factor(text: &str, depth: usize) -> Option<((f64, Dim, i32), &str)> {
    let ((f, d), rest) = match text.strip_prefix('(') {
        Some(inner) if depth < MAX_UNIT_DEPTH => {
            let (value, after) = unit_product(inner, depth + 1)?;
            (value, after.strip_prefix(')')?)
        }
        Some(_) => return None,
        None => {
            let end = text
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(text.len());
            let (f, d) = base_unit(&text[..end])?;
            ((f, Dim::Known(d)), &text[end..])
        }
    };
    let Some(power) = rest.strip_prefix('^') else {
        return Some(((f, d, 1), rest));
    };
    let digits = power.strip_prefix('-').unwrap_or(power);
    let end = power.len() - digits.len()
        + digits
            .find(|c: char| !c.is_ascii_digit())
            .unwrap_or(digits.len());
    let exp = power[..end].parse::<i32>().ok()?.clamp(-20, 20);
    Some(((f, d, exp), &power[end..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every unit name against its definition in other units, so that a slip in one factor
    /// (`mrad` as 0.01) shows; the list must name every unit the language knows.
    #[test]
    fn every_unit_name_has_its_definition() {
        use std::f64::consts::PI;
        let defined: [(&str, f64, &str); 19] = [
            ("kg", 1.0, "kg"),
            ("m", 1.0, "m"),
            ("km", 1000.0, "m"),
            ("cm", 0.01, "m"),
            ("mm", 0.001, "m"),
            ("s", 1.0, "s"),
            ("ms", 0.001, "s"),
            ("h", 3600.0, "s"),
            ("rad", 1.0, "rad"),
            ("mrad", 0.001, "rad"),
            ("deg", PI / 180.0, "rad"),
            ("rpm", 2.0 * PI / 60.0, "rad/s"),
            ("Hz", 1.0, "s^-1"),
            ("N", 1.0, "kg*m/s^2"),
            ("kN", 1000.0, "N"),
            ("W", 1.0, "N*m/s"),
            ("kW", 1000.0, "W"),
            ("J", 1.0, "N*m"),
            ("kJ", 1000.0, "J"),
        ];
        let mut names: Vec<&str> = defined.iter().map(|(n, _, _)| *n).collect();
        let mut known = UNIT_NAMES.to_vec();
        names.sort_unstable();
        known.sort_unstable();
        assert_eq!(names, known);
        for (name, factor, of) in defined {
            let (f, d) = parse_unit(name).expect("a unit");
            let (g, e) = parse_unit(of).expect("a unit");
            assert_eq!(d, e, "{name}");
            assert!(
                (f - factor * g).abs() <= 1e-15 * f.abs(),
                "{name}: {f} against {factor} {of}"
            );
        }
    }

    #[test]
    fn compound_units_convert_to_si() {
        let (f, d) = parse_unit("kN/rad").unwrap();
        assert_eq!((f, d), (1000.0, Dim::N));
        let (f, d) = parse_unit("km/h").unwrap();
        assert!((f - 1.0 / 3.6).abs() < 1e-12);
        assert_eq!(d, Dim::M_PER_S);
        let (f, d) = parse_unit("kg*m^2").unwrap();
        assert_eq!((f, d), (1.0, Dim::KG_M2));
        let (f, d) = parse_unit("rpm").unwrap();
        assert!((f * 1200.0 - 125.663_706_143_591_7).abs() < 1e-9);
        assert_eq!(d, Dim::PER_S);
        assert_eq!(parse_unit("N*m*s/rad").unwrap().1, Dim::Known([1, 2, -1]));
        assert_eq!(parse_unit("furlong"), None);
        // Brackets group: N·m per rad/s is N·m·s/rad.
        let (f, d) = parse_unit("N*m/(rad/s)").unwrap();
        assert_eq!((f, d), (1.0, Dim::Known([1, 2, -1])));
        let (f, d) = parse_unit("(km/h)^2").unwrap();
        assert!((f - 1.0 / (3.6 * 3.6)).abs() < 1e-12);
        assert_eq!(d, Dim::M_PER_S.powi(2));
        assert_eq!(parse_unit("N*(m"), None);
        assert_eq!(parse_unit("N*m)"), None);
    }

    #[test]
    fn a_bare_factor_is_a_pure_number_and_an_unknown_stays_unknown() {
        assert_eq!(Dim::Bare.times(Dim::M_PER_S2), Dim::M_PER_S2);
        assert_eq!(Dim::M_PER_S.per(Dim::Bare), Dim::M_PER_S);
        assert_eq!(Dim::Bare.per(Dim::S), Dim::PER_S);
        assert_eq!(Dim::Bare.times(Dim::Bare), Dim::Bare);
        assert_eq!(Dim::Any.times(Dim::M), Dim::Any);
        assert_eq!(Dim::Bare.times(Dim::Any), Dim::Any);
        // In a sum a bare number takes the other side's dimension.
        assert!(Dim::Bare.fits(Dim::M_PER_S));
        assert_eq!(Dim::Bare.join(Dim::M_PER_S), Dim::M_PER_S);
        assert_eq!(Dim::M_PER_S.join(Dim::Bare), Dim::M_PER_S);
    }

    #[test]
    fn unit_text_parses_back_to_its_dimension() {
        for e in [
            [0, -1, 2],
            [1, 2, 0],
            [0, -1, 0],
            [0, -1, -2],
            [1, 1, -2],
            [0, 0, -1],
            [0, 2, -3],
        ] {
            let text = unit_text(e).unwrap();
            assert_eq!(parse_unit(&text), Some((1.0, Dim::Known(e))), "{text}");
        }
        assert_eq!(unit_text([0, -1, 2]).as_deref(), Some("s^2/m"));
        assert_eq!(unit_text([0, 0, 0]), None);
    }

    #[test]
    fn dimensions_print_readably() {
        assert_eq!(Dim::NM.to_string(), "N*m");
        assert_eq!(Dim::Known([0, 2, -1]).to_string(), "m^2/s");
    }
}
