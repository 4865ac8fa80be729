//! Placing letters next to arrows so that no two overlap, none covers an arrow and all
//! stay on the canvas.
//!
//! Every arrow shaft, arrow head and marker becomes an obstacle, and so does each label
//! once placed. A label is tried at a ring of positions around its anchor, beyond the
//! arrow's tip first and then turning away from it and moving out; the first position in
//! that order that touches nothing wins, and if none is free the least overlapping one.

use glam::Vec2;

/// An axis-aligned box, in canvas units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rect {
    /// Top-left corner.
    pub min: Vec2,
    /// Bottom-right corner.
    pub max: Vec2,
}

impl Rect {
    /// The box of `size` centred at `centre`.
    pub fn centred(centre: Vec2, size: Vec2) -> Self {
        Self {
            min: centre - size * 0.5,
            max: centre + size * 0.5,
        }
    }

    /// The distance from `p` to the box (0 inside).
    pub fn distance(&self, p: Vec2) -> f32 {
        (self.min - p).max(p - self.max).max(Vec2::ZERO).length()
    }

    /// Whether the two boxes overlap (touching does not count).
    pub fn overlaps(&self, other: &Rect) -> bool {
        self.min.x < other.max.x
            && other.min.x < self.max.x
            && self.min.y < other.max.y
            && other.min.y < self.max.y
    }

    /// How far the box reaches outside `bounds` (0 when inside).
    fn outside(&self, bounds: &Rect) -> f32 {
        let d = (bounds.min - self.min).max(self.max - bounds.max);
        d.max(Vec2::ZERO).element_sum()
    }

    /// The distance from the segment `a → b` to the box (0 where they meet).
    pub fn segment_distance(&self, a: Vec2, b: Vec2) -> f32 {
        if self.segment_meets(a, b) {
            return 0.0;
        }
        let corners = [
            self.min,
            Vec2::new(self.max.x, self.min.y),
            self.max,
            Vec2::new(self.min.x, self.max.y),
        ];
        let to_segment = |p: Vec2| {
            let d = b - a;
            let t = if d.length_squared() > 0.0 {
                ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (a + d * t - p).length()
        };
        corners
            .into_iter()
            .map(to_segment)
            .chain([self.distance(a), self.distance(b)])
            .fold(f32::INFINITY, f32::min)
    }

    /// Whether the segment `a → b` passes through the box (Liang–Barsky).
    fn segment_meets(&self, a: Vec2, b: Vec2) -> bool {
        let d = b - a;
        let (mut t0, mut t1) = (0.0f32, 1.0f32);
        for (p, q) in [
            (-d.x, a.x - self.min.x),
            (d.x, self.max.x - a.x),
            (-d.y, a.y - self.min.y),
            (d.y, self.max.y - a.y),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return false;
                }
            } else if p < 0.0 {
                t0 = t0.max(q / p);
            } else {
                t1 = t1.min(q / p);
            }
        }
        t0 <= t1
    }
}

/// Something a label must keep clear of.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Obstacle {
    /// A stroked segment of the given half width (an arrow shaft).
    Segment(Vec2, Vec2, f32),
    /// A disc (an arrow head, a marker).
    Disc(Vec2, f32),
    /// A box (another label, an inset).
    Rect(Rect),
}

impl Obstacle {
    /// How deep `rect` reaches into the obstacle (0: clear of it).
    fn overlap(&self, rect: &Rect) -> f32 {
        match *self {
            Obstacle::Segment(a, b, r) => (r - rect.segment_distance(a, b)).max(0.0),
            Obstacle::Disc(c, r) => (r - rect.distance(c)).max(0.0),
            Obstacle::Rect(other) => {
                if rect.overlaps(&other) {
                    let d = (rect.max.min(other.max) - rect.min.max(other.min)).max(Vec2::ZERO);
                    d.x.min(d.y)
                } else {
                    0.0
                }
            }
        }
    }
}

/// Labels placed so far and what they must avoid (see the module docs).
#[derive(Clone, Debug)]
pub(crate) struct LabelLayout {
    obstacles: Vec<Obstacle>,
    bounds: Rect,
}

/// Space kept between a label's box and its anchor, and around labels.
const GAP: f32 = 3.0;

impl LabelLayout {
    /// An empty layout for labels inside `bounds` (and [`GAP`] clear of its edges).
    pub fn new(bounds: Rect) -> Self {
        Self {
            obstacles: Vec::new(),
            bounds: Rect {
                min: bounds.min + GAP,
                max: bounds.max - GAP,
            },
        }
    }

    /// Adds something to keep clear of.
    pub fn avoid(&mut self, obstacle: Obstacle) {
        self.obstacles.push(obstacle);
    }

    /// Reserves the box of a label whose centre was chosen by hand.
    pub fn place_at(&mut self, centre: Vec2, size: Vec2) -> Vec2 {
        self.reserve(Rect::centred(centre, size));
        centre
    }

    /// The centre of a label of `size` next to `anchor`, preferably in direction `out`
    /// (unit), clear of everything placed so far; the label's box is reserved.
    pub fn place(&mut self, anchor: Vec2, out: Vec2, size: Vec2) -> Vec2 {
        let out = out.normalize_or(Vec2::X);
        let turns = [
            0.0f32, 0.45, -0.45, 0.9, -0.9, 1.35, -1.35, 1.8, -1.8, 2.3, -2.3, 2.8, -2.8,
        ];
        let mut best: Option<(f32, Vec2)> = None;
        for (ring, extra) in [0.0f32, 5.0, 11.0, 19.0, 30.0].into_iter().enumerate() {
            for &turn in &turns {
                let dir = Vec2::from_angle(turn).rotate(out);
                // The box's edge lies GAP + extra beyond the anchor along `dir`.
                let reach = dir.x.abs() * size.x * 0.5 + dir.y.abs() * size.y * 0.5;
                let centre = anchor + dir * (reach + GAP + extra);
                let rect = Rect::centred(centre, size);
                let overlap: f32 = self.obstacles.iter().map(|o| o.overlap(&rect)).sum::<f32>()
                    + rect.outside(&self.bounds);
                let cost = if overlap > 0.0 {
                    1e4 + overlap * 100.0
                } else {
                    0.0
                } + turn.abs() * 6.0
                    + ring as f32 * 5.0;
                if best.is_none_or(|(c, _)| cost < c) {
                    best = Some((cost, centre));
                }
            }
        }
        let centre = best.map_or(anchor, |(_, c)| c);
        self.reserve(Rect::centred(centre, size));
        centre
    }

    fn reserve(&mut self, rect: Rect) {
        self.obstacles.push(Obstacle::Rect(Rect {
            min: rect.min - GAP * 0.5,
            max: rect.max + GAP * 0.5,
        }));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_label_moves_off_an_arrow_that_runs_past_its_anchor() {
        let bounds = Rect {
            min: Vec2::ZERO,
            max: Vec2::splat(400.0),
        };
        let mut layout = LabelLayout::new(bounds);
        // A long arrow from (100, 200) to (300, 200); a short one along it ends at (200, 200).
        layout.avoid(Obstacle::Segment(
            Vec2::new(100.0, 200.0),
            Vec2::new(300.0, 200.0),
            3.0,
        ));
        let size = Vec2::new(12.0, 13.0);
        let centre = layout.place(Vec2::new(200.0, 200.0), Vec2::X, size);
        let rect = Rect::centred(centre, size);
        assert!(rect.segment_distance(Vec2::new(100.0, 200.0), Vec2::new(300.0, 200.0)) >= 3.0);
        // A second label at the same anchor does not land on the first.
        let second = layout.place(Vec2::new(200.0, 200.0), Vec2::X, size);
        assert!(!Rect::centred(second, size).overlaps(&rect));
    }

    #[test]
    fn labels_stay_inside_the_bounds() {
        let bounds = Rect {
            min: Vec2::ZERO,
            max: Vec2::new(100.0, 100.0),
        };
        let mut layout = LabelLayout::new(bounds);
        let size = Vec2::new(12.0, 13.0);
        let centre = layout.place(Vec2::new(98.0, 50.0), Vec2::X, size);
        let rect = Rect::centred(centre, size);
        assert!(rect.max.x <= 100.0 && rect.min.x >= 0.0, "{rect:?}");
    }
}
