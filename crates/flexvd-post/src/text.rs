//! Text on frames, with the embedded DejaVu Sans (the `dejavu` crate; Bitstream Vera /
//! DejaVu licence, free to embed), rasterized by `ab_glyph`. No system fonts are used.
//! We only blend glyph coverage into the pixmap: a text crate (imageproc) would bring a
//! second nalgebra into the build for three labels.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use std::sync::OnceLock;
use tiny_skia::Pixmap;

/// The embedded font's bytes (also registered with plotters).
pub fn font_bytes() -> &'static [u8] {
    dejavu::sans::regular()
}

pub fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(font_bytes()).expect("embedded DejaVu Sans parses"))
}

/// Width in pixels of `text` at height `size`.
pub fn text_width(text: &str, size: f32) -> f32 {
    let f = font().as_scaled(PxScale::from(size));
    let mut w = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            w += f.kern(p, id);
        }
        w += f.h_advance(id);
        prev = Some(id);
    }
    w
}

/// Draws `text` with its top-left corner at `(x, y)`, opaque `rgb`, over an opaque pixmap.
pub fn draw_text(pix: &mut Pixmap, text: &str, x: f32, y: f32, size: f32, rgb: [u8; 3]) {
    let f = font().as_scaled(PxScale::from(size));
    let (w, h) = (pix.width() as i32, pix.height() as i32);
    let data = pix.data_mut();
    let baseline = y + f.ascent();
    let mut caret = x;
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            caret += f.kern(p, id);
        }
        let g = id.with_scale_and_position(PxScale::from(size), point(caret, baseline));
        caret += f.h_advance(id);
        prev = Some(id);
        let Some(outline) = font().outline_glyph(g) else {
            continue;
        };
        let b = outline.px_bounds();
        outline.draw(|gx, gy, cov| {
            let px = b.min.x as i32 + gx as i32;
            let py = b.min.y as i32 + gy as i32;
            if px < 0 || py < 0 || px >= w || py >= h {
                return;
            }
            let i = 4 * (py as usize * w as usize + px as usize);
            let a = cov.clamp(0.0, 1.0);
            for k in 0..3 {
                let old = data[i + k] as f32;
                data[i + k] = (old + (rgb[k] as f32 - old) * a).round() as u8;
            }
        });
    }
}
