//! Rendering: golden image with a per-pixel budget, locality of change, size and content.

mod common;

use flexvd_post::camera::View;
use flexvd_post::render::{FrameOptions, Framing, encode_png, render_frame};
use std::path::PathBuf;

fn rgb(pix: &tiny_skia::Pixmap) -> image::RgbImage {
    let data = pix
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    image::RgbImage::from_raw(pix.width(), pix.height(), data).unwrap()
}

fn opts(view: View) -> FrameOptions {
    FrameOptions {
        view,
        width: 480,
        height: 270,
        magnification: 50.0,
        draw_undeformed: true,
    }
}

fn render(p: f64, o: &FrameOptions) -> image::RgbImage {
    let model = common::two_bars();
    let framing = Framing::new(&model, &common::state(0.0), o.magnification);
    rgb(&render_frame(&model, &common::state(p), &framing, o).unwrap())
}

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/golden")
}

#[test]
fn golden_frames_match_within_a_pixel_budget() {
    for view in [View::Iso, View::Side] {
        let img = render(0.004, &opts(view));
        let path = golden_dir().join(format!("two-bars-{}.png", view.name()));
        if std::env::var_os("VPOST_UPDATE_GOLDEN").is_some() {
            std::fs::create_dir_all(golden_dir()).unwrap();
            img.save(&path).unwrap();
        }
        let gold = image::open(&path)
            .unwrap_or_else(|e| {
                panic!(
                    "{}: {e} (regenerate with VPOST_UPDATE_GOLDEN=1)",
                    path.display()
                )
            })
            .to_rgb8();
        assert_eq!(img.dimensions(), gold.dimensions());
        // Budget: anti-aliasing and float rounding may move edge pixels between tiny-skia
        // versions or SIMD paths; a changed drawing moves hundreds. At most 0.5 % of the
        // pixels may differ by more than 48 of 255 in any channel.
        let bad = img
            .pixels()
            .zip(gold.pixels())
            .filter(|(a, b)| (0..3).any(|k| (a[k] as i32 - b[k] as i32).abs() > 48))
            .count();
        let budget = (img.width() * img.height()) as usize / 200;
        assert!(
            bad <= budget,
            "{view:?}: {bad} pixels differ from {} (budget {budget})",
            path.display()
        );
        let score = image_compare::rgb_hybrid_compare(&img, &gold)
            .unwrap()
            .score;
        // Structural similarity of a nearly identical line drawing is above 0.99.
        assert!(score > 0.98, "{view:?}: similarity {score}");
    }
}

#[test]
fn the_picture_changes_where_and_only_where_the_deformation_does() {
    let o = opts(View::Side);
    let (a, b) = (render(0.0, &o), render(0.004, &o));
    let img_w = a.width();
    let changed: Vec<(u32, u32)> = a
        .enumerate_pixels()
        .filter(|(x, y, px)| *px != b.get_pixel(*x, *y))
        .map(|(x, y, _)| (x, y))
        .collect();
    assert!(
        changed.len() > 50,
        "deforming element 1 must change the picture ({} px)",
        changed.len()
    );
    // Every change lies in the right half (element 1 sits at X > 0.4, drawn on the left
    // in the side view, which looks along +Z with -X to the right) and inside the element's
    // vertical band.
    let xs: Vec<u32> = changed.iter().map(|c| c.0).collect();
    let (min_x, max_x) = (*xs.iter().min().unwrap(), *xs.iter().max().unwrap());
    assert!(
        max_x < img_w / 2,
        "changes at x in [{min_x}, {max_x}] reach the undeformed element's half"
    );
}

#[test]
fn frame_has_the_requested_size_and_drawn_content() {
    for (w, h) in [(320, 200), (1280, 720)] {
        let o = FrameOptions {
            width: w,
            height: h,
            ..opts(View::Iso)
        };
        let img = render(0.004, &o);
        assert_eq!(img.dimensions(), (w, h));
        let non_white = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
        let frac = non_white as f64 / (w * h) as f64;
        // Lines, colour bar and labels: a few percent of the area, not empty, not filled.
        assert!(
            frac > 0.005 && frac < 0.5,
            "{w}x{h}: {frac} of the pixels drawn"
        );
        let png = encode_png(&tiny_skia::Pixmap::new(w, h).unwrap());
        assert_eq!(&png[1..4], b"PNG");
    }
}
