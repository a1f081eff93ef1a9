//! Text on a tiny-skia pixmap with the embedded DejaVu Sans (ab_glyph rasterises the outlines;
//! tiny-skia has no text of its own), and [`elide`], which bounds every string a picture shows.
//! The pixmap is opaque, so blending is done on straight RGB.
//!
//! Strings come from the run's files (scenario and controller names, phase labels), so they can
//! be any length; laying out glyphs costs time per character, hence the bound here and not in
//! each caller's hope that the loader capped them.

use crate::{DEJAVU_SANS, VizError};
use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use tiny_skia::Pixmap;

/// Draws strings.
#[derive(Debug, Clone)]
pub struct Painter {
    font: FontRef<'static>,
}

impl Painter {
    /// Loads the embedded font.
    pub fn new() -> Result<Self, VizError> {
        FontRef::try_from_slice(DEJAVU_SANS)
            .map(|font| Self { font })
            .map_err(|e| VizError::Draw(format!("embedded font: {e}")))
    }

    /// Width of `text` at `size` px.
    pub fn width(&self, text: &str, size: f32) -> f32 {
        let f = self.font.as_scaled(PxScale::from(size));
        text.chars().map(|c| f.h_advance(f.glyph_id(c))).sum()
    }

    /// Draws `text` with its baseline at (x, y), `size` px high, colour `rgb`.
    pub fn draw(&self, pix: &mut Pixmap, x: f32, y: f32, size: f32, text: &str, rgb: [u8; 3]) {
        let scaled = self.font.as_scaled(PxScale::from(size));
        let (w, h) = (pix.width() as i32, pix.height() as i32);
        let data = pix.data_mut();
        let mut pen = x;
        let mut prev = None;
        for c in text.chars() {
            // Past the right edge nothing more can show (a glyph reaches at most about one em
            // left of its pen position), so a long string costs no more than a canvas width.
            if pen > w as f32 + size {
                break;
            }
            let id = scaled.glyph_id(c);
            if let Some(p) = prev {
                pen += scaled.kern(p, id);
            }
            let glyph = id.with_scale_and_position(PxScale::from(size), point(pen, y));
            pen += scaled.h_advance(id);
            prev = Some(id);
            let Some(outline) = self.font.outline_glyph(glyph) else {
                continue;
            };
            let bb = outline.px_bounds();
            outline.draw(|gx, gy, cov| {
                let px = bb.min.x as i32 + gx as i32;
                let py = bb.min.y as i32 + gy as i32;
                if px < 0 || py < 0 || px >= w || py >= h {
                    return;
                }
                let i = 4 * (py * w + px) as usize;
                let a = cov.clamp(0.0, 1.0);
                for k in 0..3 {
                    let d = data[i + k] as f32;
                    data[i + k] = (d + (rgb[k] as f32 - d) * a).round() as u8;
                }
                data[i + 3] = 255;
            });
        }
    }
}

/// `text` with control characters shown as spaces and at most `max_chars` characters: a longer
/// string keeps its head and tail around a "…" (names often differ at the end, e.g. `case_017`).
pub fn elide(text: &str, max_chars: usize) -> String {
    let clean = |c: char| if c.is_control() { ' ' } else { c };
    let mut chars = text.chars();
    let head: String = chars.by_ref().take(max_chars).map(clean).collect();
    if chars.next().is_none() {
        return head;
    }
    let keep = max_chars.saturating_sub(1);
    let tail_len = keep / 3;
    let head: String = head.chars().take(keep - tail_len).collect();
    // The tail comes from the end without walking the whole string forwards again.
    let mut tail: Vec<char> = text.chars().rev().take(tail_len).map(clean).collect();
    tail.reverse();
    format!("{head}…{}", tail.into_iter().collect::<String>())
}

#[cfg(test)]
mod tests {
    use super::elide;

    #[test]
    fn elide_bounds_length_and_keeps_both_ends() {
        assert_eq!(elide("planar_detumble", 48), "planar_detumble");
        assert_eq!(elide("abcdefghij", 10), "abcdefghij");
        let long = format!("start{}end", "x".repeat(100_000));
        let e = elide(&long, 48);
        assert_eq!(e.chars().count(), 48);
        assert!(
            e.starts_with("start") && e.ends_with("end") && e.contains('…'),
            "{e}"
        );
        assert_eq!(elide("a\nb\u{7}", 10), "a b ");
        assert_eq!(elide("abc", 0), "…");
        assert_eq!(elide("ééééé", 3), "éé…");
    }
}
