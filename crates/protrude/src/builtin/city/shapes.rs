//! Rectangles of heightmap texels and the footprints made of them.

use super::SIDE;
use glam::Vec2;

/// A rectangle of heightmap texels (metres), `[x0, x1) x [y0, y1)`, y running south.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Rect {
    pub(super) x0: i32,
    pub(super) y0: i32,
    pub(super) x1: i32,
    pub(super) y1: i32,
}

impl Rect {
    pub(super) fn new(x0: i32, y0: i32, x1: i32, y1: i32) -> Self {
        Rect { x0, y0, x1, y1 }
    }

    pub(super) fn w(&self) -> i32 {
        self.x1 - self.x0
    }

    pub(super) fn h(&self) -> i32 {
        self.y1 - self.y0
    }

    pub(super) fn min_side(&self) -> i32 {
        self.w().min(self.h())
    }

    pub(super) fn is_empty(&self) -> bool {
        self.w() <= 0 || self.h() <= 0
    }

    /// Shrinks by `w`, `n`, `e`, `s` on the west, north, east and south sides.
    pub(super) fn inset4(&self, w: i32, n: i32, e: i32, s: i32) -> Rect {
        Rect::new(self.x0 + w, self.y0 + n, self.x1 - e, self.y1 - s)
    }

    pub(super) fn inset(&self, d: i32) -> Rect {
        self.inset4(d, d, d, d)
    }

    /// The part inside the heightmap.
    pub(super) fn clip(&self) -> Rect {
        Rect::new(self.x0.max(0), self.y0.max(0), self.x1.min(SIDE), self.y1.min(SIDE))
    }

    pub(super) fn contains(&self, x: i32, y: i32) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
    }

    pub(super) fn centre(&self) -> Vec2 {
        Vec2::new((self.x0 + self.x1) as f32, (self.y0 + self.y1) as f32) * 0.5
    }

    /// A `w x h` rectangle centred in this one (sizes capped to this one's).
    pub(super) fn centred(&self, w: i32, h: i32) -> Rect {
        let (w, h) = (w.min(self.w()), h.min(self.h()));
        let (x0, y0) = (self.x0 + (self.w() - w) / 2, self.y0 + (self.h() - h) / 2);
        Rect::new(x0, y0, x0 + w, y0 + h)
    }
}

/// A footprint: texel `(x, y)` belongs to it when its centre lies inside.
#[derive(Clone, Copy, Debug)]
pub(super) enum Shape {
    Rect(Rect),
    /// A rectangle with a rectangle taken out: an L (a corner cut) or a courtyard (a hole).
    Minus(Rect, Rect),
    Disc {
        centre: Vec2,
        radius: f32,
    },
}

impl Shape {
    pub(super) fn bounds(&self) -> Rect {
        match *self {
            Shape::Rect(r) | Shape::Minus(r, _) => r,
            Shape::Disc { centre, radius } => Rect::new(
                (centre.x - radius).floor() as i32,
                (centre.y - radius).floor() as i32,
                (centre.x + radius).ceil() as i32,
                (centre.y + radius).ceil() as i32,
            ),
        }
    }

    pub(super) fn contains(&self, x: i32, y: i32) -> bool {
        match *self {
            Shape::Rect(r) => r.contains(x, y),
            Shape::Minus(r, hole) => r.contains(x, y) && !hole.contains(x, y),
            Shape::Disc { centre, radius } => {
                (Vec2::new(x as f32 + 0.5, y as f32 + 0.5) - centre).length_squared() <= radius * radius
            }
        }
    }
}
