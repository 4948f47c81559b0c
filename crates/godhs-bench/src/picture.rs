//! Rasterising our SVG pictures to PNG with resvg (pure Rust). Text is drawn with the system's
//! fonts where there are any; without fonts the picture is complete but unlabelled.

use std::sync::OnceLock;

use resvg::{tiny_skia, usvg};

fn options() -> &'static usvg::Options<'static> {
    static OPTIONS: OnceLock<usvg::Options<'static>> = OnceLock::new();
    OPTIONS.get_or_init(|| {
        let mut o = usvg::Options::default();
        let db = o.fontdb_mut();
        db.load_system_fonts();
        // `sans-serif` names Arial by default; use a sans family the machine has.
        let family = {
            let names: Vec<String> =
                db.faces().flat_map(|f| f.families.iter().map(|(n, _)| n.clone())).collect();
            names
                .iter()
                .find(|n| n.as_str() == "DejaVu Sans")
                .or_else(|| names.iter().find(|n| n.contains("Sans")))
                .or_else(|| names.first())
                .cloned()
        };
        if let Some(f) = family {
            db.set_sans_serif_family(f);
        }
        o
    })
}

/// Rasterises an SVG document to PNG bytes at its own size (one pixel per SVG unit).
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, crate::error::BenchError> {
    use crate::error::BenchError;
    let tree = usvg::Tree::from_str(svg, options()).map_err(|e| BenchError::Svg(e.to_string()))?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or(BenchError::TooLarge { width: size.width(), height: size.height() })?;
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| BenchError::Png(e.to_string()))
}
