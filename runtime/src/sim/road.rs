//! Roads: the adhesion coefficient μ under each wheel from its contact-patch position.
//!
//! A road is a base μ with rectangular patches on top, later patches winning where they overlap,
//! plus the two surfaces the paper drives on: a joint road (a step in μ at an x) and a μ-split
//! road whose dividing line follows the course centre line from an x on, so that "left wheels on
//! 0.2, right wheels on 0.75" holds while the car tracks the lane change. A wheel that strays
//! across the dividing line gets the other side's μ, as on a real split surface.

use super::course::Course;

/// A rectangle of constant μ (m, in course coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Patch {
    /// Lower x bound (m).
    pub x_min: f64,
    /// Upper x bound (m).
    pub x_max: f64,
    /// Lower y bound (m).
    pub y_min: f64,
    /// Upper y bound (m).
    pub y_max: f64,
    /// Adhesion coefficient on the patch.
    pub mu: f64,
}

impl Patch {
    fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.x_min && x < self.x_max && y >= self.y_min && y < self.y_max
    }
}

/// The road surface of a scenario.
#[derive(Clone, Debug, PartialEq)]
pub enum Road {
    /// The same μ everywhere.
    Uniform {
        /// Adhesion coefficient.
        mu: f64,
    },
    /// μ `before` up to `x_from`, then `after` (the paper's joint road).
    Joint {
        /// Where the surface changes (m).
        x_from: f64,
        /// μ before the change.
        before: f64,
        /// μ from the change on.
        after: f64,
    },
    /// μ `before` up to `x_from`; from there `left` to the left of the course centre line and
    /// `right` to its right (the paper's μ-split road).
    Split {
        /// Where the split starts (m).
        x_from: f64,
        /// μ before the split.
        before: f64,
        /// μ left of the centre line.
        left: f64,
        /// μ right of the centre line.
        right: f64,
    },
    /// A base μ with rectangular patches; the last patch containing a point wins.
    Patches {
        /// μ outside every patch.
        base: f64,
        /// The patches.
        patches: Vec<Patch>,
    },
}

impl Road {
    /// μ at the contact point (x, y) on `course`.
    pub fn mu_at(&self, x: f64, y: f64, course: &Course) -> f64 {
        match self {
            Road::Uniform { mu } => *mu,
            Road::Joint {
                x_from,
                before,
                after,
            } => {
                if x < *x_from {
                    *before
                } else {
                    *after
                }
            }
            Road::Split {
                x_from,
                before,
                left,
                right,
            } => {
                if x < *x_from {
                    *before
                } else if course.side_of_centre(x, y) > 0.0 {
                    *left
                } else {
                    *right
                }
            }
            Road::Patches { base, patches } => patches
                .iter()
                .rev()
                .find(|patch| patch.contains(x, y))
                .map_or(*base, |patch| patch.mu),
        }
    }

    /// The lowest and highest μ anywhere on the road.
    pub fn mu_range(&self) -> (f64, f64) {
        match self {
            Road::Uniform { mu } => (*mu, *mu),
            Road::Joint { before, after, .. } => (before.min(*after), before.max(*after)),
            Road::Split {
                before,
                left,
                right,
                ..
            } => (before.min(*left).min(*right), before.max(*left).max(*right)),
            Road::Patches { base, patches } => patches
                .iter()
                .fold((*base, *base), |(lo, hi), p| (lo.min(p.mu), hi.max(p.mu))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::course::DoubleLaneChange;

    #[test]
    fn split_follows_the_centre_line() {
        let course = Course::DoubleLaneChange(DoubleLaneChange::iso_3888_1(1.75, 50.0));
        let road = Road::Split {
            x_from: 105.0,
            before: 0.75,
            left: 0.2,
            right: 0.75,
        };
        assert_eq!(road.mu_at(100.0, 4.0, &course), 0.75);
        // In the offset lane (centre 3.59 m) the left wheel is at y ≈ 4.3 m.
        assert_eq!(road.mu_at(110.0, 4.3, &course), 0.2);
        assert_eq!(road.mu_at(110.0, 2.9, &course), 0.75);
        assert_eq!(road.mu_range(), (0.2, 0.75));
    }

    #[test]
    fn last_patch_wins() {
        let road = Road::Patches {
            base: 0.9,
            patches: vec![
                Patch {
                    x_min: 0.0,
                    x_max: 10.0,
                    y_min: -5.0,
                    y_max: 5.0,
                    mu: 0.5,
                },
                Patch {
                    x_min: 5.0,
                    x_max: 10.0,
                    y_min: 0.0,
                    y_max: 5.0,
                    mu: 0.1,
                },
            ],
        };
        let course = Course::Open;
        assert_eq!(road.mu_at(-1.0, 0.0, &course), 0.9);
        assert_eq!(road.mu_at(2.0, 1.0, &course), 0.5);
        assert_eq!(road.mu_at(6.0, 1.0, &course), 0.1);
        assert_eq!(road.mu_at(6.0, -1.0, &course), 0.5);
    }
}
