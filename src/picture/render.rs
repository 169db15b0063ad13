//! Pictures drawn with plotters into bytes: SVG text or a PNG image by the file's extension, and
//! animations as GIF or as an SVG that shows its frames in turn. Text uses the embedded DejaVu
//! Sans, so no system fonts are needed.

use crate::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// What drawing returns: plotters' errors, boxed.
pub type DrawResult = std::result::Result<(), Box<dyn std::error::Error>>;

/// A picture that can be drawn on any plotters backend.
pub trait Figure {
    /// Width and height (px).
    fn size(&self) -> (u32, u32);

    /// Draws the picture on `root`, which is `size()` pixels.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

/// The still-picture formats, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// SVG text.
    Svg,
    /// A PNG image (RGB, 8 bits).
    Png,
}

impl Format {
    /// The extension it is written with, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }

    /// The format `name` names (`svg`, `png`), as the Python functions take it.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "svg" => Some(Format::Svg),
            "png" => Some(Format::Png),
            _ => None,
        }
    }
}

/// The animation formats, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AnimationFormat {
    /// An animated GIF that loops.
    Gif,
    /// One SVG whose frames are shown in turn (SMIL `animate`), looping.
    Svg,
}

impl AnimationFormat {
    /// The format `name` names (`gif`, `svg`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "gif" => Some(AnimationFormat::Gif),
            "svg" => Some(AnimationFormat::Svg),
            _ => None,
        }
    }
}

/// The format `parse` reads from `path`'s extension, else bad input saying `what` it must be.
fn by_extension<T>(path: &Path, parse: fn(&str) -> Option<T>, what: &str) -> Result<T> {
    path.extension()
        .and_then(|e| e.to_str())
        .and_then(parse)
        .ok_or_else(|| Error::bad_input(format!("`{}`: {what}", path.display())))
}

/// The picture format of `path`, by extension: `.svg` or `.png`, else bad input.
pub fn check_extension(path: &Path) -> Result<Format> {
    by_extension(path, Format::from_name, "a plot is written as .svg or .png")
}

/// The animation format of `path`, by extension: `.gif` or `.svg`, else bad input.
pub fn check_animation_extension(path: &Path) -> Result<AnimationFormat> {
    by_extension(
        path,
        AnimationFormat::from_name,
        "an animation is written as .gif or .svg",
    )
}

fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // DejaVu Sans is a valid font: registering it cannot fail, and a failure would only
        // leave text undrawn.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

fn drawing_failed(e: Box<dyn std::error::Error>) -> Error {
    Error::Internal(format!("drawing the picture: {e}"))
}

fn svg_text(figure: &impl Figure) -> Result<String> {
    fonts();
    let (w, h) = figure.size();
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, (w, h)).into_drawing_area();
        figure.draw(&root).map_err(drawing_failed)?;
        root.present().map_err(|e| drawing_failed(e.into()))?;
    }
    Ok(text)
}

fn rgb_pixels(figure: &impl Figure) -> Result<Vec<u8>> {
    fonts();
    let (w, h) = figure.size();
    let mut pixels = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
        figure.draw(&root).map_err(drawing_failed)?;
        root.present().map_err(|e| drawing_failed(e.into()))?;
    }
    Ok(pixels)
}

/// The file's bytes: `figure` drawn in memory, as SVG text or a PNG image.
pub fn render(format: Format, figure: &impl Figure) -> Result<Vec<u8>> {
    match format {
        Format::Svg => Ok(svg_text(figure)?.into_bytes()),
        Format::Png => {
            use image::ImageEncoder as _;
            let (w, h) = figure.size();
            let pixels = rgb_pixels(figure)?;
            let mut png = Vec::new();
            image::codecs::png::PngEncoder::new(&mut png)
                .write_image(&pixels, w, h, image::ColorType::Rgb8)
                .map_err(|e| Error::Internal(format!("encoding the PNG: {e}")))?;
            Ok(png)
        }
    }
}

/// A GIF frame's palette (at most 256 RGB triples) and each pixel's index into it: every colour
/// when there are at most 256, else the colours of `keep` and then the most frequent ones, each
/// other colour drawn as the nearest of those. Ties go to the smaller colour, so the same picture
/// gives the same bytes.
fn palette_of(rgb: &[u8], keep: &[[u8; 3]]) -> (Vec<u8>, Vec<u8>) {
    let mut counts: std::collections::HashMap<[u8; 3], u32> = std::collections::HashMap::new();
    for p in rgb.chunks_exact(3) {
        *counts.entry([p[0], p[1], p[2]]).or_default() += 1;
    }
    let mut by_count: Vec<([u8; 3], u32)> = counts.into_iter().collect();
    by_count.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut chosen: Vec<[u8; 3]> = Vec::with_capacity(256);
    if by_count.len() > 256 {
        chosen.extend(keep.iter().take(256));
    }
    for (c, _) in &by_count {
        if chosen.len() == 256 {
            break;
        }
        if !chosen.contains(c) {
            chosen.push(*c);
        }
    }
    let nearest = |c: &[u8; 3]| -> u8 {
        let d = |p: &[u8; 3]| {
            (0..3)
                .map(|k| (c[k] as i32 - p[k] as i32).pow(2))
                .sum::<i32>()
        };
        let mut best = (i32::MAX, 0usize);
        for (i, p) in chosen.iter().enumerate() {
            let x = d(p);
            if x < best.0 {
                best = (x, i);
            }
        }
        best.1 as u8
    };
    let index: std::collections::HashMap<[u8; 3], u8> =
        by_count.iter().map(|(c, _)| (*c, nearest(c))).collect();
    let indices = rgb
        .chunks_exact(3)
        .map(|p| index[&[p[0], p[1], p[2]]])
        .collect();
    (chosen.concat(), indices)
}

/// The file's bytes: `frames` (all of one size) shown `delay_ms` each, looping, as a GIF or an
/// animated SVG; a GIF's palettes always hold the colours of `keep` (highlights that cover few
/// pixels). No frames is an internal error.
pub fn render_frames<F: Figure>(
    format: AnimationFormat,
    frames: &[F],
    delay_ms: u32,
    keep: &[[u8; 3]],
) -> Result<Vec<u8>> {
    let Some(first) = frames.first() else {
        return Err(Error::Internal("an animation of no frames".into()));
    };
    let (w, h) = first.size();
    match format {
        AnimationFormat::Gif => {
            let fail = |e: gif::EncodingError| Error::Internal(format!("encoding the GIF: {e}"));
            let size = |x: u32| {
                u16::try_from(x)
                    .map_err(|_| Error::Internal(format!("a GIF frame {x} pixels across")))
            };
            let (gw, gh) = (size(w)?, size(h)?);
            let mut out = Vec::new();
            {
                let mut encoder = gif::Encoder::new(&mut out, gw, gh, &[]).map_err(fail)?;
                encoder.set_repeat(gif::Repeat::Infinite).map_err(fail)?;
                for f in frames {
                    let (palette, indices) = palette_of(&rgb_pixels(f)?, keep);
                    let mut frame = gif::Frame::from_palette_pixels(gw, gh, indices, palette, None);
                    frame.delay = (delay_ms / 10).max(1) as u16;
                    encoder.write_frame(&frame).map_err(fail)?;
                }
            }
            Ok(out)
        }
        AnimationFormat::Svg => {
            let n = frames.len();
            let total = delay_ms as f64 * n as f64 / 1000.0;
            let mut out = format!(
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n"
            );
            for (i, f) in frames.iter().enumerate() {
                let text = svg_text(f)?;
                let body = match text.find("<svg") {
                    Some(at) => &text[at..],
                    None => &text[..],
                };
                let (a, b) = (i as f64 / n as f64, (i + 1) as f64 / n as f64);
                let (values, times) = match (i == 0, i + 1 == n) {
                    (true, true) => (None, String::new()),
                    (true, false) => (Some("visible;hidden"), format!("0;{b:.6}")),
                    (false, true) => (Some("hidden;visible"), format!("0;{a:.6}")),
                    (false, false) => (Some("hidden;visible;hidden"), format!("0;{a:.6};{b:.6}")),
                };
                match values {
                    None => out.push_str("<g>\n"),
                    Some(values) => out.push_str(&format!(
                        "<g visibility=\"{}\"><animate attributeName=\"visibility\" values=\"{values}\" keyTimes=\"{times}\" dur=\"{total:.3}s\" calcMode=\"discrete\" repeatCount=\"indefinite\"/>\n",
                        if i == 0 { "visible" } else { "hidden" }
                    )),
                }
                out.push_str(body);
                out.push_str("\n</g>\n");
            }
            out.push_str("</svg>\n");
            Ok(out.into_bytes())
        }
    }
}
