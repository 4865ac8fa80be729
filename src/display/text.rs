//! Text as glyph outlines from the bundled DejaVu fonts.
//!
//! Text is laid out here, once, so that PNG, SVG, PDF and the app draw identical shapes
//! and a figure looks the same on a machine without the font.

use std::sync::OnceLock;

use glam::Vec2;

use super::{Color, Path};

/// The bundled faces.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FontStyle {
    /// DejaVu Serif Italic: vector names and symbols, as in printed mathematics.
    #[default]
    MathItalic,
    /// DejaVu Sans: captions, axis ticks, readouts.
    Sans,
    /// DejaVu Sans Bold: titles.
    SansBold,
}

/// Which point of the text's box its position refers to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Anchor {
    /// Left end of the baseline.
    #[default]
    BaselineLeft,
    /// Middle of the baseline.
    BaselineCenter,
    /// Right end of the baseline.
    BaselineRight,
    /// Centre of the box from baseline to cap height.
    Center,
    /// Left end, vertically centred on the cap height.
    CenterLeft,
    /// Right end, vertically centred on the cap height.
    CenterRight,
}

/// Laid-out text: the string (kept for backends that can carry it, e.g. as an SVG
/// `aria-label`) and its glyph outlines in canvas units.
#[derive(Clone, Debug, PartialEq)]
pub struct TextShape {
    /// The text.
    pub text: String,
    /// Face.
    pub font: FontStyle,
    /// Font size (em height) in canvas units.
    pub size: f32,
    /// Fill colour.
    pub color: Color,
    /// Glyph outlines, positioned.
    pub outline: Path,
    /// Advance width of the string (of its widest line).
    pub width: f32,
}

impl TextShape {
    /// Lays out `text` in `font` at `size`, placing `anchor` at `position`. Characters the
    /// font lacks are skipped. A `\n` starts a line [`LINE_PITCH`] sizes lower; each line
    /// is aligned as the anchor says, and a centred anchor centres the whole block.
    pub fn new(
        text: &str,
        font: FontStyle,
        size: f32,
        color: Color,
        position: Vec2,
        anchor: Anchor,
    ) -> Self {
        let face = face(font);
        let scale = size / face.units_per_em() as f32;
        let cap = face.capital_height().unwrap_or(face.ascender()) as f32 * scale;
        let lines = text.split('\n').count();
        // The first baseline: the anchor's for one line; lines below it are `LINE_PITCH`
        // apart, and a centred block is centred from the first cap top to the last
        // baseline.
        let first_baseline = position.y
            + match anchor {
                Anchor::BaselineLeft | Anchor::BaselineCenter | Anchor::BaselineRight => 0.0,
                Anchor::Center | Anchor::CenterLeft | Anchor::CenterRight => {
                    (cap - (lines - 1) as f32 * LINE_PITCH * size) * 0.5
                }
            };
        let mut builder = OutlineBuilder {
            path: Path::new(),
            scale,
            origin: Vec2::ZERO,
        };
        let mut width = 0.0f32;
        for (row, line) in text.split('\n').enumerate() {
            // Each line is aligned on its own, as the anchor says.
            let line_width = measure(face, line) * scale;
            width = width.max(line_width);
            let x = position.x
                - match anchor {
                    Anchor::BaselineLeft | Anchor::CenterLeft => 0.0,
                    Anchor::BaselineCenter | Anchor::Center => line_width * 0.5,
                    Anchor::BaselineRight | Anchor::CenterRight => line_width,
                };
            builder.origin = Vec2::new(x, first_baseline + row as f32 * LINE_PITCH * size);
            let mut previous = None;
            for ch in line.chars() {
                let Some(glyph) = face.glyph_index(ch) else {
                    continue;
                };
                if let Some(left) = previous {
                    builder.origin.x += kerning(face, left, glyph) * scale;
                }
                face.outline_glyph(glyph, &mut builder);
                builder.origin.x += face.glyph_hor_advance(glyph).unwrap_or(0) as f32 * scale;
                previous = Some(glyph);
            }
        }
        Self {
            text: text.to_owned(),
            font,
            size,
            color,
            outline: builder.path,
            width,
        }
    }

    /// Moves the text by `offset`.
    pub fn translate(&mut self, offset: Vec2) {
        self.outline.translate(offset);
    }
}

/// The distance from one line's baseline to the next, in font sizes.
pub const LINE_PITCH: f32 = 1.2;

/// The advance width of `text` in `font` at `size`, in canvas units: of its widest line.
pub fn text_width(text: &str, font: FontStyle, size: f32) -> f32 {
    let face = face(font);
    let widest = (text.split('\n').map(|line| measure(face, line))).fold(0.0, f32::max);
    widest * size / face.units_per_em() as f32
}

fn measure(face: &ttf_parser::Face<'_>, text: &str) -> f32 {
    let mut width = 0.0;
    let mut previous = None;
    for glyph in text.chars().filter_map(|ch| face.glyph_index(ch)) {
        if let Some(left) = previous {
            width += kerning(face, left, glyph);
        }
        width += face.glyph_hor_advance(glyph).unwrap_or(0) as f32;
        previous = Some(glyph);
    }
    width
}

fn kerning(
    face: &ttf_parser::Face<'_>,
    left: ttf_parser::GlyphId,
    right: ttf_parser::GlyphId,
) -> f32 {
    face.tables()
        .kern
        .and_then(|kern| {
            kern.subtables
                .into_iter()
                .filter(|s| s.horizontal && !s.variable)
                .find_map(|s| s.glyphs_kerning(left, right))
        })
        .unwrap_or(0) as f32
}

fn face(font: FontStyle) -> &'static ttf_parser::Face<'static> {
    static FACES: OnceLock<[ttf_parser::Face<'static>; 3]> = OnceLock::new();
    let faces = FACES.get_or_init(|| {
        let parse = |data: &'static [u8]| {
            ttf_parser::Face::parse(data, 0).expect("the bundled DejaVu fonts are valid")
        };
        [
            parse(dejavu::serif::italic()),
            parse(dejavu::sans::regular()),
            parse(dejavu::sans::bold()),
        ]
    });
    match font {
        FontStyle::MathItalic => &faces[0],
        FontStyle::Sans => &faces[1],
        FontStyle::SansBold => &faces[2],
    }
}

struct OutlineBuilder {
    path: Path,
    scale: f32,
    origin: Vec2,
}

impl OutlineBuilder {
    fn map(&self, x: f32, y: f32) -> Vec2 {
        self.origin + Vec2::new(x, -y) * self.scale
    }
}

impl ttf_parser::OutlineBuilder for OutlineBuilder {
    fn move_to(&mut self, x: f32, y: f32) {
        let p = self.map(x, y);
        self.path.move_to(p);
    }
    fn line_to(&mut self, x: f32, y: f32) {
        let p = self.map(x, y);
        self.path.line_to(p);
    }
    fn quad_to(&mut self, x1: f32, y1: f32, x: f32, y: f32) {
        let (c, p) = (self.map(x1, y1), self.map(x, y));
        self.path.quad_to(c, p);
    }
    fn curve_to(&mut self, x1: f32, y1: f32, x2: f32, y2: f32, x: f32, y: f32) {
        let (c1, c2, p) = (self.map(x1, y1), self.map(x2, y2), self.map(x, y));
        self.path.cubic_to(c1, c2, p);
    }
    fn close(&mut self) {
        self.path.close();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_a_pitch_apart_each_aligned_by_the_anchor_and_centred_as_a_block() {
        let (size, at, black) = (20.0, Vec2::new(100.0, 50.0), Color::rgb(0, 0, 0));
        let face = face(FontStyle::Sans);
        let cap = face.capital_height().unwrap_or(face.ascender()) as f32 * size
            / face.units_per_em() as f32;
        let line = |text: &str, y: f32, anchor| {
            TextShape::new(
                text,
                FontStyle::Sans,
                size,
                black,
                Vec2::new(at.x, y),
                anchor,
            )
        };
        for (centred, baseline) in [
            (Anchor::CenterRight, Anchor::BaselineRight),
            (Anchor::Center, Anchor::BaselineCenter),
            (Anchor::CenterLeft, Anchor::BaselineLeft),
        ] {
            let block = TextShape::new("ab\nwider line", FontStyle::Sans, size, black, at, centred);
            // From the first line's cap top to the last baseline, centred on `at`.
            let first = at.y + (cap - LINE_PITCH * size) * 0.5;
            let (top, bottom) = (first - cap, first + LINE_PITCH * size);
            assert!(((top + bottom) * 0.5 - at.y).abs() < 1e-4);
            let mut expected = line("ab", first, baseline).outline.commands;
            let second = line("wider line", first + LINE_PITCH * size, baseline);
            expected.extend(second.outline.commands);
            assert_eq!(block.outline.commands, expected, "{centred:?}");
            assert_eq!(block.width, second.width);
            assert_eq!(
                block.width,
                text_width("ab\nwider line", FontStyle::Sans, size)
            );
        }
        // One line is laid out as before: the anchor's point of its own box.
        let one = TextShape::new("ab", FontStyle::Sans, size, black, at, Anchor::Center);
        let by_baseline = line("ab", at.y + cap * 0.5, Anchor::BaselineCenter);
        assert_eq!(one.outline.commands, by_baseline.outline.commands);
    }
}
